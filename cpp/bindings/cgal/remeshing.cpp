// Isotropic remeshing and hole filling on CGAL PMP (part of the GPL _cgal module).
#include "shapekit/remeshing.hpp"

#include "cgal_bindings.hpp"
#include "numpy_util.hpp"

namespace py = pybind11;
using namespace shapekit;
using namespace shapekit::bindings;

void shapekit::bindings::bind_remeshing(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "remeshing", "Isotropic remeshing and hole filling (shapekit.processing.remesh_isotropic, fill_holes).");
  m.def(
      "isotropic_remesh",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, double target_edge_length,
         int iterations, bool protect_boundary) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        csg::MeshArrays out = without_gil([&] {
          return remeshing::isotropic_remesh(mesh.points, mesh.n_vertices, mesh.faces, target_edge_length, iterations,
                                             protect_boundary);
        });
        return py::make_tuple(to_numpy_rows(std::move(out.points), 3), csr_to_numpy(std::move(out.faces)));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("target_edge_length"), py::arg("iterations"),
      py::arg("protect_boundary"));
  m.def(
      "fill_holes",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, std::size_t max_hole_edges,
         bool refine, bool fair) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        remeshing::HoleFilling out = without_gil([&] {
          return remeshing::fill_holes(mesh.points, mesh.n_vertices, mesh.faces, max_hole_edges, refine, fair);
        });
        std::vector<Index> filled(out.filled.begin(), out.filled.end());
        return py::make_tuple(to_numpy_rows(std::move(out.mesh.points), 3), csr_to_numpy(std::move(out.mesh.faces)),
                              to_numpy(std::move(out.hole_edges)), to_numpy(std::move(filled)));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("max_hole_edges"), py::arg("refine"),
      py::arg("fair"));
}
