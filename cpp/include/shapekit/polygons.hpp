#pragma once
// Polygons and the geometric side of manifoldness: edge self-intersections of a plane polygon,
// and on polygon meshes the T-vertices (a vertex inside another face's edge) and overlapping
// faces (coplanar faces sharing area), the two ways faces can meet other than in nothing, a
// common vertex or a common edge. Every check runs in C++ over a uniform grid, threaded by TBB.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit::polygons {

// Pairs (i, j), i < j, of edges of the closed plane polygon xy (n, 2) (edge i runs from point i
// to point i + 1 mod n) that meet where they should not: non-adjacent edges that touch or
// cross, and adjacent edges that overlap along a line (folding back). Stops after `max_pairs`
// pairs (0: no limit). Row-major (k, 2), sorted.
std::vector<Index> self_intersections(const double* xy, std::size_t n, std::size_t max_pairs);

// T-vertices: rows (vertex, u, v) with the vertex within `tolerance` of the inside of mesh edge
// {u, v} (u < v; its projection more than `tolerance` from both ends) and not u or v itself.
// `edges` (m, 2) are the mesh's unique edges. Sorted rows.
std::vector<Index> t_vertices(const double* points, std::size_t n_points, const Index* edges, std::size_t n_edges,
                              double tolerance);

// Overlapping faces: pairs (f, g), f < g, of faces (fan-triangulated from their first corner)
// with a triangle of f and one of g in one plane (every vertex of each within `tolerance` of
// the other's plane, normals parallel) whose interiors overlap by more than `tolerance` in
// every direction. Faces sharing an edge and folded flat onto each other count; neighbours
// side by side do not. Sorted rows.
std::vector<Index> overlapping_faces(const double* points, std::size_t n_points, FaceListView faces, double tolerance);

// Bilinear quads, as the course text shades quadrilaterals: the patch of corners a, b, c, d (in
// winding order) is p(u, v) = a + u e + v f + u v g with e = b - a, f = d - a, g = a - b + c - d,
// u, v in [0, 1] inside. bilinear_coordinates gives the (u, v) of point p (dim 2 or 3
// coordinates; quad: 4 * dim values) by `iterations` Newton steps on the normal equations of the
// 2 x dim system from (1/2, 1/2): in 3D a point off a nonplanar quad gets the parameters of its
// nearest patch point. A degenerate quad (zero area) gives NaN.
void bilinear_coordinates(const double* quad, const double* p, int dim, int iterations, double uv[2]);
// The same for n quads and n points, threaded: (n, 2).
std::vector<double> bilinear_coordinates(const double* quads, const double* points, std::size_t n, int dim,
                                         int iterations);

}  // namespace shapekit::polygons
