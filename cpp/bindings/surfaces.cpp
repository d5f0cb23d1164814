// Bindings of shapekit/surfaces.hpp: arrays borrowed, GIL released, results (n, terms, dim).
#include "shapekit/surfaces.hpp"

#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

using F64 = py::array_t<double, py::array::c_style | py::array::forcecast>;
using I32 = py::array_t<int, py::array::c_style | py::array::forcecast>;

void check_ndim(const py::array& a, int ndim, const char* name) {
  if (a.ndim() != ndim)
    throw InvalidInput(std::string(name) + " must have " + std::to_string(ndim) + " dimensions, got " +
                       std::to_string(a.ndim()));
}

void check_matrix(const F64& m, const char* name) {
  if (m.ndim() != 2 || m.shape(0) != 4 || m.shape(1) != 4)
    throw InvalidInput(std::string(name) + " must be a 4x4 matrix");
}

}  // namespace

void bind_surfaces(py::module_& m) {
  auto s = m.def_submodule("surfaces", "Parametric surfaces (shapekit.surfaces).");
  s.def(
      "basis_patches",
      [](const F64& basis_u, const F64& basis_v, const F64& patches, const I32& patch_id, const F64& u, const F64& v,
         int order) {
        check_matrix(basis_u, "basis_u");
        check_matrix(basis_v, "basis_v");
        check_ndim(patches, 4, "patches");
        if (patches.shape(1) != 4 || patches.shape(2) != 4)
          throw InvalidInput("patches must have shape (n_patches, 4, 4, dim)");
        check_ndim(patch_id, 1, "patch_id");
        check_ndim(u, 1, "u");
        check_ndim(v, 1, "v");
        const std::size_t n = u.shape(0), dim = patches.shape(3);
        if (static_cast<std::size_t>(v.shape(0)) != n || static_cast<std::size_t>(patch_id.shape(0)) != n)
          throw InvalidInput("patch_id, u and v must have the same length");
        auto out = without_gil([&] {
          return basis_patches_evaluate(basis_u.data(), basis_v.data(), patches.data(), patches.shape(0), dim,
                                        patch_id.data(), u.data(), v.data(), n, order);
        });
        return to_numpy(std::move(out),
                        {static_cast<py::ssize_t>(n), surface_terms(order), static_cast<py::ssize_t>(dim)});
      },
      py::arg("basis_u"), py::arg("basis_v"), py::arg("patches"), py::arg("patch_id"), py::arg("u"), py::arg("v"),
      py::arg("order") = 0);

  s.def(
      "bspline",
      [](int degree_u, int degree_v, const F64& knots_u, const F64& knots_v, const F64& control,
         const std::optional<F64>& weights, const F64& u, const F64& v, bool grid, int order) {
        check_ndim(control, 3, "control points");
        check_ndim(knots_u, 1, "knots_u");
        check_ndim(knots_v, 1, "knots_v");
        check_ndim(u, 1, "u");
        check_ndim(v, 1, "v");
        const std::size_t nu = control.shape(0), nv = control.shape(1), dim = control.shape(2);
        if (degree_u < 1 || degree_v < 1) throw InvalidInput("degrees must be >= 1");
        if (static_cast<std::size_t>(knots_u.shape(0)) != nu + degree_u + 1 ||
            static_cast<std::size_t>(knots_v.shape(0)) != nv + degree_v + 1)
          throw InvalidInput("knot vectors need n_ctrl + degree + 1 entries: u " + std::to_string(nu + degree_u + 1) +
                             ", v " + std::to_string(nv + degree_v + 1) + "; got " + std::to_string(knots_u.shape(0)) +
                             " and " + std::to_string(knots_v.shape(0)));
        if (weights && (weights->ndim() != 2 || static_cast<std::size_t>(weights->shape(0)) != nu ||
                        static_cast<std::size_t>(weights->shape(1)) != nv))
          throw InvalidInput("weights must have shape (" + std::to_string(nu) + ", " + std::to_string(nv) + ")");
        const KnotVector ku{degree_u, knots_u.data(), nu}, kv{degree_v, knots_v.data(), nv};
        const double* w = weights ? weights->data() : nullptr;
        const std::size_t n = grid ? u.shape(0) * v.shape(0) : u.shape(0);
        auto out = without_gil([&] {
          return bspline_surface_evaluate(ku, kv, control.data(), w, dim, u.data(), u.shape(0), v.data(), v.shape(0),
                                          grid, order);
        });
        return to_numpy(std::move(out),
                        {static_cast<py::ssize_t>(n), surface_terms(order), static_cast<py::ssize_t>(dim)});
      },
      py::arg("degree_u"), py::arg("degree_v"), py::arg("knots_u"), py::arg("knots_v"), py::arg("control"),
      py::arg("weights"), py::arg("u"), py::arg("v"), py::arg("grid") = false, py::arg("order") = 0);
}

}  // namespace shapekit::bindings
