// Bindings of the mesh area (_core.mesh): the array queries of shapekit/mesh_arrays.hpp and
// shapekit::HalfEdgeMesh. Heavy calls release the GIL; results move into numpy.
#include "shapekit/mesh.hpp"

#include "shapekit/mesh_arrays.hpp"

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

NormalWeighting parse_weighting(const std::string& name) {
  if (name == "unweighted") return NormalWeighting::Unweighted;
  if (name == "area") return NormalWeighting::Area;
  if (name == "angle") return NormalWeighting::Angle;
  throw InvalidInput("weighting must be 'unweighted', 'area' or 'angle', got '" + name + "'");
}

void check_halfedge(const HalfEdgeMesh& mesh, Index h) {
  if (h < 0 || static_cast<std::size_t>(h) >= mesh.n_halfedges())
    throw py::index_error("half-edge " + std::to_string(h) + " out of range (" + std::to_string(mesh.n_halfedges()) +
                          " half-edges)");
}

FaceAdjacency parse_adjacency(const std::string& name) {
  if (name == "vertex") return FaceAdjacency::SharedVertex;
  if (name == "edge") return FaceAdjacency::SharedEdge;
  throw InvalidInput("connectivity must be 'vertex' or 'edge', got '" + name + "'");
}

void bind_mesh_arrays(py::module_& a) {
  a.def(
      "validate",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        without_gil([&] {
          validate_mesh(mesh);
          return 0;
        });
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"));
  a.def(
      "face_normals",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return to_numpy_rows(without_gil([&] { return face_normals(mesh); }), 3);
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"));
  a.def(
      "vertex_normals",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, const std::string& weighting) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        const NormalWeighting w = parse_weighting(weighting);
        return to_numpy_rows(without_gil([&] { return vertex_normals(mesh, w); }), 3);
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("weighting"));
  a.def(
      "corner_normals",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, double feature_angle) {
        // (normals, split): split is whether any corner's normal differs from its vertex's.
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        bool split = false;
        auto normals = without_gil([&] { return corner_normals(mesh, feature_angle, &split); });
        return py::make_tuple(to_numpy_rows(std::move(normals), 3), split);
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("feature_angle"));
  a.def(
      "face_planes",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return to_numpy_rows(without_gil([&] { return face_planes(mesh); }), 4);
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"));
  a.def(
      "surface_measures",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        const SurfaceMeasures m = without_gil([&] { return surface_measures(mesh); });
        return py::make_tuple(m.area, m.signed_volume, py::make_tuple(m.centroid[0], m.centroid[1], m.centroid[2]));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"));
  a.def(
      "face_components",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices,
         const std::string& connectivity) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        const FaceAdjacency c = parse_adjacency(connectivity);
        return to_numpy(without_gil([&] { return face_components(mesh, c); }));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("connectivity"));
}

// HalfEdgeMesh.halfedge_arrays as Python receives it (_core.mesh.HalfedgeArrays).
struct HalfedgeArrays {
  py::array_t<Index> to_vertex, from_vertex, next, prev, face;
};

void check_element(Index i, std::size_t n, const char* what) {
  if (i < 0 || static_cast<std::size_t>(i) >= n)
    throw py::index_error(std::string(what) + " " + std::to_string(i) + " out of range (" + std::to_string(n) + ")");
}

}  // namespace

void bind_mesh(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "mesh", "Queries of a mesh given as arrays and the half-edge structure HalfEdgeMesh (shapekit.mesh).");
  bind_mesh_arrays(m);
  using PH = PolyMesh::HalfedgeHandle;
  py::class_<HalfedgeArrays>(m, "HalfedgeArrays",
                             "Per half-edge h (int32, (2 * n_edges,)): to_vertex, from_vertex, next, prev and face "
                             "(-1 on the boundary); the opposite of h is h ^ 1.")
      .def_readonly("to_vertex", &HalfedgeArrays::to_vertex)
      .def_readonly("from_vertex", &HalfedgeArrays::from_vertex)
      .def_readonly("next", &HalfedgeArrays::next)
      .def_readonly("prev", &HalfedgeArrays::prev)
      .def_readonly("face", &HalfedgeArrays::face);
  py::class_<HalfEdgeMesh>(m, "HalfEdgeMesh")
      .def(py::init([](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, bool raise,
                       bool general_builder, bool validated) {
             const MeshArrays mesh = borrow_mesh(points, offsets, indices);
             py::gil_scoped_release release;
             return new HalfEdgeMesh(mesh.points, mesh.n_vertices, mesh.faces,
                                     raise ? NonManifoldPolicy::Raise : NonManifoldPolicy::Split,
                                     general_builder ? BuildPath::General : BuildPath::Auto,
                                     validated ? InputCheck::Trusted : InputCheck::Validate);
           }),
           py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("raise_on_nonmanifold") = false,
           py::arg("general_builder") = false, py::arg("validated") = false)
      .def(
          "set_points",
          [](HalfEdgeMesh& mesh, const PointArray& points) {
            if (points.ndim() != 2 || points.shape(1) != 3 ||
                static_cast<std::size_t>(points.shape(0)) != mesh.n_vertices())
              throw InvalidInput("set_points needs (" + std::to_string(mesh.n_vertices()) + ", 3) points");
            const double* xyz = points.data();
            without_gil([&] {
              mesh.set_points(xyz);
              return 0;
            });
          },
          py::arg("points"))
      .def("copy", [](const HalfEdgeMesh& mesh) { return without_gil([&] { return new HalfEdgeMesh(mesh); }); })
      .def_property_readonly("built_directly", &HalfEdgeMesh::built_directly)
      .def_property_readonly("n_vertices", &HalfEdgeMesh::n_vertices)
      .def_property_readonly("n_faces", &HalfEdgeMesh::n_faces)
      .def_property_readonly("n_edges", &HalfEdgeMesh::n_edges)
      .def_property_readonly("n_halfedges", &HalfEdgeMesh::n_halfedges)
      .def_property_readonly("n_stored_vertices", &HalfEdgeMesh::n_stored_vertices)
      .def_property_readonly("points",
                             [](py::object self) {
                               auto& mesh = self.cast<HalfEdgeMesh&>();
                               // A writable view on OpenMesh's point storage, kept alive by the mesh object.
                               return py::array_t<double>({static_cast<py::ssize_t>(mesh.n_vertices()), py::ssize_t{3}},
                                                          mesh.points(), self);
                             })
      .def("split_report",
           [](const HalfEdgeMesh& mesh) {
             const SplitReport& s = mesh.split_report();
             return py::make_tuple(to_numpy(std::vector<Index>(s.source_vertex)),
                                   to_numpy_rows(std::vector<Index>(s.cut_edges), 2),
                                   to_numpy(std::vector<Index>(s.detached_faces)));
           })
      .def("faces", [](const HalfEdgeMesh& mesh) { return csr_to_numpy(Csr(mesh.faces())); })
      .def("stored_faces",
           [](const HalfEdgeMesh& mesh) { return csr_to_numpy(without_gil([&] { return mesh.stored_faces(); })); })
      .def("halfedge_arrays",
           [](const HalfEdgeMesh& mesh) {
             auto a = without_gil([&] { return mesh.halfedge_arrays(); });
             return HalfedgeArrays{to_numpy(std::move(a.to_vertex)), to_numpy(std::move(a.from_vertex)),
                                   to_numpy(std::move(a.next)), to_numpy(std::move(a.prev)),
                                   to_numpy(std::move(a.face))};
           })
      .def("edge_vertices",
           [](const HalfEdgeMesh& mesh) { return to_numpy_rows(without_gil([&] { return mesh.edge_vertices(); }), 2); })
      .def("edge_faces",
           [](const HalfEdgeMesh& mesh) { return to_numpy_rows(without_gil([&] { return mesh.edge_faces(); }), 2); })
      .def("face_edges",
           [](const HalfEdgeMesh& mesh) { return csr_to_numpy(without_gil([&] { return mesh.face_edges(); })); })
      .def("vertex_outgoing_halfedge",
           [](const HalfEdgeMesh& mesh) { return to_numpy(mesh.vertex_outgoing_halfedge()); })
      .def("vertex_vertices",
           [](const HalfEdgeMesh& mesh) { return csr_to_numpy(without_gil([&] { return mesh.vertex_vertices(); })); })
      .def("vertex_faces",
           [](const HalfEdgeMesh& mesh) { return csr_to_numpy(without_gil([&] { return mesh.vertex_faces(); })); })
      .def("face_faces",
           [](const HalfEdgeMesh& mesh) { return csr_to_numpy(without_gil([&] { return mesh.face_faces(); })); })
      .def(
          "vertex_ring",
          [](const HalfEdgeMesh& mesh, int rings) {
            return csr_to_numpy(without_gil([&] { return mesh.vertex_ring(rings); }));
          },
          py::arg("rings"))
      .def("valence", [](const HalfEdgeMesh& mesh) { return to_numpy(without_gil([&] { return mesh.valence(); })); })
      // Per-element navigation, bounds-checked, for users writing their own algorithms.
      .def(
          "next_halfedge",
          [](const HalfEdgeMesh& mesh, Index h) {
            check_halfedge(mesh, h);
            return mesh.polymesh().next_halfedge_handle(PH(h)).idx();
          },
          py::arg("h"))
      .def(
          "prev_halfedge",
          [](const HalfEdgeMesh& mesh, Index h) {
            check_halfedge(mesh, h);
            return mesh.polymesh().prev_halfedge_handle(PH(h)).idx();
          },
          py::arg("h"))
      .def(
          "to_vertex",
          [](const HalfEdgeMesh& mesh, Index h) {
            check_halfedge(mesh, h);
            return mesh.polymesh().to_vertex_handle(PH(h)).idx();
          },
          py::arg("h"))
      .def(
          "from_vertex",
          [](const HalfEdgeMesh& mesh, Index h) {
            check_halfedge(mesh, h);
            return mesh.polymesh().from_vertex_handle(PH(h)).idx();
          },
          py::arg("h"))
      .def(
          "halfedge_face",
          [](const HalfEdgeMesh& mesh, Index h) {
            check_halfedge(mesh, h);
            return mesh.polymesh().face_handle(PH(h)).idx();
          },
          py::arg("h"))
      .def(
          "vertex_halfedge",
          [](const HalfEdgeMesh& mesh, Index v) {
            check_element(v, mesh.n_vertices(), "vertex");
            return mesh.polymesh().halfedge_handle(PolyMesh::VertexHandle(v)).idx();
          },
          py::arg("v"))
      .def(
          "face_halfedge",
          [](const HalfEdgeMesh& mesh, Index f) {
            check_element(f, mesh.n_faces(), "face");
            return mesh.polymesh().halfedge_handle(PolyMesh::FaceHandle(f)).idx();
          },
          py::arg("f"))
      .def(
          "is_boundary_vertex",
          [](const HalfEdgeMesh& mesh, Index v) {
            check_element(v, mesh.n_vertices(), "vertex");
            return mesh.polymesh().is_boundary(PolyMesh::VertexHandle(v));
          },
          py::arg("v"));
}

}  // namespace shapekit::bindings
