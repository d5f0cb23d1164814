// Bindings of meshes as graphs (shapekit::graph). GIL released.
#include "shapekit/graph.hpp"

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

const Index* edge_data(const IndexArray& edges) {
  if (edges.ndim() != 2 || edges.shape(1) != 2) throw InvalidInput("edges must have shape (m, 2)");
  return edges.data();
}

}  // namespace

void bind_graph(py::module_& parent) {
  py::module_ m = parent.def_submodule("graph", "Shortest paths and components on mesh edge graphs (shapekit.graph).");
  m.def(
      "mesh_edges",
      [](std::size_t n_points, const IndexArray& offsets, const IndexArray& indices) {
        const FaceListView faces = face_view(offsets, indices);
        return to_numpy_rows(without_gil([&] { return graph::mesh_edges(n_points, faces); }), 2);
      },
      py::arg("n_points"), py::arg("offsets"), py::arg("indices"),
      "Unique undirected edges (u < v), sorted: (m, 2) int32.");
  m.def(
      "dijkstra",
      [](const py::object& points, std::size_t n_points, const IndexArray& edges, const IndexArray& sources,
         Index target) {
        const Index* e = edge_data(edges);
        PointArray p;
        const double* xyz = nullptr;
        if (!points.is_none()) {
          p = points.cast<PointArray>();
          xyz = point_data(p, "points");
          if (static_cast<std::size_t>(p.shape(0)) != n_points) throw InvalidInput("points and n_points disagree");
        }
        if (sources.ndim() != 1) throw InvalidInput("sources must be 1-D");
        auto result = without_gil(
            [&] { return graph::dijkstra(xyz, n_points, e, edges.shape(0), sources.data(), sources.size(), target); });
        return py::make_tuple(to_numpy(std::move(result.distance)), to_numpy(std::move(result.previous)));
      },
      py::arg("points"), py::arg("n_points"), py::arg("edges"), py::arg("sources"), py::arg("target"),
      "Shortest paths: (distance, previous) per vertex.");
  m.def(
      "components",
      [](std::size_t n_points, const IndexArray& edges) {
        const Index* e = edge_data(edges);
        return to_numpy(without_gil([&] { return graph::components(n_points, e, edges.shape(0)); }));
      },
      py::arg("n_points"), py::arg("edges"), "Connected-component label per vertex.");
}

}  // namespace shapekit::bindings
