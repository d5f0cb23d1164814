// Bindings of the repair helpers (shapekit/repair.hpp) as the submodule _core.repair. Every
// function takes the stored arrays, releases the GIL and returns a dict of numpy arrays.
#include "shapekit/repair.hpp"

#include <pybind11/stl.h>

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

py::dict orient_dict(OrientResult&& r, bool outward) {
  py::dict d;
  auto faces = csr_to_numpy(std::move(r.faces));
  d["offsets"] = faces[0];
  d["indices"] = faces[1];
  d["flipped_faces"] = to_numpy(std::move(r.flipped_faces));
  d["face_component"] = to_numpy(std::move(r.face_component));
  d["n_components"] = r.n_components;
  d["nonorientable_components"] = to_numpy(std::move(r.nonorientable_components));
  d["inconsistent_edges"] = to_numpy_rows(std::move(r.inconsistent_edges), 2);
  if (outward) {
    d["component_volumes"] = to_numpy(std::move(r.component_volume));
    d["closed_components"] = to_bool_array(r.component_closed);
    d["reversed_components"] = to_numpy(std::move(r.reversed_components));
  }
  return d;
}

py::dict remap_dict(VertexRemap&& r, bool weld) {
  py::dict d;
  d["vertices"] = to_numpy_rows(std::move(r.points), 3);
  auto faces = csr_to_numpy(std::move(r.faces));
  d["offsets"] = faces[0];
  d["indices"] = faces[1];
  d["vertex_map"] = to_numpy(std::move(r.vertex_map));
  d["source_vertex"] = to_numpy(std::move(r.source_vertex));
  d["face_source"] = to_numpy(std::move(r.face_source));
  if (weld) {
    d["n_merged"] = r.n_merged;
    d["degenerate_faces"] = to_numpy(std::move(r.degenerate_faces));
  }
  return d;
}

py::dict repair_dict(FaceRepair&& r) {
  py::dict d;
  auto faces = csr_to_numpy(std::move(r.faces));
  d["offsets"] = faces[0];
  d["indices"] = faces[1];
  d["face_source"] = to_numpy(std::move(r.face_source));
  d["removed_faces"] = to_numpy(std::move(r.removed_faces));
  d["repaired_faces"] = to_numpy(std::move(r.repaired_faces));
  d["fallback_faces"] = to_numpy(std::move(r.fallback_faces));
  d["n_triangulated"] = r.n_triangulated;
  return d;
}

TriangulationMethod parse_method(const std::string& name) {
  if (name == "ear") return TriangulationMethod::Ear;
  if (name == "fan") return TriangulationMethod::Fan;
  throw InvalidInput("method must be 'ear' or 'fan', got '" + name + "'");
}

}  // namespace

void bind_repair(py::module_& m) {
  py::module_ r = m.def_submodule("repair", "Mesh repair over stored CSR arrays (see shapekit.repair).");

  r.def(
      "orient_consistently",
      [](const IndexArray& offsets, const IndexArray& indices, std::size_t n_vertices) {
        const FaceListView faces = face_view(offsets, indices);
        return orient_dict(without_gil([&] { return orient_consistently(faces, n_vertices); }), false);
      },
      py::arg("offsets"), py::arg("indices"), py::arg("n_vertices"));

  r.def(
      "orient_outward",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return orient_dict(without_gil([&] { return orient_outward(mesh.points, mesh.n_vertices, mesh.faces); }), true);
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"));

  r.def(
      "weld_vertices",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, double tolerance,
         bool remove_degenerate) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return remap_dict(
            without_gil(
                [&] { return weld_vertices(mesh.points, mesh.n_vertices, mesh.faces, tolerance, remove_degenerate); }),
            true);
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("tolerance") = 0.0,
      py::arg("remove_degenerate") = false);

  r.def(
      "remove_unreferenced_vertices",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return remap_dict(
            without_gil([&] { return remove_unreferenced_vertices(mesh.points, mesh.n_vertices, mesh.faces); }), false);
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"));

  r.def(
      "remove_degenerate_faces",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, double area_tolerance) {
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return repair_dict(without_gil(
            [&] { return remove_degenerate_faces(mesh.points, mesh.n_vertices, mesh.faces, area_tolerance); }));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("area_tolerance") = 0.0);

  r.def(
      "triangulate",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, const std::string& method) {
        const TriangulationMethod how = parse_method(method);
        const MeshArrays mesh = borrow_mesh(points, offsets, indices);
        return repair_dict(without_gil([&] { return triangulate(mesh.points, mesh.n_vertices, mesh.faces, how); }));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("method") = "ear");
}

}  // namespace shapekit::bindings
