// Bindings of the repair helpers (shapekit/repair.hpp) as the submodule _core.repair. Every
// function takes the stored arrays, releases the GIL and returns a typed result of numpy arrays.
#include "shapekit/repair.hpp"

#include <pybind11/stl.h>

#include <tuple>
#include <utility>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

py::array_t<bool> to_bool_array(const std::vector<char>& values) {
  py::array_t<bool> out(static_cast<py::ssize_t>(values.size()));
  bool* data = out.mutable_data();
  for (std::size_t i = 0; i < values.size(); ++i) data[i] = values[i] != 0;
  return out;
}

using IndexNumpy = py::array_t<Index>;

// The results as Python receives them (_core.repair.Orientation, .VertexRemap, .FaceRepair):
// numpy arrays and counts (the fields a call does not compute empty or zero).
struct Orientation {
  IndexNumpy offsets, indices, flipped_faces, face_component;
  Index n_components;
  IndexNumpy nonorientable_components, inconsistent_edges;
  py::array_t<double> component_volumes;
  py::array_t<bool> closed_components;
  IndexNumpy reversed_components;
};

struct Remap {
  py::array_t<double> vertices;
  IndexNumpy offsets, indices, vertex_map, source_vertex, face_source;
  Index n_merged;
  IndexNumpy degenerate_faces;
};

struct Repaired {
  IndexNumpy offsets, indices, face_source, removed_faces, repaired_faces, fallback_faces;
  Index n_triangulated;
};

std::pair<IndexNumpy, IndexNumpy> faces_to_numpy(Csr&& faces) {
  return {to_numpy(std::move(faces.offsets)), to_numpy(std::move(faces.indices))};
}

Orientation to_orientation(OrientResult&& r) {
  Orientation o;
  std::tie(o.offsets, o.indices) = faces_to_numpy(std::move(r.faces));
  o.flipped_faces = to_numpy(std::move(r.flipped_faces));
  o.face_component = to_numpy(std::move(r.face_component));
  o.n_components = r.n_components;
  o.nonorientable_components = to_numpy(std::move(r.nonorientable_components));
  o.inconsistent_edges = to_numpy_rows(std::move(r.inconsistent_edges), 2);
  o.component_volumes = to_numpy(std::move(r.component_volume));
  o.closed_components = to_bool_array(r.component_closed);
  o.reversed_components = to_numpy(std::move(r.reversed_components));
  return o;
}

Remap to_remap(VertexRemap&& r) {
  Remap m;
  m.vertices = to_numpy_rows(std::move(r.points), 3);
  std::tie(m.offsets, m.indices) = faces_to_numpy(std::move(r.faces));
  m.vertex_map = to_numpy(std::move(r.vertex_map));
  m.source_vertex = to_numpy(std::move(r.source_vertex));
  m.face_source = to_numpy(std::move(r.face_source));
  m.n_merged = r.n_merged;
  m.degenerate_faces = to_numpy(std::move(r.degenerate_faces));
  return m;
}

Repaired to_repaired(FaceRepair&& r) {
  Repaired f;
  std::tie(f.offsets, f.indices) = faces_to_numpy(std::move(r.faces));
  f.face_source = to_numpy(std::move(r.face_source));
  f.removed_faces = to_numpy(std::move(r.removed_faces));
  f.repaired_faces = to_numpy(std::move(r.repaired_faces));
  f.fallback_faces = to_numpy(std::move(r.fallback_faces));
  f.n_triangulated = r.n_triangulated;
  return f;
}

void bind_results(py::module_& r) {
  py::class_<Orientation>(
      r, "Orientation",
      "Faces in CSR form (offsets, indices, int32) with the flipped faces, each face's "
      "component, the non-orientable components and the same-direction edges (k, 2); "
      "orient_outward fills each component's signed volume, closedness and the reversed ones (empty from "
      "orient_consistently).")
      .def_readonly("offsets", &Orientation::offsets)
      .def_readonly("indices", &Orientation::indices)
      .def_readonly("flipped_faces", &Orientation::flipped_faces)
      .def_readonly("face_component", &Orientation::face_component)
      .def_readonly("n_components", &Orientation::n_components)
      .def_readonly("nonorientable_components", &Orientation::nonorientable_components)
      .def_readonly("inconsistent_edges", &Orientation::inconsistent_edges)
      .def_readonly("component_volumes", &Orientation::component_volumes)
      .def_readonly("closed_components", &Orientation::closed_components)
      .def_readonly("reversed_components", &Orientation::reversed_components);
  py::class_<Remap>(r, "VertexRemap",
                    "Vertices (n, 3) and faces (CSR, int32) after renumbering: vertex_map (old -> new, -1 "
                    "removed), source_vertex (new -> old), face_source; weld_vertices fills n_merged and the "
                    "degenerate faces (0 and empty otherwise).")
      .def_readonly("vertices", &Remap::vertices)
      .def_readonly("offsets", &Remap::offsets)
      .def_readonly("indices", &Remap::indices)
      .def_readonly("vertex_map", &Remap::vertex_map)
      .def_readonly("source_vertex", &Remap::source_vertex)
      .def_readonly("face_source", &Remap::face_source)
      .def_readonly("n_merged", &Remap::n_merged)
      .def_readonly("degenerate_faces", &Remap::degenerate_faces);
  py::class_<Repaired>(r, "FaceRepair",
                       "Faces (CSR, int32) after removing or splitting faces: face_source (new -> old), the "
                       "removed, repaired and fallback faces, and how many faces were triangulated.")
      .def_readonly("offsets", &Repaired::offsets)
      .def_readonly("indices", &Repaired::indices)
      .def_readonly("face_source", &Repaired::face_source)
      .def_readonly("removed_faces", &Repaired::removed_faces)
      .def_readonly("repaired_faces", &Repaired::repaired_faces)
      .def_readonly("fallback_faces", &Repaired::fallback_faces)
      .def_readonly("n_triangulated", &Repaired::n_triangulated);
}

TriangulationMethod parse_method(const std::string& name) {
  if (name == "ear") return TriangulationMethod::Ear;
  if (name == "fan") return TriangulationMethod::Fan;
  throw InvalidInput("method must be 'ear' or 'fan', got '" + name + "'");
}

}  // namespace

void bind_repair(py::module_& m) {
  py::module_ r = m.def_submodule("repair", "Mesh repair over stored CSR arrays (see shapekit.repair).");
  bind_results(r);

  r.def(
      "orient_consistently",
      [](const IndexArray& offsets, const IndexArray& indices, std::size_t n_vertices) {
        const FaceListView faces = face_view(offsets, indices);
        return to_orientation(without_gil([&] { return orient_consistently(faces, n_vertices); }));
      },
      py::arg("offsets"), py::arg("indices"), py::arg("n_vertices"));

  r.def(
      "orient_outward",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return to_orientation(without_gil([&] { return orient_outward(mesh.points, mesh.n_vertices, mesh.faces); }));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"));

  r.def(
      "weld_vertices",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, double tolerance,
         bool remove_degenerate) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return to_remap(without_gil(
            [&] { return weld_vertices(mesh.points, mesh.n_vertices, mesh.faces, tolerance, remove_degenerate); }));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("tolerance") = 0.0,
      py::arg("remove_degenerate") = false);

  r.def(
      "remove_unreferenced_vertices",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return to_remap(
            without_gil([&] { return remove_unreferenced_vertices(mesh.points, mesh.n_vertices, mesh.faces); }));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"));

  r.def(
      "remove_degenerate_faces",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, double area_tolerance) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return to_repaired(without_gil(
            [&] { return remove_degenerate_faces(mesh.points, mesh.n_vertices, mesh.faces, area_tolerance); }));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("area_tolerance") = 0.0);

  r.def(
      "triangulate",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, const std::string& method) {
        const TriangulationMethod how = parse_method(method);
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return to_repaired(without_gil([&] { return triangulate(mesh.points, mesh.n_vertices, mesh.faces, how); }));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("method") = "ear");
}

}  // namespace shapekit::bindings
