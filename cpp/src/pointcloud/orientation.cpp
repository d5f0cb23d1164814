// Consistent orientation of normals: the minimum-spanning-tree walk over the k-NN graph, the
// flips of outvoted points, each connected part turned outward by its votes; and turning every
// normal towards a viewpoint.
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <numeric>
#include <queue>
#include <string>

#include "io/detail.hpp"
#include "pointcloud/detail.hpp"
#include "shapekit/error.hpp"

namespace shapekit::pointcloud {

using detail::knn_graph;
using detail::KnnGraph;
using detail::parallel_rows;

namespace {

// How well the normals of v and w agree as samples of one smooth surface: the normal at v
// mirrored in the plane that bisects the edge v-w (what a circular arc through both points
// would have at w) dotted with the normal at w, n_v . n_w - 2 (n_v . e)(n_w . e) for the unit
// edge direction e. Near +1: consistent as they are; near -1: consistent once one is flipped;
// near 0: no evidence. Across a thin part the edge runs along both normals and the mirror
// turns n_v round, so the two sides come out opposite as they are; along the tangent plane it
// is n_v . n_w. Flipping either normal flips its sign.
double edge_agreement(const double* xyz, const double* normals, std::size_t v, std::size_t w, double& along) {
  const double* p = xyz + 3 * v;
  const double* q = xyz + 3 * w;
  const double* nv = normals + 3 * v;
  const double* nw = normals + 3 * w;
  const double e[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
  const double length2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
  const double dot = nv[0] * nw[0] + nv[1] * nw[1] + nv[2] * nw[2];
  if (!(length2 > 0)) {
    along = 0;
    return dot;
  }
  const double inv = 1.0 / std::sqrt(length2);
  const double ev = (nv[0] * e[0] + nv[1] * e[1] + nv[2] * e[2]) * inv;
  const double ew = (nw[0] * e[0] + nw[1] * e[1] + nw[2] * e[2]) * inv;
  along = 0.5 * (std::fabs(ev) + std::fabs(ew));
  return dot - 2.0 * ev * ew;
}

// The 26 directions towards the faces, edges and corners of a cube, unit length.
std::vector<std::array<double, 3>> cube_directions() {
  std::vector<std::array<double, 3>> out;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) {
        if (x == 0 && y == 0 && z == 0) continue;
        const double inv = 1.0 / std::sqrt(static_cast<double>(x * x + y * y + z * z));
        out.push_back({x * inv, y * inv, z * inv});
      }
  return out;
}

// The outward vote of one connected part (members, with normals already consistent): for each
// of the 26 cube directions u, the 1 + m / 1000 points farthest along u (ties by index) lie on
// the part's convex hull, where an outward normal has n . u > 0; the sum of their n . u over
// all directions. Returns the vote and the sum of |n . u|. One pass over the members per
// direction, keeping the farthest in a bounded heap.
std::pair<double, double> outward_vote(const double* xyz, const double* normals, std::vector<Index>& members) {
  static const std::vector<std::array<double, 3>> directions = cube_directions();
  std::sort(members.begin(), members.end());  // streaming through the points in memory order
  const std::size_t top = std::min(members.size(), 1 + members.size() / 1000);
  auto vote_along = [&](const std::array<double, 3>& u) {
    // The `top` smallest (-projection, index) pairs; heap.front() is the largest of them.
    std::vector<std::pair<double, Index>> heap;
    heap.reserve(top + 1);
    for (Index i : members) {
      const double* p = xyz + 3 * static_cast<std::size_t>(i);
      const std::pair<double, Index> key{-(u[0] * p[0] + u[1] * p[1] + u[2] * p[2]), i};
      if (heap.size() < top) {
        heap.push_back(key);
        std::push_heap(heap.begin(), heap.end());
      } else if (key < heap.front()) {
        std::pop_heap(heap.begin(), heap.end());
        heap.back() = key;
        std::push_heap(heap.begin(), heap.end());
      }
    }
    std::pair<double, double> sum{0.0, 0.0};
    for (const auto& [value, i] : heap) {
      const double* nv = normals + 3 * static_cast<std::size_t>(i);
      const double along = u[0] * nv[0] + u[1] * nv[1] + u[2] * nv[2];
      sum.first += along;
      sum.second += std::fabs(along);
    }
    return sum;
  };
  std::vector<std::pair<double, double>> per_direction(directions.size());
  auto one = [&](std::size_t d) { per_direction[d] = vote_along(directions[d]); };
  if (members.size() < 4096) {
    for (std::size_t d = 0; d < directions.size(); ++d) one(d);
  } else {
    tbb::parallel_for(std::size_t{0}, directions.size(), one);
  }
  std::pair<double, double> sum{0.0, 0.0};
  for (const auto& [vote, weight] : per_direction) {  // in direction order: deterministic
    sum.first += vote;
    sum.second += weight;
  }
  return sum;
}

// The enclosed-volume vote of one connected part: sum over its points of (p - c) . n x
// spacing^2 (c the part's centroid, spacing^2 standing for the area a point samples), which is
// 3 x the volume the oriented samples enclose (the divergence theorem), positive when they point
// outward; every point votes, so flipped clusters and sideways normals at tips sway it little.
// Returns the vote and the sum of the terms' magnitudes.
std::pair<double, double> volume_vote(const double* xyz, const double* normals, const double* spacing,
                                      const std::vector<Index>& members) {
  double c[3] = {0.0, 0.0, 0.0};
  for (Index i : members)
    for (int d = 0; d < 3; ++d) c[d] += xyz[3 * static_cast<std::size_t>(i) + d];
  for (double& x : c) x /= static_cast<double>(members.size());
  std::pair<double, double> sum{0.0, 0.0};
  for (Index m : members) {
    const auto i = static_cast<std::size_t>(m);
    double term = 0;
    for (int d = 0; d < 3; ++d) term += (xyz[3 * i + d] - c[d]) * normals[3 * i + d];
    term *= spacing[i] * spacing[i];
    sum.first += term;
    sum.second += std::fabs(term);
  }
  return sum;
}

// orient_normals_mst on the k-NN graph of its points (rows of k = min(k + 1, n) points, each
// itself first), which it consumes.
std::size_t orient_on_graph(const KdTree& tree, double* normals, KnnGraph&& knn) {
  const std::size_t n = tree.size();
  const std::size_t k = knn.width;
  const double* xyz = tree.points();
  std::vector<Index> graph = std::move(knn.indices);
  std::vector<double> spacing(n);
  for (std::size_t i = 0; i < n; ++i) spacing[i] = std::sqrt(knn.d2[i * k + k / 2]);  // the median neighbour's distance
  knn.d2 = {};
  // Edge weights (Hoppe et al.'s 1 - |n_v . n_w|, with the mirrored agreement above in place
  // of n_v . n_w): strong evidence first. Edges along the normals (|n . e| large) are penalised
  // by that amount: on noisy samples of a flat part they join points stacked along the normal,
  // where the mirror would flip. Edges longer than 1.5 x the shorter of the two points' median
  // neighbour distances (from a dense side across a gap or a thin part to a sparse one) come
  // after all others, joining only what the short ones leave apart. Nothing here changes when
  // v or w flips, so the tree is fixed before any flip.
  auto edge_weight = [&](std::size_t v, std::size_t w) {
    double along = 0;
    const double agreement = edge_agreement(xyz, normals, v, w, along);
    double length2 = 0;
    for (int d = 0; d < 3; ++d) length2 += (xyz[3 * w + d] - xyz[3 * v + d]) * (xyz[3 * w + d] - xyz[3 * v + d]);
    const double cap = 1.5 * std::min(spacing[v], spacing[w]);
    return 1.0 - std::fabs(agreement) + along + (length2 > cap * cap ? 3.0 : 0.0);
  };
  // Each unordered k-NN pair once (i < j, or j's list lacks i), weighed in parallel.
  struct Edge {
    double weight;
    Index a, b;
    bool operator<(const Edge& o) const {
      return weight != o.weight ? weight < o.weight : a != o.a ? a < o.a : b < o.b;
    }
  };
  auto listed = [&](std::size_t i, std::size_t j) {  // whether i is among j's neighbours
    const Index* row = graph.data() + j * k;
    return std::find(row, row + k, static_cast<Index>(i)) != row + k;
  };
  std::vector<char> kept(n * k);
  std::vector<std::size_t> first(n + 1, 0);
  // Both passes visit the points in the tree's leaf order, so that the neighbours' rows,
  // points and normals they read are mostly in cache (measured 2x faster on 300k scan points).
  parallel_rows(
      n,
      [&](std::size_t i) {
        for (std::size_t c = 0; c < k; ++c) {
          const auto j = static_cast<std::size_t>(graph[i * k + c]);
          kept[i * k + c] = j != i && (i < j || !listed(i, j));
          first[i + 1] += kept[i * k + c];
        }
      },
      tree.leaf_order());
  std::partial_sum(first.begin(), first.end(), first.begin());
  std::vector<Edge> edges(first[n]);
  parallel_rows(
      n,
      [&](std::size_t i) {
        std::size_t at = first[i];
        for (std::size_t c = 0; c < k; ++c) {
          const auto j = static_cast<std::size_t>(graph[i * k + c]);
          if (kept[i * k + c])
            edges[at++] = {edge_weight(i, j), static_cast<Index>(std::min(i, j)), static_cast<Index>(std::max(i, j))};
        }
      },
      tree.leaf_order());
  graph = {};
  kept = {};
  // Kruskal on the sorted edges with a union-find: the minimum spanning forest, O(E log E)
  // (the sort, on all cores). Ties are broken by vertex numbers, so the forest is deterministic.
  tbb::parallel_sort(edges.begin(), edges.end());
  std::vector<Index> root(n);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](Index v) {
    while (root[v] != v) v = root[v] = root[root[v]];  // path halving
    return v;
  };
  Csr tree_edges;
  tree_edges.offsets.assign(n + 1, 0);
  std::vector<std::pair<Index, Index>> forest;
  forest.reserve(n);
  for (const Edge& e : edges) {
    const Index ra = find(e.a), rb = find(e.b);
    if (ra == rb) continue;
    root[ra] = rb;
    forest.emplace_back(e.a, e.b);
    ++tree_edges.offsets[e.a + 1];
    ++tree_edges.offsets[e.b + 1];
  }
  // Every k-NN edge by its ends, for the local vote after the walk.
  Csr adjacency;
  adjacency.offsets.assign(n + 1, 0);
  for (const Edge& e : edges) {
    ++adjacency.offsets[e.a + 1];
    ++adjacency.offsets[e.b + 1];
  }
  std::partial_sum(adjacency.offsets.begin(), adjacency.offsets.end(), adjacency.offsets.begin());
  adjacency.indices.resize(2 * edges.size());
  {
    std::vector<Index> fill(adjacency.offsets.begin(), adjacency.offsets.end() - 1);
    for (const Edge& e : edges) {
      adjacency.indices[static_cast<std::size_t>(fill[e.a]++)] = e.b;
      adjacency.indices[static_cast<std::size_t>(fill[e.b]++)] = e.a;
    }
  }
  edges = {};
  std::partial_sum(tree_edges.offsets.begin(), tree_edges.offsets.end(), tree_edges.offsets.begin());
  tree_edges.indices.resize(2 * forest.size());
  {
    std::vector<Index> fill(tree_edges.offsets.begin(), tree_edges.offsets.end() - 1);
    for (const auto& [a, b] : forest) {
      tree_edges.indices[static_cast<std::size_t>(fill[a]++)] = b;
      tree_edges.indices[static_cast<std::size_t>(fill[b]++)] = a;
    }
  }
  forest = {};
  // Walk each tree from its lowest-numbered point, turning every normal to agree with its
  // parent's (the sign of the mirrored agreement), and list each tree's points.
  std::vector<char> done(n, 0);
  std::vector<char> negated(n, 0);
  auto flip = [&](std::size_t i) {
    for (int d = 0; d < 3; ++d) normals[3 * i + d] = -normals[3 * i + d];
    negated[i] ^= 1;
  };
  std::vector<Index> stack, members;
  double unused = 0;
  // Whether v's k-NN edges vote against its sign: their mirrored agreements sum below zero, by
  // more than a millionth of their magnitudes (rounding decides nothing).
  auto outvoted = [&](std::size_t v) {
    double score = 0, magnitude = 0, along = 0;
    for (Index a = adjacency.offsets[v]; a < adjacency.offsets[v + 1]; ++a) {
      const auto w = static_cast<std::size_t>(adjacency.indices[static_cast<std::size_t>(a)]);
      const double agreement = edge_agreement(xyz, normals, v, w, along);
      score += agreement;
      magnitude += std::fabs(agreement);
    }
    return score < -1e-6 * magnitude;
  };
  std::vector<Index> tree_start, grouped;  // each tree's points, one tree after another
  grouped.reserve(n);
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (done[seed]) continue;
    done[seed] = 1;
    tree_start.push_back(static_cast<Index>(grouped.size()));
    stack.assign(1, static_cast<Index>(seed));
    while (!stack.empty()) {
      const auto v = static_cast<std::size_t>(stack.back());
      stack.pop_back();
      grouped.push_back(static_cast<Index>(v));
      for (Index a = tree_edges.offsets[v]; a < tree_edges.offsets[v + 1]; ++a) {
        const auto w = static_cast<std::size_t>(tree_edges.indices[static_cast<std::size_t>(a)]);
        if (done[w]) continue;
        done[w] = 1;
        if (edge_agreement(xyz, normals, v, w, unused) < 0) flip(w);
        stack.push_back(static_cast<Index>(w));
      }
    }
  }
  tree_start.push_back(static_cast<Index>(grouped.size()));
  // The walk decides each sign by one edge, so a wrong turn (across a thin part, where normals
  // lie sideways) carries a whole branch with it: clusters of a few points turned against all
  // their surroundings. Then each point votes with its k-NN edges: it flips when the sum of its
  // mirrored agreements is negative (outvoted), and its neighbours vote again, first in, first
  // out from the points outvoted at first, in index order. The agreements are symmetric, so
  // each flip lowers the sum over all edges and the votes end; edges stay within a tree, so
  // the trees vote independently. O(E) on all cores (in the leaf order) plus O(k) a flip.
  std::vector<char> queued(n, 0);
  parallel_rows(
      n, [&](std::size_t i) { queued[i] = outvoted(i); }, tree.leaf_order());
  std::deque<Index> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (queued[i]) queue.push_back(static_cast<Index>(i));
  while (!queue.empty()) {
    const auto v = static_cast<std::size_t>(queue.front());
    queue.pop_front();
    queued[v] = 0;
    if (!outvoted(v)) continue;
    flip(v);
    for (Index a = adjacency.offsets[v]; a < adjacency.offsets[v + 1]; ++a) {
      const Index w = adjacency.indices[static_cast<std::size_t>(a)];
      if (queued[static_cast<std::size_t>(w)]) continue;
      queued[static_cast<std::size_t>(w)] = 1;
      queue.push_back(w);
    }
  }
  adjacency = {};
  for (std::size_t t = 0; t + 1 < tree_start.size(); ++t) {
    members.assign(grouped.begin() + tree_start[t], grouped.begin() + tree_start[t + 1]);
    // The global sign of the tree, by three votes in turn, each deciding where its lead is at
    // least a fifth of its weight: the enclosed volume (every point's), the extreme points'
    // (the hull's) and the mean normal up (+z; open, flat or saddle-like sheets), then the
    // extreme points' by any margin.
    const auto [vote, weight] = outward_vote(xyz, normals, members);  // sorts the members
    const auto [volume, volume_weight] = volume_vote(xyz, normals, spacing.data(), members);
    double up = 0;
    for (Index i : members) up += normals[3 * static_cast<std::size_t>(i) + 2];
    const bool inward = std::fabs(volume) > 0.2 * volume_weight     ? volume < 0
                        : std::fabs(vote) > 0.2 * weight || up == 0 ? vote < 0
                                                                    : up < 0;
    if (inward)
      for (Index i : members) flip(static_cast<std::size_t>(i));
  }
  return static_cast<std::size_t>(std::count(negated.begin(), negated.end(), 1));
}

}  // namespace

std::size_t orient_normals_mst(const KdTree& tree, double* normals, std::size_t k) {
  const std::size_t n = tree.size();
  for (std::size_t i = 0; i < 3 * n; ++i)
    if (!std::isfinite(normals[i]))
      throw InvalidInput("normal " + std::to_string(i / 3) + " has a non-finite value " +
                         io::detail::format_double(normals[i]));
  if (n == 1) {
    const bool flip = normals[2] < 0;
    if (flip)
      for (int d = 0; d < 3; ++d) normals[d] = -normals[d];
    return flip ? 1 : 0;
  }
  return orient_on_graph(tree, normals, knn_graph(tree, std::min(k + 1, n)));  // +1: each point finds itself first
}

std::vector<double> oriented_normals(const KdTree& tree, std::size_t k, int degree) {
  KnnGraph knn;
  knn.width = std::min(k + 1, tree.size());
  std::vector<double> normals =
      degree == 0 ? detail::pca_normals(tree, k, &knn) : detail::jet_normals(tree, k, degree, &knn);
  orient_on_graph(tree, normals.data(), std::move(knn));
  return normals;
}

std::size_t orient_normals_towards(const double* xyz, std::size_t n, double* normals, const double viewpoint[3]) {
  std::size_t flipped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0;
    for (int d = 0; d < 3; ++d) s += normals[3 * i + d] * (viewpoint[d] - xyz[3 * i + d]);
    if (s < 0) {
      for (int d = 0; d < 3; ++d) normals[3 * i + d] = -normals[3 * i + d];
      ++flipped;
    }
  }
  return flipped;
}

}  // namespace shapekit::pointcloud
