// The topology report, computed vertex by vertex. Every half-edge u -> w is seen at both of its
// endpoints (outgoing at u, incoming at w), so at a vertex v the corners at v tell everything local
// to v: the edges {v, w} and their face counts and orientations, and the fans. One counting sort
// of the corners by vertex, then one parallel pass over the vertices, does most of the report;
// a concurrent union-find on the edges gives the components. The boundary walk (boundary_loops.cpp) is
// sequential but touches only the boundary.
#include "shapekit/topology.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <string>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>
#include <utility>

#include "shapekit/edges.hpp"
#include "shapekit/error.hpp"
#include "shapekit/mesh_arrays.hpp"
#include "topology/stars.hpp"

namespace shapekit {
namespace {

using namespace topology::detail;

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
