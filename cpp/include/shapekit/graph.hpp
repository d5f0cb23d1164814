#pragma once
// A polygon mesh read as a graph (V, E): its unique undirected edges, shortest edge paths by
// Dijkstra over edge lengths (or hop counts), and connected components. Everything works on the
// arrays (points, CSR faces); the half-edge structure is not needed, so non-manifold meshes and
// polygon soups are graphs too.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit::graph {

// The unique undirected edges {u, v}, u < v, of every face's consecutive corners (the closing
// corner included), sorted lexicographically: (n_edges, 2) row-major. Faces are checked
// (indices in [0, n_points)); repeated consecutive corners (u == v) make no edge.
std::vector<Index> mesh_edges(std::size_t n_points, FaceListView faces);

// Single- or multi-source shortest paths on the edge graph. Edge weights are the Euclidean
// lengths of the edges between `points` (unit weights when `points` is null: hop counts).
// `target` >= 0 stops the search once that vertex is settled (its distance and path are then
// final; other vertices' may not be). distance[v] is +inf for unreachable vertices and
// previous[v] is the vertex before v on a shortest path (-1 for sources and unreachable
// vertices). Ties are broken by the smaller vertex index, so paths are deterministic.
struct ShortestPaths {
  std::vector<double> distance;
  std::vector<Index> previous;
};
ShortestPaths dijkstra(const double* points, std::size_t n_points, const Index* edges, std::size_t n_edges,
                       const Index* sources, std::size_t n_sources, Index target);

// Connected-component label of every vertex (0, 1, ... in order of their smallest vertex);
// vertices on no edge get their own component.
std::vector<Index> components(std::size_t n_points, const Index* edges, std::size_t n_edges);

}  // namespace shapekit::graph
