// Bindings of the polygon predicates and geometric manifold checks (shapekit::polygons). GIL released.
#include "shapekit/polygons.hpp"

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

void bind_polygons(py::module_& parent) {
  py::module_ m = parent.def_submodule("polygons", "Polygon mesh checks and bilinear coordinates (shapekit.polygons).");
  m.def(
      "self_intersections",
      [](const PointArray& xy, std::size_t max_pairs) {
        if (xy.ndim() != 2 || xy.shape(1) != 2) throw InvalidInput("the polygon must have shape (n, 2)");
        return to_numpy_rows(
            without_gil([&] { return polygons::self_intersections(xy.data(), xy.shape(0), max_pairs); }), 2);
      },
      py::arg("xy"), py::arg("max_pairs"),
      "Edge pairs (i, j) of a closed plane polygon that meet where they should not.");
  m.def(
      "t_vertices",
      [](const PointArray& points, const IndexArray& edges, double tolerance) {
        const double* p = point_data(points, "vertices");
        if (edges.ndim() != 2 || edges.shape(1) != 2) throw InvalidInput("edges must have shape (m, 2)");
        return to_numpy_rows(without_gil([&] {
                               return polygons::t_vertices(p, points.shape(0), edges.data(), edges.shape(0), tolerance);
                             }),
                             3);
      },
      py::arg("points"), py::arg("edges"), py::arg("tolerance"), "Rows (vertex, u, v): vertices inside edge {u, v}.");
  m.def(
      "overlapping_faces",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, double tolerance) {
        const double* p = point_data(points, "vertices");
        const FaceListView faces = face_view(offsets, indices);
        return to_numpy_rows(
            without_gil([&] { return polygons::overlapping_faces(p, points.shape(0), faces, tolerance); }), 2);
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("tolerance"),
      "Face pairs (f, g) that are coplanar and share area.");
  m.def(
      "bilinear_coordinates",
      [](const PointArray& quads, const PointArray& points, int iterations) {
        if (quads.ndim() != 3 || quads.shape(1) != 4 || (quads.shape(2) != 2 && quads.shape(2) != 3))
          throw InvalidInput("quads must have shape (n, 4, dim) with dim 2 or 3");
        const auto n = static_cast<std::size_t>(quads.shape(0));
        const int dim = static_cast<int>(quads.shape(2));
        if (points.ndim() != 2 || static_cast<std::size_t>(points.shape(0)) != n || points.shape(1) != dim)
          throw InvalidInput("points must have shape (n, dim), one per quad");
        return to_numpy_rows(without_gil([&] {
                               return polygons::bilinear_coordinates(quads.data(), points.data(), n, dim, iterations);
                             }),
                             2);
      },
      py::arg("quads"), py::arg("points"), py::arg("iterations"), "(n, 2) bilinear parameters (u, v) of the points.");
}

}  // namespace shapekit::bindings
