#pragma once
// The topology report of a polygon mesh AS STORED: computed from CSR arrays, not from the
// half-edge structure, so non-manifold input (edges with three or more faces, pinch vertices,
// faces repeating a vertex) is described rather than split. The definitions are those of the
// plain-numpy reference, python/shapekit/reference/topology.py, which this mirrors exactly:
//
//   * edges: the distinct undirected pairs {u, v}, u != v, of the corners' half-edges
//     v_i -> v_{i+1}; an edge's face count is the number of half-edges on it. Boundary: count 1;
//     non-manifold: count > 2; inconsistently oriented: count 2, both half-edges the same way.
//   * fans: the corners at a vertex that (transitively) touch a common edge at that vertex, plus
//     the two corners of a degenerate half-edge u -> u. A pinch vertex has more than one fan.
//   * components: faces connected through shared vertices.
//   * boundary loops: one per connected component of the boundary-edge graph, walked by the
//     reference's pairing and splicing rule (ends paired within fans first, then across fans).
//   * genus: sum over components of (2 - chi_c - b_c) / 2 when edge-manifold, vertex-manifold
//     and orientable (and every term is a non-negative integer), otherwise undefined.
//   * area / signed volume: fan triangles (p_0, p_j, p_{j+1}) of every face.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit {

struct TopologyReport {
  std::size_t n_vertices = 0;  // stored vertices, unreferenced ones included
  std::size_t n_edges = 0;
  std::size_t n_faces = 0;
  std::size_t n_unreferenced_vertices = 0;
  std::size_t n_boundary_edges = 0;
  std::size_t n_boundary_loops = 0;
  // Row i is boundary loop i (vertex indices in walking order, first vertex not repeated);
  // loops are ordered by their smallest vertex.
  Csr boundary_loops;
  std::size_t n_components = 0;
  std::int64_t euler_characteristic = 0;  // V_referenced - E + F
  std::optional<std::int64_t> genus;      // empty where undefined
  bool is_closed = false;
  bool is_edge_manifold = true;
  bool is_vertex_manifold = true;
  bool is_orientable = true;
  bool is_consistently_oriented = true;
  std::vector<Index> nonmanifold_edges;     // (u, v) pairs flattened, u < v, lexicographic order
  std::vector<Index> nonmanifold_vertices;  // pinch vertices, ascending
  std::size_t n_inconsistent_edges = 0;     // count-2 edges whose half-edges run the same way
  std::optional<double> signed_volume;      // empty unless closed
  double area = 0.0;
  std::array<double, 6> bbox{};  // min x, y, z then max x, y, z; zeros without vertices
};

// points: n_vertices x 3 doubles, row-major. Throws InvalidInput for bad offsets (not starting at
// 0, a face with fewer than 3 corners), indices out of range or non-finite coordinates. Parallel
// (TBB); the result does not depend on the number of threads. O(V + C) for C corners, plus a
// small sort per vertex of high valence.
TopologyReport compute_topology(const double* points, std::size_t n_vertices, FaceListView faces);

}  // namespace shapekit
