#pragma once
// Mesh repair over CSR arrays. Every helper works on the mesh AS STORED (points, offsets,
// indices), non-manifold input included, and returns the new arrays together with exactly what
// it changed. Inputs are validated (validate_points / validate_faces); nothing is modified in
// place. Face and vertex lists in the results are ascending unless stated otherwise.
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit {

// ------------------------------------------------------------------------------- orientation

// Flipping a face reverses its corners but keeps its first corner first:
// [v0, v1, ..., vk-1] -> [v0, vk-1, ..., v1].
struct OrientResult {
  Csr faces;                         // the faces, some flipped
  std::vector<Index> flipped_faces;  // faces whose winding differs from the input's
  // Components: faces joined across edges with exactly two face corners, numbered in order of
  // their lowest face (component 0 holds face 0).
  std::vector<Index> face_component;  // per face
  Index n_components = 0;
  std::vector<Index> nonorientable_components;  // components no flipping makes consistent
  // Two-face edges still traversed in the same direction (lo, hi pairs, flattened); only on
  // non-orientable components.
  std::vector<Index> inconsistent_edges;

  // Filled by orient_outward only, one entry per component:
  std::vector<double> component_volume;    // signed volume after the operation; NaN unless
                                           // the component is closed and orientable
  std::vector<char> component_closed;      // every edge of the component has two corners
  std::vector<Index> reversed_components;  // closed components flipped as a whole
};

// Per component, a BFS over the face graph across two-face edges (edges with one or with three
// or more corners are ignored): the lowest-index face keeps its winding and every other face
// is flipped iff needed so that each two-face edge is traversed in opposite directions.
OrientResult orient_consistently(FaceListView faces, std::size_t n_vertices);

// orient_consistently, then every closed, orientable component with negative signed volume is
// flipped as a whole.
OrientResult orient_outward(const double* points, std::size_t n_vertices, FaceListView faces);

// ------------------------------------------------------------------------------- vertices

struct VertexRemap {
  std::vector<double> points;        // n_new x 3
  Csr faces;                         // renumbered (and possibly fewer) faces
  std::vector<Index> vertex_map;     // old -> new, -1 for removed vertices (n_old,)
  std::vector<Index> source_vertex;  // new -> the old vertex it keeps (n_new,)
  // weld_vertices only:
  Index n_merged = 0;                   // n_old - n_new
  std::vector<Index> degenerate_faces;  // input faces left with < 3 distinct vertices
  std::vector<Index> face_source;       // new face -> input face
};

// Merges vertices within `tolerance` of each other (Euclidean distance <= tolerance; 0 merges
// exactly equal positions only). Clusters are formed by SINGLE LINKAGE: two vertices end up in
// one cluster when a chain of vertices, each within tolerance of the next, joins them (so a
// cluster can be wider than the tolerance). The lowest index of a cluster survives with its
// own position; survivors keep their relative order. Candidate pairs come from a uniform grid
// of cells of size `tolerance` (each vertex is checked against its own and neighbouring cells);
// tolerance 0 uses a sort on exact coordinates. Faces left with fewer than 3 distinct vertices
// are reported and, with remove_degenerate, dropped.
VertexRemap weld_vertices(const double* points, std::size_t n_vertices, FaceListView faces, double tolerance,
                          bool remove_degenerate);

// Drops the vertices no face refers to; survivors keep their relative order.
VertexRemap remove_unreferenced_vertices(const double* points, std::size_t n_vertices, FaceListView faces);

// ------------------------------------------------------------------------------- faces

struct FaceRepair {
  Csr faces;
  std::vector<Index> face_source;     // new face -> input face
  std::vector<Index> removed_faces;   // input faces dropped
  std::vector<Index> repaired_faces;  // input faces kept with repeated consecutive corners collapsed
  // triangulate only:
  std::vector<Index> fallback_faces;  // polygons ear clipping could not triangulate cleanly
  Index n_triangulated = 0;           // polygons with more than 3 corners that were split
};

// Consecutive repeats of a vertex (cyclically, last == first included) are collapsed. A face
// left with fewer than 3 distinct vertices, or whose area (half the norm of its Newell vector)
// is <= area_tolerance, is removed; a face that had a repeat collapsed and survives is
// repaired.
FaceRepair remove_degenerate_faces(const double* points, std::size_t n_vertices, FaceListView faces,
                                   double area_tolerance);

enum class TriangulationMethod { Fan, Ear };

// Polygons to triangles; triangles pass through unchanged. Fan: [v0, vi, vi+1]. Ear: ear
// clipping in the polygon's best-fit plane (normal by Newell's method), which handles
// non-convex simple polygons; every triangle is wound like the polygon. Among the ears it
// prefers those whose new diagonal is not already an edge of the mesh (or a diagonal made
// earlier), so as not to create edges with more than two faces. Polygons with no clean ear
// at some step (self-intersecting, zero Newell normal, ...) fall back to clipping the most
// convex corner and are reported in fallback_faces.
FaceRepair triangulate(const double* points, std::size_t n_vertices, FaceListView faces, TriangulationMethod method);

}  // namespace shapekit
