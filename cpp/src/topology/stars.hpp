#pragma once
// Corner stars, the data every part of the topology report is computed from (internal to the
// core): the corners of each vertex bucketed together, and the local analysis of one vertex's
// star into its edges and fans. Defined inline: the per-vertex passes call them once per vertex.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <utility>
#include <vector>

#include "shapekit/topology.hpp"

namespace shapekit::topology::detail {

constexpr std::size_t kGrain = 1 << 13;

// fn(begin, end) over [0, n) in chunks of at least `grain`, in parallel when there are several.
template <class Fn>
void parallel_chunks(std::size_t n, std::size_t grain, Fn&& fn) {
  if (n == 0) return;
  if (n <= grain) {
    fn(std::size_t{0}, n);
    return;
  }
  using Range = tbb::blocked_range<std::size_t>;
  tbb::parallel_for(Range(0, n, grain), [&](const Range& r) { fn(r.begin(), r.end()); });
}

// A corner as seen from its vertex v: the previous and next vertex of its face. A neighbour equal
// to v (a degenerate half-edge) is stored negative: prev as -1, next as ~(the bucket slot of the
// next corner, which is at v too).
struct StarCorner {
  Index prev, next;
};

// Corners bucketed by vertex: star[start[v] .. start[v + 1]) are the corners at v in ascending
// corner order, so within a bucket the slot order is the corner order.
struct Stars {
  std::vector<Index> start;
  std::vector<Index> scratch;  // n_vertices + 1 entries, free for the caller's use
  std::unique_ptr<StarCorner[]> star;
};

struct Edge {
  Index w, count, n_out, slot;  // slot: a corner slot on the edge (the only one when count == 1)
  bool out;                     // that slot's half-edge leaves v
};

// Local analysis of one vertex: its edges {v, w} (runs of equal w) and its fans.
struct VertexScratch {
  std::vector<std::uint64_t> entries;  // (w << 32) | (corner slot << 1) | outgoing
  std::vector<Index> parent;           // local union-find over the corner slots
  std::vector<Edge> edges;
  Index n_edges = 0;
  Index find(Index x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(Index a, Index b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent[a] = b;
  }
};

// The common case, decided without sorting: following next vertex -> the corner having it as its
// previous vertex (the first such) runs once through all k corners and back. Then every
// neighbour is the next vertex of exactly one corner and the previous vertex of exactly one, so
// every edge at v has two opposite half-edges, and v has one fan.
inline bool closed_fan(const StarCorner* corners, Index k) {
  if (k < 2 || k > 32) return false;
  std::uint32_t visited = 0;
  Index i = 0;
  for (Index step = 0; step < k; ++step) {
    const Index w = corners[i].next;
    if (w < 0) return false;
    Index j = k;
    for (Index t = k - 1; t >= 0; --t) j = corners[t].prev == w ? t : j;
    if (j == k || (visited >> j & 1u)) return false;
    visited |= 1u << j;
    i = j;
  }
  return true;
}

// Fills scratch.edges[0 .. scratch.n_edges) (in no particular order) and the fan partition of the
// corner slots in scratch.parent (each fan's root is its smallest slot, i.e. its smallest corner);
// returns the number of fans.
inline Index analyse_vertex(const StarCorner* corners, Index k, VertexScratch& s) {
  if (s.parent.size() < static_cast<std::size_t>(k)) {
    s.parent.resize(k);
    s.edges.resize(2 * static_cast<std::size_t>(k));
  }
  for (Index i = 0; i < k; ++i) s.parent[i] = i;
  Edge* edges = s.edges.data();
  if (k == 1) {  // one corner: two boundary edges unless degenerate
    const StarCorner& c = corners[0];
    if (c.prev >= 0 && c.next >= 0 && c.prev != c.next) {
      edges[0] = {c.next, 1, 1, 0, true};
      edges[1] = {c.prev, 1, 0, 0, false};
      s.n_edges = 2;
      return 1;
    }
  }
  auto& e = s.entries;
  e.clear();
  for (Index i = 0; i < k; ++i) {
    const StarCorner& c = corners[i];
    if (c.next >= 0)
      e.push_back(static_cast<std::uint64_t>(c.next) << 32 | static_cast<std::uint64_t>(i) << 1 | 1u);
    else  // degenerate half-edge v -> v: joins this corner and the next one
      s.unite(i, ~c.next);
    if (c.prev >= 0) e.push_back(static_cast<std::uint64_t>(c.prev) << 32 | static_cast<std::uint64_t>(i) << 1);
  }
  if (e.size() <= 32) {
    for (std::size_t a = 1; a < e.size(); ++a) {
      const std::uint64_t x = e[a];
      std::size_t b = a;
      for (; b > 0 && e[b - 1] > x; --b) e[b] = e[b - 1];
      e[b] = x;
    }
  } else {
    std::sort(e.begin(), e.end());
  }
  Index n = 0;
  for (std::size_t a = 0; a < e.size();) {
    const Index w = static_cast<Index>(e[a] >> 32);
    const Index first_slot = static_cast<Index>((e[a] & 0xffffffffu) >> 1);
    Index n_out = 0;
    std::size_t b = a;
    for (; b < e.size() && static_cast<Index>(e[b] >> 32) == w; ++b) {
      n_out += static_cast<Index>(e[b] & 1u);
      if (b > a) s.unite(first_slot, static_cast<Index>((e[b] & 0xffffffffu) >> 1));
    }
    edges[n++] = {w, static_cast<Index>(b - a), n_out, first_slot, (e[a] & 1u) != 0};
    a = b;
  }
  s.n_edges = n;
  Index fans = 0;
  for (Index i = 0; i < k; ++i) fans += s.find(i) == i;
  return fans;
}

// The boundary loops of the report (r.boundary_loops, r.n_boundary_loops) from the stars and the
// number of boundary edges at each vertex (n_vertices + 1 entries, overwritten). cycles_only: every
// vertex has 0 or 2 boundary edges. Returns, per loop, its smallest vertex (boundary_loops.cpp).
std::vector<Index> boundary_loops(const Stars& stars, std::vector<Index>& boundary_degree, bool cycles_only,
                                  std::size_t n_vertices, TopologyReport& r);

}  // namespace shapekit::topology::detail
