#include "shapekit/edges.hpp"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <utility>

namespace shapekit {

namespace {

// Sorts a bucket of (larger vertex << 32 | corner) keys. Buckets hold a vertex's outgoing and
// incoming half-edges, a dozen or so on ordinary meshes, where insertion sort beats std::sort.
void sort_bucket(std::uint64_t* first, std::uint64_t* last) {
  if (last - first > 32) {
    std::sort(first, last);
    return;
  }
  for (std::uint64_t* it = first + 1; it < last; ++it) {
    const std::uint64_t key = *it;
    std::uint64_t* hole = it;
    for (; hole > first && hole[-1] > key; --hole) *hole = hole[-1];
    *hole = key;
  }
}

}  // namespace

EdgeIncidence edge_incidence(FaceListView faces, std::size_t n_vertices) {
  const std::size_t n_corners = faces.n_corners();
  EdgeIncidence out;
  out.corner_face.resize(n_corners);
  out.corner_edge.assign(n_corners, -1);

  // Bucket every non-degenerate half-edge by its smaller vertex.
  std::vector<Index> bucket_start(n_vertices + 1, 0);
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) {
      out.corner_face[c] = static_cast<Index>(f);
      const Index u = faces.indices[c], v = faces.indices[faces.next_corner(f, c)];
      if (u != v) ++bucket_start[std::min(u, v) + 1];
    }
  }
  std::partial_sum(bucket_start.begin(), bucket_start.end(), bucket_start.begin());
  std::vector<Index> fill(bucket_start.begin(), bucket_start.end() - 1);
  // Each entry is the half-edge's larger vertex in the high word and its corner in the low one,
  // so one integer comparison orders a bucket by (larger vertex, corner).
  std::vector<std::uint64_t> bucketed(bucket_start.back());
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) {
      const Index u = faces.indices[c], v = faces.indices[faces.next_corner(f, c)];
      if (u != v)
        bucketed[fill[std::min(u, v)]++] =
            (static_cast<std::uint64_t>(std::max(u, v)) << 32) | static_cast<std::uint32_t>(c);
    }
  }

  // Within a bucket, runs of one larger vertex are the edges.
  out.vertices.reserve(bucketed.size());
  out.corners.indices.resize(bucketed.size());
  out.corners.offsets.reserve(bucketed.size() / 2 + 2);
  std::size_t written = 0;
  for (std::size_t lo = 0; lo < n_vertices; ++lo) {
    std::uint64_t* first = bucketed.data() + bucket_start[lo];
    std::uint64_t* const last = bucketed.data() + bucket_start[lo + 1];
    sort_bucket(first, last);
    while (first != last) {
      const std::uint64_t hi = *first >> 32;
      const Index e = static_cast<Index>(out.vertices.size() / 2);
      out.vertices.push_back(static_cast<Index>(lo));
      out.vertices.push_back(static_cast<Index>(hi));
      for (; first != last && (*first >> 32) == hi; ++first) {
        const Index corner = static_cast<Index>(*first & 0xffffffffu);
        out.corners.indices[written++] = corner;
        out.corner_edge[corner] = e;
      }
      out.corners.offsets.push_back(static_cast<Index>(written));
    }
  }
  return out;
}

UnionFind::UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), Index{0}); }

Index UnionFind::find(Index x) {
  while (parent_[x] != x) {
    parent_[x] = parent_[parent_[x]];
    x = parent_[x];
  }
  return x;
}

bool UnionFind::unite(Index a, Index b) {
  a = find(a);
  b = find(b);
  if (a == b) return false;
  if (a < b) std::swap(a, b);
  parent_[a] = b;
  return true;
}

}  // namespace shapekit
