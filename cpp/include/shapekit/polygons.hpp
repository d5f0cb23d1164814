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

}  // namespace shapekit::polygons
