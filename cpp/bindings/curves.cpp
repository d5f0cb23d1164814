// Bindings of shapekit/curves.hpp: parameter and control arrays are borrowed, the GIL is
// released for the evaluation and the result moves into numpy as (n, n_derivs + 1, dim).
#include "shapekit/curves.hpp"

#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

using F64 = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::size_t rows(const F64& a, int ndim, const char* name) {
  if (a.ndim() != ndim)
    throw InvalidInput(std::string(name) + " must have " + std::to_string(ndim) + " dimensions, got " +
                       std::to_string(a.ndim()));
  return static_cast<std::size_t>(a.shape(0));
}

py::array_t<double> result(std::vector<double>&& values, std::size_t n, int n_derivs, std::size_t dim) {
  return to_numpy(std::move(values), {static_cast<py::ssize_t>(n), n_derivs + 1, static_cast<py::ssize_t>(dim)});
}

}  // namespace

void bind_curves(py::module_& m) {
  auto c = m.def_submodule("curves", "Parametric curves (shapekit.curves).");
  c.def(
      "cubic_basis",
      [](const F64& basis, const F64& geometry, const F64& u, int n_derivs) {
        if (basis.ndim() != 2 || basis.shape(0) != 4 || basis.shape(1) != 4)
          throw InvalidInput("the basis matrix must be 4x4");
        const std::size_t segs = rows(geometry, 3, "geometry");
        if (geometry.shape(1) != 4) throw InvalidInput("geometry must have shape (n_segments, 4, dim)");
        const std::size_t dim = geometry.shape(2), n = rows(u, 1, "u");
        auto out = without_gil(
            [&] { return cubic_basis_evaluate(basis.data(), geometry.data(), segs, dim, u.data(), n, n_derivs); });
        return result(std::move(out), n, n_derivs, dim);
      },
      py::arg("basis"), py::arg("geometry"), py::arg("u"), py::arg("n_derivs") = 0);

  c.def(
      "bezier",
      [](const F64& control, const F64& t, int n_derivs, const std::string& method) {
        const std::size_t n_ctrl = rows(control, 2, "control points"), n = rows(t, 1, "t");
        const std::size_t dim = control.shape(1);
        if (method != "de-casteljau" && method != "bernstein")
          throw InvalidInput("method must be 'de-casteljau' or 'bernstein', got '" + method + "'");
        const BezierMethod how = method == "bernstein" ? BezierMethod::Bernstein : BezierMethod::DeCasteljau;
        auto out =
            without_gil([&] { return bezier_evaluate(control.data(), n_ctrl, dim, t.data(), n, n_derivs, how); });
        return result(std::move(out), n, n_derivs, dim);
      },
      py::arg("control"), py::arg("t"), py::arg("n_derivs") = 0, py::arg("method") = "de-casteljau");

  c.def(
      "bspline",
      [](int degree, const F64& knots, const F64& control, const std::optional<F64>& weights, const F64& t,
         int n_derivs) {
        const std::size_t n_ctrl = rows(control, 2, "control points"), n = rows(t, 1, "t");
        const std::size_t dim = control.shape(1);
        if (degree < 1) throw InvalidInput("degree must be >= 1, got " + std::to_string(degree));
        if (rows(knots, 1, "knots") != n_ctrl + degree + 1)
          throw InvalidInput("a degree-" + std::to_string(degree) + " B-spline with " + std::to_string(n_ctrl) +
                             " control points needs " + std::to_string(n_ctrl + degree + 1) + " knots, got " +
                             std::to_string(knots.shape(0)));
        if (weights && rows(*weights, 1, "weights") != n_ctrl)
          throw InvalidInput("weights must have shape (" + std::to_string(n_ctrl) + ",), got " +
                             std::to_string(weights->shape(0)));
        const KnotVector kv{degree, knots.data(), n_ctrl};
        const double* w = weights ? weights->data() : nullptr;
        auto out = without_gil([&] { return bspline_evaluate(kv, control.data(), w, dim, t.data(), n, n_derivs); });
        return result(std::move(out), n, n_derivs, dim);
      },
      py::arg("degree"), py::arg("knots"), py::arg("control"), py::arg("weights"), py::arg("t"),
      py::arg("n_derivs") = 0);

  c.def(
      "bezier_split",
      [](const F64& control, double t) {
        const std::size_t n = rows(control, 2, "control points"), dim = control.shape(1);
        auto out = without_gil([&] { return bezier_split(control.data(), n, dim, t); });
        return to_numpy(std::move(out), {2, static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(dim)});
      },
      py::arg("control"), py::arg("t"));

  c.def(
      "bezier_elevate",
      [](const F64& control, int times) {
        const std::size_t n = rows(control, 2, "control points"), dim = control.shape(1);
        auto out = without_gil([&] { return bezier_elevate(control.data(), n, dim, times); });
        return to_numpy_rows(std::move(out), static_cast<py::ssize_t>(dim));
      },
      py::arg("control"), py::arg("times"));

  c.def(
      "insert_knot",
      [](int degree, const F64& knots, const F64& control, const std::optional<F64>& weights, double t, int times) {
        const std::size_t n_ctrl = rows(control, 2, "control points"), dim = control.shape(1);
        if (degree < 1 || rows(knots, 1, "knots") != n_ctrl + degree + 1)
          throw InvalidInput("knots must have n_ctrl + degree + 1 entries and degree >= 1");
        if (weights && rows(*weights, 1, "weights") != n_ctrl)
          throw InvalidInput("weights must have one entry per control point");
        const KnotVector kv{degree, knots.data(), n_ctrl};
        const double* w = weights ? weights->data() : nullptr;
        auto r = without_gil([&] { return bspline_insert_knot(kv, control.data(), w, dim, t, times); });
        py::object out_w = py::none();
        if (w) out_w = to_numpy(std::move(r.weights));
        return py::make_tuple(to_numpy(std::move(r.knots)),
                              to_numpy_rows(std::move(r.control), static_cast<py::ssize_t>(dim)), out_w);
      },
      py::arg("degree"), py::arg("knots"), py::arg("control"), py::arg("weights"), py::arg("t"), py::arg("times") = 1);

  c.def(
      "marching_squares",
      [](const F64& values, double x0, double y0, double dx, double dy, double level) {
        if (values.ndim() != 2) throw InvalidInput("values must be a 2-D grid");
        const std::size_t r = values.shape(0), k = values.shape(1);
        auto out = without_gil([&] { return marching_squares(values.data(), r, k, x0, y0, dx, dy, level); });
        return py::make_tuple(to_numpy_rows(std::move(out.points), 2), to_numpy(std::move(out.offsets)),
                              to_numpy(std::move(out.closed)));
      },
      py::arg("values"), py::arg("x0"), py::arg("y0"), py::arg("dx"), py::arg("dy"), py::arg("level"));
}

}  // namespace shapekit::bindings
