// Meshes as graphs (see graph.hpp).
#include "shapekit/graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <string>
#include <utility>

#include "shapekit/edges.hpp"
#include "shapekit/error.hpp"

namespace shapekit::graph {

namespace {

void check_edges(const Index* edges, std::size_t n_edges, std::size_t n_points) {
  for (std::size_t i = 0; i < 2 * n_edges; ++i)
    if (edges[i] < 0 || static_cast<std::size_t>(edges[i]) >= n_points)
      throw InvalidInput("edge " + std::to_string(i / 2) + " refers to vertex " + std::to_string(edges[i]) +
                         " but there are " + std::to_string(n_points) + " vertices");
}

}  // namespace

std::vector<Index> mesh_edges(std::size_t n_points, FaceListView faces) {
  std::vector<std::uint64_t> keys;
  keys.reserve(faces.n_corners());
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    if (faces.size(f) < 1) throw InvalidInput("face " + std::to_string(f) + " has no corners");
    for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) {
      const Index u = faces.indices[c], v = faces.indices[faces.next_corner(f, c)];
      if (u < 0 || static_cast<std::size_t>(u) >= n_points)
        throw InvalidInput("face " + std::to_string(f) + " refers to vertex " + std::to_string(u) + " but there are " +
                           std::to_string(n_points) + " vertices");
      if (u == v) continue;
      const auto lo = static_cast<std::uint64_t>(std::min(u, v)), hi = static_cast<std::uint64_t>(std::max(u, v));
      keys.push_back(lo << 32 | hi);
    }
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<Index> edges(2 * keys.size());
  for (std::size_t e = 0; e < keys.size(); ++e) {
    edges[2 * e] = static_cast<Index>(keys[e] >> 32);
    edges[2 * e + 1] = static_cast<Index>(keys[e] & 0xffffffffu);
  }
  return edges;
}

ShortestPaths dijkstra(const double* points, std::size_t n_points, const Index* edges, std::size_t n_edges,
                       const Index* sources, std::size_t n_sources, Index target) {
  check_edges(edges, n_edges, n_points);
  if (target >= 0 && static_cast<std::size_t>(target) >= n_points)
    throw InvalidInput("target vertex " + std::to_string(target) + " is out of range (" + std::to_string(n_points) +
                       " vertices)");
  for (std::size_t i = 0; i < n_sources; ++i)
    if (sources[i] < 0 || static_cast<std::size_t>(sources[i]) >= n_points)
      throw InvalidInput("source vertex " + std::to_string(sources[i]) + " is out of range (" +
                         std::to_string(n_points) + " vertices)");
  // CSR adjacency with the weight beside every neighbour.
  std::vector<std::size_t> offsets(n_points + 1, 0);
  for (std::size_t e = 0; e < n_edges; ++e) ++offsets[edges[2 * e] + 1], ++offsets[edges[2 * e + 1] + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<std::pair<Index, double>> adjacent(offsets.back());
  std::vector<std::size_t> fill(offsets.begin(), offsets.end() - 1);
  for (std::size_t e = 0; e < n_edges; ++e) {
    const Index u = edges[2 * e], v = edges[2 * e + 1];
    double w = 1.0;
    if (points) {
      const double* a = points + 3 * u;
      const double* b = points + 3 * v;
      w = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
      if (!std::isfinite(w))
        throw InvalidInput("edge " + std::to_string(e) + " (" + std::to_string(u) + ", " + std::to_string(v) +
                           ") has a length that is not finite");
    }
    adjacent[fill[u]++] = {v, w};
    adjacent[fill[v]++] = {u, w};
  }
  ShortestPaths out{std::vector<double>(n_points, std::numeric_limits<double>::infinity()),
                    std::vector<Index>(n_points, -1)};
  using Entry = std::pair<double, Index>;  // (distance, vertex): the smaller vertex first on ties
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (std::size_t i = 0; i < n_sources; ++i) {
    out.distance[sources[i]] = 0.0;
    queue.push({0.0, sources[i]});
  }
  std::vector<char> settled(n_points, 0);
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (settled[u]) continue;
    settled[u] = 1;
    if (u == target) break;
    for (std::size_t k = offsets[u]; k < offsets[u + 1]; ++k) {
      const auto [v, w] = adjacent[k];
      const double candidate = d + w;
      if (candidate < out.distance[v] || (candidate == out.distance[v] && !settled[v] && u < out.previous[v])) {
        out.distance[v] = candidate;
        out.previous[v] = u;
        queue.push({candidate, v});
      }
    }
  }
  return out;
}

std::vector<Index> components(std::size_t n_points, const Index* edges, std::size_t n_edges) {
  check_edges(edges, n_edges, n_points);
  UnionFind sets(n_points);  // each set's root is its smallest vertex
  for (std::size_t e = 0; e < n_edges; ++e) sets.unite(edges[2 * e], edges[2 * e + 1]);
  std::vector<Index> label(n_points, -1), root_label(n_points, -1);
  Index next = 0;
  for (std::size_t v = 0; v < n_points; ++v) {
    const Index r = sets.find(static_cast<Index>(v));
    if (root_label[r] < 0) root_label[r] = next++;
    label[v] = root_label[r];
  }
  return label;
}

}  // namespace shapekit::graph
