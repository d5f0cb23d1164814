#pragma once
// Rounding an exact solid's points to double and putting the rounded arrays in canonical order:
// shared by ExactSolid::to_arrays (boolean.cpp) and a CSG tree's local update (box_cut.cpp).
#include <CGAL/Bbox_3.h>
#include <CGAL/number_utils.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <tuple>
#include <vector>

#include "exact.hpp"
#include "shapekit/mesh_arrays.hpp"

namespace shapekit::csg {

// p rounded to double into r[0..2], each coordinate from its exact value: CGAL's to_double
// takes a lazy number's interval midpoint when the interval is narrow, and how narrow depends
// on which predicates happened to refine it (on the threads' schedule), so the same solid could
// round differently. (On the point's interval and exact forms: p.x() would build a lazy number
// per call.) Returns whether rounding moved the point: an input vertex keeps its point interval
// [x, x], and only triangles with a moved vertex need float64's self-intersection test.
inline bool round_point(const ExactPoint& p, double* r) {
  const auto& approx = p.approx();
  bool moved = false;
  for (int i = 0; i < 3; ++i)
    if (!CGAL::fit_in_double(approx[i], r[i])) moved = true;
  if (moved) {
    const auto& exact = p.exact();
    for (int i = 0; i < 3; ++i)
      if (!CGAL::fit_in_double(approx[i], r[i])) r[i] = CGAL::to_double(exact[i]);
  }
  return moved;
}

// The box of one rounded point (3 coordinates).
inline CGAL::Bbox_3 point_box(const double* p) { return CGAL::Bbox_3(p[0], p[1], p[2], p[0], p[1], p[2]); }

// The diagonal of a box of rounded points: times kSliverTolerance, the cleaning's tolerance.
// One formula for to_arrays and a local update's arrays, which must agree on it to the bit.
inline double diagonal_of(const CGAL::Bbox_3& b) {
  return std::sqrt(CGAL::square(b.xmax() - b.xmin()) + CGAL::square(b.ymax() - b.ymin()) +
                   CGAL::square(b.zmax() - b.zmin()));
}

// Renumbers the vertices of `triangles` (3 indices each) over `points` (n x 3) in lexicographic
// (x, y, z) order, ties in the order `tie_less` gives (stable: as they were where it gives
// none), and puts the triangles, each rotated to start at its smallest vertex (orientation
// kept), in lexicographic order. Returns the old index of each new vertex; with `face_order`,
// the old index of each new triangle there too. The order then depends only on the geometry,
// not on the order corefinement's threads wrote the mesh in. O(n log n).
template <class TieLess>
std::vector<Index> canonical_order(std::vector<double>& points, std::vector<Index>& triangles, TieLess tie_less,
                                   std::vector<Index>* face_order = nullptr) {
  const std::size_t n_points = points.size() / 3, n_faces = triangles.size() / 3;
  std::vector<Index> by_position(n_points);
  std::iota(by_position.begin(), by_position.end(), Index(0));
  auto xyz = [&](Index v) { return std::tie(points[3 * v], points[3 * v + 1], points[3 * v + 2]); };
  std::stable_sort(by_position.begin(), by_position.end(), [&](Index a, Index b) {
    const auto pa = xyz(a), pb = xyz(b);
    return pa < pb || (pa == pb && tie_less(a, b));
  });
  std::vector<Index> rank(n_points);
  std::vector<double> sorted(points.size());
  for (std::size_t r = 0; r < n_points; ++r) {
    rank[by_position[r]] = Index(r);
    std::copy_n(&points[3 * std::size_t(by_position[r])], 3, &sorted[3 * r]);
  }
  std::vector<std::array<Index, 4>> faces(n_faces);  // the corners, then the old index
  for (std::size_t f = 0; f < n_faces; ++f) {
    auto& face = faces[f];
    for (std::size_t c = 0; c < 3; ++c) face[c] = rank[triangles[3 * f + c]];
    std::rotate(face.begin(), std::min_element(face.begin(), face.begin() + 3), face.begin() + 3);
    face[3] = Index(f);
  }
  std::sort(faces.begin(), faces.end());
  points = std::move(sorted);
  for (std::size_t f = 0; f < n_faces; ++f) std::copy_n(faces[f].begin(), 3, &triangles[3 * f]);
  if (face_order) {
    face_order->resize(n_faces);
    for (std::size_t f = 0; f < n_faces; ++f) (*face_order)[f] = faces[f][3];
  }
  return by_position;
}

// Arrays in canonical order (faces are triangles).
inline void canonical_order(MeshArrays& m) {
  canonical_order(m.points, m.faces.indices, [](Index, Index) { return false; });
}

}  // namespace shapekit::csg
