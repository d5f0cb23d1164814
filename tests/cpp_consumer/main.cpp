// Builds a cube from six quads with the installed shapekit::core and prints what the
// half-edge structure says about it; the Python test checks every number.
#include <shapekit/build_info.hpp>
#include <shapekit/mesh.hpp>

#include <cstdio>

int main() {
  const double points[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
  const shapekit::Index offsets[] = {0, 4, 8, 12, 16, 20, 24};
  const shapekit::Index corners[] = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7};
  const shapekit::HalfEdgeMesh cube(points, 8, shapekit::FaceListView(offsets, corners, 6));
  const std::vector<shapekit::Index> valence = cube.valence();
  std::printf("vertices %zu edges %zu faces %zu halfedges %zu valence0 %d\n", cube.n_vertices(), cube.n_edges(),
              cube.n_faces(), cube.n_halfedges(), valence[0]);
  for (const auto& [name, version] : shapekit::library_versions())
    std::printf("%s %s\n", name.c_str(), version.c_str());
  return 0;
}
