#pragma once
// Small meshes with known properties, as the flat arrays the public API takes.
#include <shapekit/types.hpp>

#include <cmath>
#include <vector>

namespace shapes {

struct Mesh {
  std::vector<double> points;  // n x 3
  std::vector<shapekit::Index> offsets{0};
  std::vector<shapekit::Index> indices;

  std::size_t n_vertices() const { return points.size() / 3; }
  std::size_t n_faces() const { return offsets.size() - 1; }
  shapekit::FaceListView faces() const { return {offsets.data(), indices.data(), n_faces()}; }
  void add_face(std::initializer_list<shapekit::Index> corners) {
    indices.insert(indices.end(), corners);
    offsets.push_back(static_cast<shapekit::Index>(indices.size()));
  }
};

// The corner tetrahedron 0, e_x, e_y, e_z, wound outward: volume 1/6, area 3/2 + sqrt(3)/2.
inline Mesh tetrahedron() {
  Mesh m;
  m.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.add_face({0, 2, 1});
  m.add_face({0, 1, 3});
  m.add_face({0, 3, 2});
  m.add_face({1, 2, 3});
  return m;
}

// The unit cube [0, 1]^3 of six outward quads; face 0 is the bottom (z = 0), face 1 the top.
inline Mesh cube() {
  Mesh m;
  m.points = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
  m.add_face({0, 3, 2, 1});
  m.add_face({4, 5, 6, 7});
  m.add_face({0, 1, 5, 4});
  m.add_face({1, 2, 6, 5});
  m.add_face({2, 3, 7, 6});
  m.add_face({3, 0, 4, 7});
  return m;
}

// A torus of n_major x n_minor quads (radii 2 and 0.5 about the z axis): V = F = n_major n_minor,
// E = 2 V, so the Euler characteristic is 0 and the genus 1.
inline Mesh torus(int n_major, int n_minor) {
  Mesh m;
  const double pi = std::acos(-1.0);
  for (int i = 0; i < n_major; ++i) {
    for (int j = 0; j < n_minor; ++j) {
      const double a = 2 * pi * i / n_major, b = 2 * pi * j / n_minor;
      m.points.insert(m.points.end(), {(2 + 0.5 * std::cos(b)) * std::cos(a), (2 + 0.5 * std::cos(b)) * std::sin(a),
                                       0.5 * std::sin(b)});
    }
  }
  const auto at = [&](int i, int j) { return static_cast<shapekit::Index>((i % n_major) * n_minor + j % n_minor); };
  for (int i = 0; i < n_major; ++i)
    for (int j = 0; j < n_minor; ++j) m.add_face({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
  return m;
}

}  // namespace shapes
