// The topology report, computed vertex by vertex. Every half-edge u -> w is seen at both of its
// endpoints (outgoing at u, incoming at w), so at a vertex v the corners at v tell everything local
// to v: the edges {v, w} and their face counts and orientations, and the fans. One counting sort
// of the corners by vertex, then one parallel pass over the vertices, does most of the report;
// a concurrent union-find on the edges gives the components. The boundary walk is sequential but
// touches only the boundary.
#include "shapekit/topology.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>
#include <utility>

#include "shapekit/edges.hpp"
#include "shapekit/error.hpp"
#include "shapekit/mesh_arrays.hpp"

namespace shapekit {
namespace {

// Faces per chunk of the geometry sums: fixed, so the sums do not depend on the thread count.
constexpr std::size_t kFacesPerChunk = 4096;
constexpr std::size_t kGrain = 1 << 13;

using Range = tbb::blocked_range<std::size_t>;

template <class Fn>
void parallel_chunks(std::size_t n, std::size_t grain, Fn&& fn) {
  if (n == 0) return;
  if (n <= grain) {
    fn(std::size_t{0}, n);
    return;
  }
  tbb::parallel_for(Range(0, n, grain), [&](const Range& r) { fn(r.begin(), r.end()); });
}

// Lock-free union-find: links a root only to a smaller index (so the root of a set is its smallest
// element and the partition is independent of the schedule), path halving by compare-and-swap.
class ConcurrentUnionFind {
 public:
  explicit ConcurrentUnionFind(std::size_t n) : parent_(new std::atomic<Index>[n]) {
    parallel_chunks(n, 1 << 16, [&](std::size_t a, std::size_t b) {
      for (std::size_t i = a; i < b; ++i) parent_[i].store(static_cast<Index>(i), std::memory_order_relaxed);
    });
  }
  Index find(Index x) {
    for (;;) {
      Index p = parent_[x].load(std::memory_order_relaxed);
      if (p == x) return x;
      const Index g = parent_[p].load(std::memory_order_relaxed);
      if (g != p) parent_[x].compare_exchange_weak(p, g, std::memory_order_relaxed);
      x = g;
    }
  }
  void unite(Index a, Index b) {
    for (;;) {
      a = find(a);
      b = find(b);
      if (a == b) return;
      if (a < b) std::swap(a, b);
      Index expected = a;
      if (parent_[a].compare_exchange_strong(expected, b, std::memory_order_relaxed)) return;
    }
  }
  bool is_root(Index x) const { return parent_[x].load(std::memory_order_relaxed) == x; }

 private:
  std::unique_ptr<std::atomic<Index>[]> parent_;
};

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

// The number of distinct vertices among a face's k corners.
Index distinct_vertices(const Index* first, Index k, std::vector<Index>& scratch) {
  if (k <= 16) {
    Index distinct = 0;
    for (Index a = 0; a < k; ++a) distinct += std::find(first, first + a, first[a]) == first + a;
    return distinct;
  }
  scratch.assign(first, first + k);
  std::sort(scratch.begin(), scratch.end());
  return static_cast<Index>(std::unique(scratch.begin(), scratch.end()) - scratch.begin());
}

// Whether some face has fewer than `at_least(k)` distinct vertices among its k corners.
template <class Bound>
bool any_face_with_fewer_vertices(FaceListView faces, Bound at_least) {
  std::atomic<bool> found{false};
  parallel_chunks(faces.n_faces, kGrain, [&](std::size_t f0, std::size_t f1) {
    std::vector<Index> scratch;
    for (std::size_t f = f0; f < f1 && !found.load(std::memory_order_relaxed); ++f)
      if (distinct_vertices(faces.indices + faces.offsets[f], faces.size(f), scratch) < at_least(faces.size(f)))
        found = true;
  });
  return found;
}

bool any_face_repeats_a_vertex(FaceListView faces) {
  return any_face_with_fewer_vertices(faces, [](Index k) { return k; });
}

// A face collapsed to a point or a segment (fewer than 3 distinct vertices) bounds nothing,
// though its degenerate edges leave no boundary edge behind.
bool any_face_collapsed(FaceListView faces) {
  return any_face_with_fewer_vertices(faces, [](Index) { return Index{3}; });
}

void check_input(const double* points, std::size_t n_vertices, FaceListView faces) {
  if (faces.offsets == nullptr) {
    if (faces.n_faces) throw InvalidInput("face offsets are missing");
  } else {
    if (faces.offsets[0] != 0)
      throw InvalidInput("face offsets must start at 0, got " + std::to_string(faces.offsets[0]));
    // Before any index is read, so that no read goes beyond the end of the indices.
    std::atomic<bool> bad{false};
    parallel_chunks(faces.n_faces, 1 << 15, [&](std::size_t f0, std::size_t f1) {
      bool b = false;
      for (std::size_t f = f0; f < f1; ++f) b |= faces.size(f) < 3;
      if (b) bad = true;
    });
    if (bad)
      for (std::size_t f = 0; f < faces.n_faces; ++f) {
        const Index k = faces.size(f);
        if (k < 3)
          throw InvalidInput("face " + std::to_string(f) + " has " + std::to_string(k) +
                             " corners; a face needs at least 3");
      }
  }
  std::atomic<bool> bad{false};
  parallel_chunks(3 * n_vertices, 1 << 15, [&](std::size_t i0, std::size_t i1) {
    bool b = false;
    for (std::size_t i = i0; i < i1; ++i) b |= !std::isfinite(points[i]);
    if (b) bad = true;
  });
  if (bad) validate_points(points, n_vertices);  // throws, naming the first bad vertex
}

// Counting sort of the corners by vertex, parallel and deterministic: each vertex range is filled
// by one task that scans all corners in order. Counting also checks every index: one out of
// range falls in no vertex range.
class CornerBuckets {
 public:
  CornerBuckets(FaceListView faces, std::size_t n_vertices) : faces_(faces), n_vertices_(n_vertices) {
    n_parts_ = std::max<std::size_t>(
        1, std::min<std::size_t>(n_vertices / 4096, static_cast<std::size_t>(tbb::this_task_arena::max_concurrency())));
  }

  void count(Stars& s) const {
    const Index* idx = faces_.indices;
    const std::size_t n_corners = faces_.n_corners();
    s.start.assign(n_vertices_ + 1, 0);
    Index* count = s.start.data() + 1;
    tbb::parallel_for(std::size_t{0}, n_parts_, [&](std::size_t p) {
      const std::uint32_t lo = part_begin(p), span = part_begin(p + 1) - lo;
      for (std::size_t c = 0; c < n_corners; ++c) {
        const Index v = idx[c];
        if (static_cast<std::uint32_t>(v) - lo < span) ++count[v];
      }
    });
    for (std::size_t v = 0; v < n_vertices_; ++v) s.start[v + 1] += s.start[v];
    if (static_cast<std::size_t>(s.start[n_vertices_]) != n_corners) {
      validate_faces(faces_, n_vertices_);  // throws, naming the first offending face
      throw InvalidInput("face indices out of range");
    }
  }

  void fill(Stars& s) const {
    const Index* idx = faces_.indices;
    s.star.reset(new StarCorner[faces_.n_corners()]);
    s.scratch.assign(s.start.begin(), s.start.end());
    Index* cursor = s.scratch.data();
    // Every face has at least 3 corners, so 3 corners per face on average means triangles only.
    const bool triangles = faces_.n_corners() == 3 * faces_.n_faces;
    tbb::parallel_for(std::size_t{0}, n_parts_, [&](std::size_t p) {
      const std::uint32_t lo = part_begin(p), span = part_begin(p + 1) - lo;
      const auto mine = [&](Index v) { return static_cast<std::uint32_t>(v) - lo < span; };
      for (std::size_t f = 0; f < faces_.n_faces; ++f) {
        const Index first = faces_.offsets[f], last = faces_.offsets[f + 1];
        if (triangles) {
          const Index a = idx[first], b = idx[first + 1], c = idx[first + 2];
          if (a != b && b != c && c != a) {
            if (mine(a)) s.star[cursor[a]++] = {c, b};
            if (mine(b)) s.star[cursor[b]++] = {a, c};
            if (mine(c)) s.star[cursor[c]++] = {b, a};
            continue;
          }
        }
        Index first_slot = 0;  // bucket slot of the face's first corner, if it is in this part
        for (Index c = first; c < last; ++c) {
          const Index v = idx[c];
          if (!mine(v)) continue;
          const Index slot = cursor[v]++, local = slot - s.start[v];
          if (c == first) first_slot = local;
          const Index pv = idx[c == first ? last - 1 : c - 1];
          const bool wraps = c + 1 == last;
          const Index nv = idx[wraps ? first : c + 1];
          s.star[slot] = {pv == v ? -1 : pv, nv != v ? nv : ~(wraps ? first_slot : local + 1)};
        }
      }
    });
  }

 private:
  std::uint32_t part_begin(std::size_t p) const { return static_cast<std::uint32_t>(n_vertices_ * p / n_parts_); }
  FaceListView faces_;
  std::size_t n_vertices_, n_parts_;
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
bool closed_fan(const StarCorner* corners, Index k) {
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
Index analyse_vertex(const StarCorner* corners, Index k, VertexScratch& s) {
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

struct VertexTotals {
  std::size_t n_edges = 0, n_boundary = 0, n_inconsistent = 0, n_referenced = 0;
  bool boundary_degrees_two = true;  // every vertex has 0 or 2 boundary edges
  std::vector<Index> nonmanifold_edges, pinch;
};

// Area and signed volume of the fan triangles, and the bounding box.
void geometry(const double* points, std::size_t n_vertices, FaceListView faces, TopologyReport& r, double& volume) {
  const SurfaceMeasures measures = surface_measures({points, n_vertices, faces}, SurfaceCentroid::Skip);
  r.area = measures.area;
  volume = measures.signed_volume;

  if (n_vertices == 0) return;
  const std::size_t n_vchunks = (n_vertices + kGrain - 1) / kGrain;
  std::vector<std::array<double, 6>> boxes(n_vchunks);
  parallel_chunks(n_vchunks, 1, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t chunk = c0; chunk != c1; ++chunk) {
      std::array<double, 6> box;
      const std::size_t first = chunk * kGrain, last = std::min(n_vertices, first + kGrain);
      for (int k = 0; k < 3; ++k) box[k] = box[k + 3] = points[3 * first + k];
      for (std::size_t v = first + 1; v < last; ++v)
        for (int k = 0; k < 3; ++k) {
          const double x = points[3 * v + k];
          box[k] = std::min(box[k], x);
          box[k + 3] = std::max(box[k + 3], x);
        }
      boxes[chunk] = box;
    }
  });
  r.bbox = boxes[0];
  for (const auto& box : boxes)
    for (int k = 0; k < 3; ++k) {
      r.bbox[k] = std::min(r.bbox[k], box[k]);
      r.bbox[k + 3] = std::max(r.bbox[k + 3], box[k + 3]);
    }
}

// Emits the boundary ends at every boundary vertex v into slots start[v] .. start[v + 1): the
// other endpoint w, whether v is the tail of the edge's half-edge, and the root slot of the fan of
// v that the edge touches. A fan's root is its smallest slot, which holds its smallest corner, so
// ordering fans by root orders them by smallest corner, as the reference does.
template <class Emit>
void for_boundary_vertices(const Stars& stars, const Index* start, std::size_t n_vertices, Emit&& emit) {
  tbb::enumerable_thread_specific<VertexScratch> scratch_tls;
  parallel_chunks(n_vertices, kGrain, [&](std::size_t v0, std::size_t v1) {
    VertexScratch& s = scratch_tls.local();
    for (std::size_t v = v0; v < v1; ++v) {
      if (start[v + 1] == start[v]) continue;
      analyse_vertex(stars.star.get() + stars.start[v], stars.start[v + 1] - stars.start[v], s);
      Index x = start[v];
      for (Index i = 0; i < s.n_edges; ++i) {
        const Edge& e = s.edges[i];
        if (e.count == 1) emit(static_cast<Index>(v), x++, e.w, e.out, s.find(e.slot));
      }
    }
  });
}

// The boundary loops where every boundary vertex has exactly two boundary edges (always so for
// manifold meshes): each loop is a cycle of the boundary graph, and also a component of it. The
// reference walks it from the tail of its smallest edge, which lies at the loop's smallest vertex,
// and loops come out in that order.
std::vector<Index> cycle_boundary_loops(const Stars& stars, const Index* start, std::size_t n_vertices,
                                        TopologyReport& r) {
  const std::size_t n_ends = static_cast<std::size_t>(start[n_vertices]);
  std::vector<Index> ew(n_ends);
  std::vector<char> tail(n_ends), used(n_ends, 0);
  for_boundary_vertices(stars, start, n_vertices, [&](Index, Index x, Index w, bool is_tail, Index) {
    ew[x] = w;
    tail[x] = is_tail;
  });
  std::vector<Index> roots;
  Csr& loops = r.boundary_loops;
  loops.indices.reserve(n_ends / 2);
  for (std::size_t vi = 0; vi < n_vertices; ++vi) {
    const Index x = start[vi];
    if (x == start[vi + 1] || used[x]) continue;
    // v is unvisited, so it is its loop's smallest vertex and both its neighbours are larger.
    const Index v = static_cast<Index>(vi);
    const Index e = ew[x] < ew[x + 1] ? x : x + 1;
    Index prev = tail[e] ? v : ew[e], cur = tail[e] ? ew[e] : v;
    const Index t = prev;
    roots.push_back(v);
    loops.indices.push_back(t);
    used[start[t]] = 1;
    while (cur != t) {
      loops.indices.push_back(cur);
      const Index y = start[cur];
      used[y] = 1;
      const Index next = ew[y] == prev ? ew[y + 1] : ew[y];
      prev = cur;
      cur = next;
    }
    loops.offsets.push_back(static_cast<Index>(loops.indices.size()));
  }
  r.n_boundary_loops = roots.size();
  return roots;
}

// The boundary loops, exactly as the reference builds them (see its module docstring). An "end"
// is a boundary edge seen from one of its endpoints; the ends at a vertex are stored together,
// sorted by (fan, other endpoint), and paired within fans, then across fans. Trails are followed
// (open ones from terminal ends by increasing vertex, then closed ones by increasing edge), and per
// boundary component the open trails are concatenated (or its first closed trail taken) and the
// remaining closed trails spliced in where they touch the sequence. Returns, per loop, its
// smallest vertex (loops are ordered by it).
std::vector<Index> boundary_loops(const Stars& stars, std::vector<Index>& boundary_degree, bool cycles_only,
                                  std::size_t n_vertices, TopologyReport& r) {
  // Ends bucketed by vertex: the degrees become the bucket starts.
  Index* start = boundary_degree.data();
  Index total = 0;
  for (std::size_t v = 0; v < n_vertices; ++v) {
    const Index d = start[v];
    start[v] = total;
    total += d;
  }
  start[n_vertices] = total;
  const std::size_t n_ends = static_cast<std::size_t>(total);
  if (n_ends == 0) return {};
  if (cycles_only) return cycle_boundary_loops(stars, start, n_vertices, r);
  std::vector<Index> ev(n_ends), ew(n_ends), partner(n_ends, -1), opposite(n_ends);
  std::vector<char> is_tail(n_ends);

  struct End {
    Index fan, w;
    bool tail;
  };
  tbb::enumerable_thread_specific<VertexScratch> scratch_tls;
  parallel_chunks(n_vertices, kGrain, [&](std::size_t v0, std::size_t v1) {
    VertexScratch& s = scratch_tls.local();
    std::vector<End> ends;
    std::vector<Index> leftover;
    for (std::size_t vi = v0; vi < v1; ++vi) {
      if (start[vi + 1] == start[vi]) continue;
      const Index v = static_cast<Index>(vi);
      const StarCorner* corners = stars.star.get() + stars.start[vi];
      const Index k = stars.start[vi + 1] - stars.start[vi];
      analyse_vertex(corners, k, s);
      // A fan's root is its smallest slot, which holds its smallest corner: ordering fans by
      // root orders them by smallest corner, as the reference does.
      ends.clear();
      for (Index i = 0; i < s.n_edges; ++i) {
        const Edge& e = s.edges[i];
        if (e.count == 1) ends.push_back({s.find(e.slot), e.w, e.out});
      }
      std::sort(ends.begin(), ends.end(),
                [](const End& a, const End& b) { return a.fan != b.fan ? a.fan < b.fan : a.w < b.w; });
      const Index base = start[vi];
      for (std::size_t i = 0; i < ends.size(); ++i) {
        ev[base + i] = v;
        ew[base + i] = ends[i].w;
        is_tail[base + i] = ends[i].tail;
      }
      leftover.clear();
      for (std::size_t a = 0; a < ends.size();) {
        std::size_t b = a;
        while (b < ends.size() && ends[b].fan == ends[a].fan) ++b;
        std::size_t i = a;
        for (; i + 1 < b; i += 2) {
          partner[base + i] = base + static_cast<Index>(i) + 1;
          partner[base + i + 1] = base + static_cast<Index>(i);
        }
        if (i < b) leftover.push_back(base + static_cast<Index>(i));
        a = b;
      }
      std::size_t i = 0;
      for (; i + 1 < leftover.size(); i += 2) {
        partner[leftover[i]] = leftover[i + 1];
        partner[leftover[i + 1]] = leftover[i];
      }
    }
  });
  // The same edge seen from its other endpoint.
  parallel_chunks(n_ends, kGrain, [&](std::size_t x0, std::size_t x1) {
    for (std::size_t x = x0; x < x1; ++x) {
      const Index w = ew[x];
      Index y = start[w];
      while (ew[y] != ev[x]) ++y;
      opposite[x] = y;
    }
  });

  // Boundary components over the ends: the root of each is its first end, at its smallest vertex.
  UnionFind bu(n_ends);
  for (std::size_t v = 0; v < n_vertices; ++v)
    for (Index x = start[v] + 1; x < start[v + 1]; ++x) bu.unite(start[v], x);
  for (std::size_t x = 0; x < n_ends; ++x) bu.unite(static_cast<Index>(x), opposite[x]);
  std::vector<Index> comp_of_end(n_ends), comp_root_vertex;
  for (std::size_t x = 0; x < n_ends; ++x) {
    const Index root = bu.find(static_cast<Index>(x));
    if (root == static_cast<Index>(x)) {
      comp_of_end[x] = static_cast<Index>(comp_root_vertex.size());
      comp_root_vertex.push_back(ev[x]);
    } else {
      comp_of_end[x] = comp_of_end[root];
    }
  }
  const std::size_t ncomp = comp_root_vertex.size();

  // Trails.
  std::vector<char> used(n_ends, 0);
  const auto walk = [&](Index x0, std::vector<Index>& out) {
    out.push_back(ev[x0]);
    Index x = x0;
    for (;;) {
      const Index y = opposite[x], z = partner[y];
      used[x] = used[y] = 1;
      if (z == x0) return;
      out.push_back(ev[y]);
      if (z < 0) return;
      x = z;
    }
  };
  std::vector<Index> open_v, open_off{0}, open_comp;
  for (std::size_t x0 = 0; x0 < n_ends; ++x0) {  // terminals, at most one per vertex
    if (partner[x0] >= 0 || used[x0]) continue;
    walk(static_cast<Index>(x0), open_v);
    open_off.push_back(static_cast<Index>(open_v.size()));
    open_comp.push_back(comp_of_end[x0]);
  }
  std::vector<Index> cyc_v, cyc_off{0}, cyc_comp, lo_ends;
  for (std::size_t v = 0; v < n_vertices; ++v) {  // boundary edges in increasing (lo, hi) order
    if (start[v + 1] == start[v]) continue;
    lo_ends.clear();
    for (Index x = start[v]; x < start[v + 1]; ++x)
      if (ew[x] > static_cast<Index>(v) && !used[x]) lo_ends.push_back(x);
    std::sort(lo_ends.begin(), lo_ends.end(), [&](Index a, Index b) { return ew[a] < ew[b]; });
    for (Index x : lo_ends) {
      if (used[x]) continue;
      const Index x0 = is_tail[x] ? x : opposite[x];  // start at the tail of its half-edge
      walk(x0, cyc_v);
      cyc_off.push_back(static_cast<Index>(cyc_v.size()));
      cyc_comp.push_back(comp_of_end[x0]);
    }
  }
  const std::size_t n_cycles = cyc_comp.size();
  const auto degree = [&](Index v) { return start[v + 1] - start[v]; };

  // Closed trails through each vertex of degree > 2: (cycle, first position of the vertex);
  // the list of vertex v is kept at through[start[v]].
  std::vector<std::vector<std::pair<Index, Index>>> through;
  std::vector<Index> high_id;
  for (std::size_t cid = 0; cid < n_cycles; ++cid) {
    for (Index pos = cyc_off[cid]; pos < cyc_off[cid + 1]; ++pos) {
      const Index v = cyc_v[pos];
      if (degree(v) <= 2) continue;
      if (high_id.empty()) high_id.assign(n_ends, -1);
      Index& h = high_id[start[v]];
      if (h < 0) {
        h = static_cast<Index>(through.size());
        through.emplace_back();
      }
      auto& list = through[h];
      if (list.empty() || list.back().first != static_cast<Index>(cid))
        list.emplace_back(static_cast<Index>(cid), pos - cyc_off[cid]);
    }
  }
  std::vector<std::size_t> cursor(through.size(), 0);
  std::vector<char> cycle_used(n_cycles, 0);

  std::vector<Index> comp_open_start(ncomp + 1, 0), comp_open(open_comp.size());
  for (Index c : open_comp) ++comp_open_start[c + 1];
  for (std::size_t c = 0; c < ncomp; ++c) comp_open_start[c + 1] += comp_open_start[c];
  {
    std::vector<Index> fill(comp_open_start.begin(), comp_open_start.end() - 1);
    for (std::size_t t = 0; t < open_comp.size(); ++t) comp_open[fill[open_comp[t]]++] = static_cast<Index>(t);
  }
  std::vector<Index> first_cycle(ncomp, -1);
  for (std::size_t cid = n_cycles; cid-- > 0;) first_cycle[cyc_comp[cid]] = static_cast<Index>(cid);

  // Splicing: a scanned vertex x first emits every still unused closed trail through x (rotated
  // to start at x; x itself is not rescanned, the rest is scanned recursively), then x.
  struct Frame {
    Index x, cid, pos, k;
  };
  std::vector<Frame> stack;
  Csr& loops = r.boundary_loops;
  loops.indices.reserve(n_ends / 2);
  loops.offsets.reserve(ncomp + 1);
  const auto scan = [&](Index x0) {
    if (high_id.empty() || degree(x0) <= 2 || high_id[start[x0]] < 0) {
      loops.indices.push_back(x0);
      return;
    }
    stack.push_back({x0, -1, 0, 0});
    while (!stack.empty()) {
      Frame& top = stack.back();
      if (top.cid >= 0) {
        const Index len = cyc_off[top.cid + 1] - cyc_off[top.cid];
        if (top.k < len) {
          const Index y = cyc_v[cyc_off[top.cid] + (top.pos + top.k) % len];
          ++top.k;
          stack.push_back({y, -1, 0, 0});
          continue;
        }
      }
      Index cid = -1, pos = 0;
      if (degree(top.x) > 2) {
        const Index h = high_id[start[top.x]];
        if (h >= 0) {
          const auto& list = through[h];
          std::size_t& cur = cursor[h];
          while (cur < list.size() && cycle_used[list[cur].first]) ++cur;
          if (cur < list.size()) std::tie(cid, pos) = list[cur];
        }
      }
      loops.indices.push_back(top.x);
      if (cid < 0) {
        stack.pop_back();
        continue;
      }
      cycle_used[cid] = 1;
      top.cid = cid;
      top.pos = pos;
      top.k = 1;
    }
  };
  for (std::size_t comp = 0; comp < ncomp; ++comp) {
    if (comp_open_start[comp + 1] > comp_open_start[comp]) {
      for (Index t = comp_open_start[comp]; t < comp_open_start[comp + 1]; ++t) {
        const Index trail = comp_open[t];
        for (Index i = open_off[trail]; i < open_off[trail + 1]; ++i) scan(open_v[i]);
      }
    } else {
      const Index cid = first_cycle[comp];
      cycle_used[cid] = 1;
      for (Index i = cyc_off[cid]; i < cyc_off[cid + 1]; ++i) scan(cyc_v[i]);
    }
    loops.offsets.push_back(static_cast<Index>(loops.indices.size()));
  }
  r.n_boundary_loops = ncomp;
  return comp_root_vertex;
}

// Orientability: faces can be flipped so that every edge with two half-edges has them opposite.
// Union-find over the two sides f and f + m of every face; a face meeting its own flip fails.
bool orientable(const Stars& stars, FaceListView faces, std::size_t n_vertices) {
  const std::size_t m = faces.n_faces;
  // The face of every bucket slot (a second, rarely needed scatter).
  std::vector<Index> slot_face(faces.n_corners());
  {
    std::vector<Index> cursor(stars.start.begin(), stars.start.end() - 1);
    for (std::size_t f = 0; f < m; ++f)
      for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c)
        slot_face[cursor[faces.indices[c]]++] = static_cast<Index>(f);
  }
  ConcurrentUnionFind sides(2 * m);
  const Index mi = static_cast<Index>(m);
  tbb::enumerable_thread_specific<VertexScratch> scratch_tls;
  parallel_chunks(n_vertices, kGrain, [&](std::size_t v0, std::size_t v1) {
    VertexScratch& s = scratch_tls.local();
    for (std::size_t vi = v0; vi < v1; ++vi) {
      const StarCorner* corners = stars.star.get() + stars.start[vi];
      const Index* face_of = slot_face.data() + stars.start[vi];
      const Index k = stars.start[vi + 1] - stars.start[vi];
      if (k == 0) continue;
      analyse_vertex(corners, k, s);
      // Each edge once, at its smaller vertex. The half-edges of edge {v, w} are the outgoing
      // ones of corners at v whose next vertex is w, and the incoming ones whose previous is w.
      for (Index ei = 0; ei < s.n_edges; ++ei) {
        const Edge& e = s.edges[ei];
        if (e.count != 2 || e.w < static_cast<Index>(vi)) continue;
        Index face[2], n = 0;
        for (Index i = 0; i < k && n < 2; ++i) {
          if (corners[i].next == e.w && n < 2) face[n++] = face_of[i];
          if (corners[i].prev == e.w && n < 2) face[n++] = face_of[i];
        }
        if (e.n_out != 1) {  // same direction: the faces need opposite flips
          sides.unite(face[0], face[1] + mi);
          sides.unite(face[0] + mi, face[1]);
        } else {
          sides.unite(face[0], face[1]);
          sides.unite(face[0] + mi, face[1] + mi);
        }
      }
    }
  });
  std::atomic<bool> ok{true};
  parallel_chunks(m, kGrain, [&](std::size_t f0, std::size_t f1) {
    for (std::size_t f = f0; f < f1; ++f)
      if (sides.find(static_cast<Index>(f)) == sides.find(static_cast<Index>(f) + mi)) {
        ok.store(false, std::memory_order_relaxed);
        return;
      }
  });
  return ok;
}

}  // namespace

TopologyReport compute_topology(const double* points, std::size_t n_vertices, FaceListView faces) {
  check_input(points, n_vertices, faces);
  const std::size_t n_faces = faces.n_faces;
  TopologyReport r;
  r.n_vertices = n_vertices;
  r.n_faces = n_faces;

  // Counting checks the indices; then the corner buckets are filled alongside the geometry.
  const CornerBuckets buckets(faces, n_vertices);
  Stars stars;
  buckets.count(stars);
  double volume = 0.0;
  tbb::parallel_invoke([&] { buckets.fill(stars); }, [&] { geometry(points, n_vertices, faces, r, volume); });

  // One pass over the vertices: edges at their smaller vertex, fans, and the component union-find.
  ConcurrentUnionFind comps(n_vertices);
  std::vector<Index>& boundary_degree = stars.scratch;  // boundary edges at each vertex
  tbb::enumerable_thread_specific<VertexTotals> totals_tls;
  tbb::enumerable_thread_specific<VertexScratch> scratch_tls;
  parallel_chunks(n_vertices, kGrain, [&](std::size_t v0, std::size_t v1) {
    VertexTotals& t = totals_tls.local();
    VertexScratch& s = scratch_tls.local();
    for (std::size_t vi = v0; vi < v1; ++vi) {
      const Index v = static_cast<Index>(vi);
      const StarCorner* corners = stars.star.get() + stars.start[vi];
      const Index k = stars.start[vi + 1] - stars.start[vi];
      boundary_degree[vi] = 0;
      if (k == 0) continue;
      ++t.n_referenced;
      if (closed_fan(corners, k)) {  // k edges, each with two opposite half-edges
        for (Index i = 0; i < k; ++i) {
          const Index w = corners[i].next;
          if (w < v) continue;
          ++t.n_edges;
          comps.unite(v, w);
        }
        continue;
      }
      if (analyse_vertex(corners, k, s) > 1) t.pinch.push_back(v);
      Index bdeg = 0;
      for (Index i = 0; i < s.n_edges; ++i) {
        const Edge& e = s.edges[i];
        bdeg += e.count == 1;
        if (e.w < v) continue;
        ++t.n_edges;
        comps.unite(v, e.w);
        t.n_boundary += e.count == 1;
        t.n_inconsistent += e.count == 2 && e.n_out != 1;
        if (e.count > 2) {
          t.nonmanifold_edges.push_back(v);
          t.nonmanifold_edges.push_back(e.w);
        }
      }
      boundary_degree[vi] = bdeg;
      t.boundary_degrees_two = t.boundary_degrees_two && (bdeg == 0 || bdeg == 2);
    }
  });
  std::size_t n_referenced = 0;
  std::vector<std::pair<Index, Index>> nonmanifold;
  for (VertexTotals& t : totals_tls) {
    r.n_edges += t.n_edges;
    r.n_boundary_edges += t.n_boundary;
    r.n_inconsistent_edges += t.n_inconsistent;
    n_referenced += t.n_referenced;
    r.nonmanifold_vertices.insert(r.nonmanifold_vertices.end(), t.pinch.begin(), t.pinch.end());
    for (std::size_t i = 0; i < t.nonmanifold_edges.size(); i += 2)
      nonmanifold.emplace_back(t.nonmanifold_edges[i], t.nonmanifold_edges[i + 1]);
  }
  std::sort(r.nonmanifold_vertices.begin(), r.nonmanifold_vertices.end());
  std::sort(nonmanifold.begin(), nonmanifold.end());
  for (const auto& e : nonmanifold) {
    r.nonmanifold_edges.push_back(e.first);
    r.nonmanifold_edges.push_back(e.second);
  }
  r.n_unreferenced_vertices = n_vertices - n_referenced;
  r.is_edge_manifold = nonmanifold.empty();
  r.is_vertex_manifold = r.nonmanifold_vertices.empty();
  r.is_consistently_oriented = r.n_inconsistent_edges == 0;
  r.euler_characteristic = static_cast<std::int64_t>(n_referenced) - static_cast<std::int64_t>(r.n_edges) +
                           static_cast<std::int64_t>(n_faces);
  const bool collapsed = any_face_collapsed(faces);
  r.is_closed = r.n_boundary_edges == 0 && n_faces > 0 && !collapsed;
  if (r.is_closed) r.signed_volume = volume;

  // Components: the referenced roots (a root is a component's smallest vertex).
  std::atomic<std::size_t> n_components{0};
  parallel_chunks(n_vertices, 1 << 16, [&](std::size_t v0, std::size_t v1) {
    std::size_t n = 0;
    for (std::size_t v = v0; v < v1; ++v)
      n += stars.start[v + 1] > stars.start[v] && comps.is_root(static_cast<Index>(v));
    n_components += n;
  });
  r.n_components = n_components;

  // Orientable if consistently oriented (keep every face as it is); otherwise decide.
  r.is_orientable = r.is_consistently_oriented || orientable(stars, faces, n_vertices);

  bool cycles_only = true;
  for (const VertexTotals& t : totals_tls) cycles_only = cycles_only && t.boundary_degrees_two;
  const std::vector<Index> loop_root = boundary_loops(stars, boundary_degree, cycles_only, n_vertices, r);

  if (r.is_edge_manifold && r.is_vertex_manifold && r.is_orientable && !collapsed) {
    // genus = sum_c (2 - chi_c - b_c) / 2 = (2 C - chi - b) / 2. Without a face repeating a
    // vertex, every component is a surface and each term a non-negative integer; otherwise the
    // terms are checked one by one.
    std::int64_t twice = 2 * static_cast<std::int64_t>(r.n_components) - r.euler_characteristic -
                         static_cast<std::int64_t>(r.n_boundary_loops);
    bool defined = true;
    if (r.n_components > 1 && any_face_repeats_a_vertex(faces)) {
      std::vector<Index> comp(n_vertices, -1);
      Index n_comp = 0;
      for (std::size_t v = 0; v < n_vertices; ++v) {
        if (stars.start[v + 1] == stars.start[v]) continue;
        const Index root = comps.find(static_cast<Index>(v));
        comp[v] = root == static_cast<Index>(v) ? n_comp++ : comp[root];
      }
      std::vector<std::int64_t> terms(static_cast<std::size_t>(n_comp), 2);
      VertexScratch s;
      for (std::size_t v = 0; v < n_vertices; ++v) {
        if (comp[v] < 0) continue;
        analyse_vertex(stars.star.get() + stars.start[v], stars.start[v + 1] - stars.start[v], s);
        std::int64_t lo = 0;
        for (Index i = 0; i < s.n_edges; ++i) lo += s.edges[i].w > static_cast<Index>(v);
        terms[comp[v]] -= 1 - lo;
      }
      for (std::size_t f = 0; f < n_faces; ++f) --terms[comp[faces.indices[faces.offsets[f]]]];
      for (Index root : loop_root) --terms[comp[root]];
      for (std::int64_t t : terms) defined = defined && t >= 0 && t % 2 == 0;
    }
    if (defined && twice >= 0 && twice % 2 == 0) r.genus = twice / 2;
  }
  return r;
}

}  // namespace shapekit
