// Bindings of the textbook mesh data structures (shapekit/structures.hpp) as the submodule
// _core.structures. Every conversion releases the GIL; results move into numpy without copies.
#include "shapekit/structures.hpp"

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {}  // namespace

void bind_structures(py::module_& m) {
  py::module_ s = m.def_submodule("structures", "Textbook mesh data structures converted from a HalfEdgeMesh.");

  s.def(
      "triangle_soup",
      [](const HalfEdgeMesh& mesh) {
        TriangleSoup soup = without_gil([&] { return triangle_soup(mesh); });
        const auto t = static_cast<py::ssize_t>(soup.corners.size() / 9);
        // Empty only for triangle meshes: every polygon gives at least one triangle.
        py::object face_of_triangle = py::none();
        if (!soup.face_of_triangle.empty()) face_of_triangle = to_numpy(std::move(soup.face_of_triangle));
        return py::make_tuple(to_numpy(std::move(soup.corners), {t, 3, 3}), face_of_triangle);
      },
      py::arg("mesh"),
      "(t, 3, 3) float64 corner positions, and the (t,) face of each triangle (None for triangle meshes).");

  s.def(
      "fan_triangulation",
      [](const HalfEdgeMesh& mesh) {
        Triangulation t = without_gil([&] { return fan_triangulation(mesh.faces()); });
        return py::make_tuple(to_numpy_rows(std::move(t.triangles), 3), to_numpy(std::move(t.face_of_triangle)));
      },
      py::arg("mesh"), "(t, 3) int32 triangles of the faces' fan triangulation and the (t,) face of each.");

  s.def(
      "face_neighbors",
      [](const HalfEdgeMesh& mesh) { return to_numpy(without_gil([&] { return face_neighbors(mesh); })); },
      py::arg("mesh"),
      "Per corner (faces' CSR layout): the face across the side from the next corner to the one after (a "
      "triangle's side opposite the corner), -1 on the boundary.");

  s.def(
      "vertex_first_faces",
      [](const HalfEdgeMesh& mesh) { return to_numpy(without_gil([&] { return vertex_first_faces(mesh); })); },
      py::arg("mesh"), "Per vertex: the smallest-numbered face using it, -1 if isolated.");

  s.def(
      "winged_edge",
      [](const HalfEdgeMesh& mesh) {
        WingedEdge w = without_gil([&] { return winged_edge(mesh); });
        return py::make_tuple(to_numpy_rows(std::move(w.edges), WingedEdge::Width), to_numpy(std::move(w.vertex_edge)),
                              to_numpy(std::move(w.face_edge)));
      },
      py::arg("mesh"), "(e, 8) int32 winged-edge rows, (n,) vertex_edge, (m,) face_edge.");

  s.def(
      "quad_edge",
      [](const HalfEdgeMesh& mesh) {
        QuadEdge q = without_gil([&] { return quad_edge(mesh); });
        return py::make_tuple(to_numpy(std::move(q.onext)), to_numpy(std::move(q.data)),
                              to_numpy(std::move(q.vertex_edge)), to_numpy(std::move(q.face_edge)));
      },
      py::arg("mesh"), "Quad-edge: (4e,) onext, (4e,) data (origin vertex or face), (n,) vertex_edge, (m,) face_edge.");

  s.def(
      "quad_strips",
      [](const HalfEdgeMesh& mesh) { return csr_to_numpy(without_gil([&] { return quad_strips(mesh); })); },
      py::arg("mesh"), "Greedy quad strips of a quad mesh as CSR (offsets, rung vertex pairs).");

  s.def(
      "corner_table",
      [](const HalfEdgeMesh& mesh) {
        CornerTable c = without_gil([&] { return corner_table(mesh); });
        return py::make_tuple(to_numpy(std::move(c.V)), to_numpy(std::move(c.O)));
      },
      py::arg("mesh"), "V (3m,) corner -> vertex and O (3m,) opposite corner (-1 on the boundary).");

  s.def(
      "triangle_strips",
      [](const HalfEdgeMesh& mesh) { return csr_to_numpy(without_gil([&] { return triangle_strips(mesh); })); },
      py::arg("mesh"), "OpenMesh's stripifier: strips as CSR (offsets, vertex indices).");

  s.def(
      "triangle_fans",
      [](const HalfEdgeMesh& mesh) { return csr_to_numpy(without_gil([&] { return triangle_fans(mesh); })); },
      py::arg("mesh"), "Greedy fan cover: fans as CSR (offsets, centre then rim vertices).");

  py::class_<KernelStorage>(s, "KernelStorage",
                            "OpenMesh ArrayKernel storage in bytes: the size of one vertex, half-edge, edge and "
                            "face item, the connectivity, each property as (name, bytes), and the total.")
      .def_readonly("vertex_item", &KernelStorage::vertex_item)
      .def_readonly("halfedge_item", &KernelStorage::halfedge_item)
      .def_readonly("edge_item", &KernelStorage::edge_item)
      .def_readonly("face_item", &KernelStorage::face_item)
      .def_readonly("connectivity_bytes", &KernelStorage::connectivity_bytes)
      .def_readonly("properties", &KernelStorage::properties)
      .def_readonly("total_bytes", &KernelStorage::total_bytes);
  s.def(
      "kernel_storage", [](const HalfEdgeMesh& mesh) { return kernel_storage(mesh); }, py::arg("mesh"),
      "OpenMesh ArrayKernel storage of the mesh: item sizes, connectivity and property bytes.");
}

}  // namespace shapekit::bindings
