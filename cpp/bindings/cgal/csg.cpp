// Exact Booleans, exact solids, repair and self-intersection tests on CGAL (part of the GPL
// _cgal module).
#include <pybind11/stl.h>

#include <array>

#include "shapekit/csg.hpp"

#include "cgal_bindings.hpp"
#include "numpy_util.hpp"

namespace py = pybind11;
using namespace shapekit;
using namespace shapekit::bindings;

namespace {

csg::BooleanOp parse_op(const std::string& op) {
  if (op == "union") return csg::BooleanOp::Union;
  if (op == "difference") return csg::BooleanOp::Difference;
  if (op == "intersection") return csg::BooleanOp::Intersection;
  if (op == "symmetric_difference") return csg::BooleanOp::SymmetricDifference;
  throw InvalidInput("op must be 'union', 'difference', 'intersection' or 'symmetric_difference', got '" + op + "'");
}

csg::Engine parse_engine(const std::string& engine) {
  if (engine == "corefine") return csg::Engine::Corefine;
  if (engine == "nef") return csg::Engine::Nef;
  if (engine == "auto") return csg::Engine::Auto;
  throw InvalidInput("engine must be 'auto', 'corefine' or 'nef', got '" + engine + "'");
}

csg::SelfIntersecting parse_self_intersecting(const std::string& mode) {
  if (mode == "refuse") return csg::SelfIntersecting::Refuse;
  if (mode == "autorefine") return csg::SelfIntersecting::Autorefine;
  throw InvalidInput("self_intersecting must be 'refuse' or 'autorefine', got '" + mode + "'");
}

const char* engine_name(csg::Engine engine) {
  switch (engine) {
    case csg::Engine::Corefine: return "corefine";
    case csg::Engine::Nef: return "nef";
    case csg::Engine::Auto: return "input";
  }
  return "?";
}

py::tuple arrays_to_numpy(csg::MeshArrays&& out) {
  return py::make_tuple(to_numpy_rows(std::move(out.points), 3), csr_to_numpy(std::move(out.faces)));
}

// (points, (offsets, indices), (collapses, flips, remaining, intersecting)): the mesh and what
// cleaning it did and left.
py::tuple with_clean_report(csg::MeshArrays&& out) {
  const csg::CleanReport clean = out.clean;
  py::tuple arrays = arrays_to_numpy(std::move(out));
  return py::make_tuple(
      arrays[0], arrays[1],
      py::make_tuple(clean.collapses, clean.flips, clean.remaining, clean.intersecting, clean.valid_operand));
}

}  // namespace

void shapekit::bindings::bind_csg(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "csg", "Exact Booleans, exact solids, repair and self-intersection tests on CGAL (shapekit.csg).");
  m.def("cgal_version", &csg::cgal_version);
  m.def(
      "self_intersecting_face_pairs",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, bool use_patches) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return to_numpy_rows(without_gil([&] {
                               return csg::self_intersecting_face_pairs(mesh.points, mesh.n_vertices, mesh.faces,
                                                                        use_patches);
                             }),
                             2);
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("use_patches") = true);
  m.attr("SLIVER_TOLERANCE") = csg::kSliverTolerance;
  m.def(
      "inspect_surface",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, double relative_tolerance) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        csg::SurfaceReport report = without_gil(
            [&] { return csg::inspect_surface(mesh.points, mesh.n_vertices, mesh.faces, relative_tolerance); });
        auto findings = [](csg::SurfaceFindings& f) {
          return py::make_tuple(to_numpy(std::move(f.degenerate)), to_numpy(std::move(f.slivers)),
                                to_numpy_rows(std::move(f.intersecting), 2));
        };
        return py::make_tuple(report.tolerance, findings(report.as_double), findings(report.as_float));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("relative_tolerance") = csg::kSliverTolerance);
  m.def(
      "boolean",
      [](const PointArray& points_a, const IndexArray& offsets_a, const IndexArray& indices_a,
         const PointArray& points_b, const IndexArray& offsets_b, const IndexArray& indices_b, const std::string& op,
         const std::string& engine, bool check, const std::string& self_intersecting, bool known_valid_a,
         bool known_valid_b) {
        const csg::BooleanOp which = parse_op(op);
        const csg::Engine how = parse_engine(engine);
        const csg::SelfIntersecting mode = parse_self_intersecting(self_intersecting);
        const csg::BooleanChecks checks{check && !known_valid_a, check && !known_valid_b, check};
        const MeshArrays a = borrow_mesh(points_a, offsets_a, indices_a);
        const MeshArrays b = borrow_mesh(points_b, offsets_b, indices_b);
        return with_clean_report(without_gil([&] {
          return csg::boolean(a.points, a.n_vertices, a.faces, b.points, b.n_vertices, b.faces, which, how, checks,
                              mode);
        }));
      },
      py::arg("points_a"), py::arg("offsets_a"), py::arg("indices_a"), py::arg("points_b"), py::arg("offsets_b"),
      py::arg("indices_b"), py::arg("op"), py::arg("engine") = "corefine", py::arg("check") = true,
      py::arg("self_intersecting") = "refuse", py::arg("known_valid_a") = false, py::arg("known_valid_b") = false);
  m.def(
      "repair_for_boolean",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, bool stitch, bool orient,
         bool remove_self_intersections) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        const csg::RepairSteps steps{stitch, orient, remove_self_intersections};
        return arrays_to_numpy(
            without_gil([&] { return csg::repair_for_boolean(mesh.points, mesh.n_vertices, mesh.faces, steps); }));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("stitch"), py::arg("orient"),
      py::arg("remove_self_intersections"));

  // Both classes registered before their methods, which name each other in their signatures.
  py::class_<csg::ExactSolid> exact_solid(m, "ExactSolid");
  py::class_<csg::ExactOutside> exact_outside(m, "ExactOutside");
  exact_solid.def(py::init<>())
      .def_static(
          "from_mesh",
          [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, const std::string& name,
             bool check, const std::string& self_intersecting) {
            const csg::SelfIntersecting mode = parse_self_intersecting(self_intersecting);
            const MeshArrays mesh = borrow_mesh(points, offsets, indices);
            return without_gil([&] {
              return csg::ExactSolid::from_mesh(name, mesh.points, mesh.n_vertices, mesh.faces, check, mode);
            });
          },
          py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("name"), py::arg("check") = true,
          py::arg("self_intersecting") = "refuse")
      .def(
          "boolean",
          [](const csg::ExactSolid& self, const csg::ExactSolid& other, const std::string& op,
             const std::string& engine) {
            const csg::BooleanOp which = parse_op(op);
            const csg::Engine how = parse_engine(engine);
            return without_gil([&] { return self.boolean(other, which, how); });
          },
          py::arg("other"), py::arg("op"), py::arg("engine") = "auto")
      .def(
          "transformed",
          [](const csg::ExactSolid& self, const PointArray& matrix) {
            if (matrix.ndim() != 2 || matrix.shape(0) != 4 || matrix.shape(1) != 4)
              throw InvalidInput("matrix must have shape (4, 4)");
            const double* m = matrix.data();
            if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1)
              throw InvalidInput("matrix must be affine (last row 0 0 0 1)");
            return without_gil([&] { return self.transformed(m); });
          },
          py::arg("matrix"))
      .def(
          "to_arrays",
          [](const csg::ExactSolid& self, bool verify) {
            return with_clean_report(without_gil([&] { return self.to_arrays(verify); }));
          },
          py::arg("verify") = true)
      .def("volume", [](const csg::ExactSolid& self) { return without_gil([&] { return self.volume(); }); })
      .def_property_readonly("n_faces", &csg::ExactSolid::n_faces)
      .def_property_readonly("is_empty", &csg::ExactSolid::is_empty)
      .def_property_readonly("is_manifold", &csg::ExactSolid::is_manifold)
      .def_property_readonly("engine", [](const csg::ExactSolid& self) { return engine_name(self.engine()); })
      .def(
          "cut",
          [](const csg::ExactSolid& self, const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
            return without_gil([&] { return self.cut(lo.data(), hi.data()); });
          },
          py::arg("lo"), py::arg("hi"));

  exact_outside
      .def(
          "rejoined",
          [](const csg::ExactOutside& self, const csg::ExactSolid& inside) {
            return without_gil([&] { return self.rejoined(inside); });
          },
          py::arg("inside"))
      .def(
          "arrays_of",
          [](const csg::ExactOutside& self, const csg::ExactSolid& joined) {
            return with_clean_report(without_gil([&] { return self.arrays_of(joined); }));
          },
          py::arg("joined"))
      .def_property_readonly("n_faces", &csg::ExactOutside::n_faces);
}
