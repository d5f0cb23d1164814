// Our quadric-error decimator (Garland-Heckbert edge collapses with optimal placement) on flat
// arrays, with a region phase that decimates compact pieces of large meshes concurrently.
// Complexity per stage is noted at each function; a whole decimation is O(F log F). Past 800
// lines for a reason: it is one class whose collapse loop, legality test and region phase share
// the decimator's state (the quadric and the candidate heap are in quadric_heap.hpp).
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "morton.hpp"
#include "processing_detail.hpp"
#include "quadric_heap.hpp"
#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/processing.hpp"

namespace shapekit::processing {

namespace {

// ---------------------------------------------------------------------- quadric edge collapses
// Garland-Heckbert decimation on flat arrays: triangles as 3F indices, per-vertex face lists in
// one pool (a merged list is appended and the pool compacted when half of it is dead), and a
// radix heap of edge candidates re-evaluated lazily: merging quadrics only adds to them, so a
// key that is stale (an endpoint changed since) is a lower bound of the true cost, and the
// candidate is re-keyed when it reaches the top (Dijkstra-style) instead of re-queueing every
// edge around each collapse. Dead endpoints map to their survivor by union-find. Each collapse
// costs O(d + log E) for vertex degree d (plus re-keys), so a decimation is O(F log F). On large
// meshes a region phase first decimates compact pieces of the mesh concurrently (run_regions).

using detail::Candidate;
using detail::CandidateHeap;
using detail::Quadric;

// Constraint planes through free boundary and feature edges, perpendicular to their face, weigh
// this many times the squared edge length (the area scale of a face's own plane): placements keep
// to the boundary, and closer to feature lines than their two face planes alone would (fandisk at
// 400 faces: sharp edges 2x closer than without features, at 1.3x the overall Hausdorff).
constexpr double kBoundaryWeight = 1e3, kFeatureWeight = 1e2;

enum VertexFlag : std::uint8_t { kAlive = 1, kBoundary = 2, kFixed = 4, kBlocked = 8 };

// The per-vertex data a collapse reads of its own two vertices, in one 128-byte record (two cache
// lines). What it reads of their neighbours, and of chains of merged vertices, is apart in
// compact arrays (positions n x 3, flags, union-find parents): with the Morton numbering
// neighbours share cache lines there (armadillo: a third of the legality test's time went to
// neighbour positions read from 128-byte records, and as much of the loop's to parents and flags).
struct alignas(64) VertexData {
  Quadric q;
  std::uint32_t changed = 0;  // tick of its last collapse
};

// The mesh being decimated, shared by the decimator and (while regions run concurrently) its
// region workers, each of which writes only the records of its own vertices and faces.
struct DecimationState {
  std::vector<VertexData> vertex;
  std::vector<double> pos;          // n x 3, in the local frame
  std::vector<std::uint8_t> flags;  // VertexFlag bits
  std::vector<Index> parent;        // union-find: the vertex it merged into (itself while alive)
  std::vector<Index> tri;
  std::vector<std::uint8_t> face_alive, slot_boundary, feature;
  std::vector<Index> vf_start, vf_count;
  std::vector<std::uint32_t> mark;
  std::vector<Index> original, internal;  // internal vertex -> input vertex, and back
  std::vector<std::uint8_t> interior;     // region phase: the vertex and all its neighbours share a region
};

// Meshes of kRegionPhaseFaces and more go through the region phase, in regions of at least
// kRegionFaces faces, at most kMaxRegions of them: fixed by the mesh alone, so that the result
// does not depend on the thread count. Smaller regions fit the caches better but freeze more
// border (armadillo x16 to 10k: 16 regions 2.8 s of CPU, 32 regions 2.5 s, both at the exact
// greedy's Hausdorff distance; 64 regions 2.3 s but 1.12x farther). Below 4 kRegionFaces the
// mesh is cut in two (halves of at least kRegionPhaseFaces / 2 faces): to 10 %, a 50k-face torus
// took 0.80x the exact greedy's CPU time, armadillo (86k) 0.89x, an 80k-face icosphere 1.0x,
// within 1.07x of each one's Hausdorff distance, with two thirds of the collapses on two cores.
constexpr std::size_t kRegionPhaseFaces = 32768, kRegionFaces = 32768, kMaxRegions = 32;
// The region phase runs for a first target of at most 1/kRegionPhaseEntry of the faces and stops
// at kRegionPhaseFactor times it (plus the frozen borders); the greedy phase does the rest. Two
// halves stop at kHalvesPhaseFactor instead: at 2x the 50k-face torus to 10 % ended 1.28x farther
// from its input. Four regions and more at 2x rather than 4x (to 10 %, best of 3, 2 cores): the
// 1M-face torus 842 -> 751 ms, the level-8 icosphere 1477 -> 1154 ms, armadillo after two Loop
// steps 1682 -> 1362 ms, their Hausdorff maxima 1.08x, 1.01x and 0.93x of before.
constexpr std::size_t kRegionPhaseEntry = 8, kRegionPhaseFactor = 2, kHalvesPhaseFactor = 4;
// A level whose regions would take fewer than 1/kLevelWorth of the live faces is skipped: its
// set-up passes over all the input's faces (about 40 ms at 1M), more than the greedy phase then
// spends on those collapses (the 1M-face torus's levels of 8, 4 and 2 regions: 120 ms for 1 %).
constexpr std::size_t kLevelWorth = 16;
// A round of the region phase raises the cost limit by this much in the keys' float bits: one
// exponent step, a factor of 2 (finer steps synchronise the workers more often, for the same result).
constexpr std::uint32_t kNoKeyLimit = std::numeric_limits<std::uint32_t>::max(), kRoundStep = 1u << 23;

class QuadricDecimator {
 public:
  QuadricDecimator(const HalfEdgeMesh& mesh, const DecimateOptions& options)
      : owned_(std::make_shared<DecimationState>()), state_(*owned_), options_(options) {
    // Each step is O(F) and a fraction of a second for millions of faces: a poll for Ctrl-C between
    // them, and inside the longer ones.
    const std::size_t n = mesh.n_vertices(), m = mesh.n_faces();
    number_spatially(mesh);
    interruption_point();
    face_alive_.assign(m, 1);
    live_faces_ = m;
    for (std::size_t v = 0; v < n; ++v) parent_[v] = static_cast<Index>(v);
    mark_.assign(n, 0);
    hi_ = static_cast<Index>(n);
    cos_limit_ = options.max_normal_deviation > 0 ? std::cos(options.max_normal_deviation * M_PI / 180.0) : -2.0;
    build_vertex_faces();
    interruption_point();
    // A closed triangle mesh (every edge in two faces: 2E = 3F) has no boundary slot to look for.
    mark_boundaries(2 * mesh.n_edges() != 3 * m);
    interruption_point();
    if (options.feature_angle >= 0) mark_features(options.feature_angle);
    lines_ = !feature_.empty() || (!options.lock_boundary && any_boundary_);
    interruption_point();
    init_quadrics();
    interruption_point();
    regions_pending_ = options.parallel && m >= kRegionPhaseFaces;
    if (!regions_pending_) init_heap(0, m);
  }

  // Progress is reported as the faces removed of those from `from` down to `to` (the last level's
  // target), by the main decimator only.
  void set_progress(std::size_t from, std::size_t to) {
    progress_from_ = from;
    progress_to_ = to;
  }

  // A worker on the vertices [lo, hi) and faces [face_lo, face_hi) of the main decimator's
  // state (its faces are those whose smallest vertex is in range): its own face-list pool, heap
  // and counters; it collapses only edges between interior vertices of its region, so that
  // everything it writes (and everything it reads that another worker could write) is its own.
  QuadricDecimator(const QuadricDecimator& main, Index lo, Index hi, std::size_t face_lo, std::size_t face_hi)
      : state_(main.state_),
        options_(main.options_),
        cost_exponent_(main.cost_exponent_),
        cost_scale_(main.cost_scale_),
        worker_(true),
        lo_(lo),
        hi_(hi),
        cos_limit_(main.cos_limit_),
        any_boundary_(main.any_boundary_),
        lines_(main.lines_) {
    std::size_t size = 0;
    for (Index v = lo; v < hi; ++v) size += static_cast<std::size_t>(vf_count_[v]);
    pool_.reserve(size + size / 2 + 1024);
    for (Index v = lo; v < hi; ++v) {
      const Index start = static_cast<Index>(pool_.size());
      pool_.insert(pool_.end(), main.faces_of(v), main.faces_of(v) + vf_count_[v]);
      vf_start_[v] = start;
    }
    live_faces_ = static_cast<std::size_t>(std::count(face_alive_.begin() + static_cast<std::ptrdiff_t>(face_lo),
                                                      face_alive_.begin() + static_cast<std::ptrdiff_t>(face_hi),
                                                      std::uint8_t{1}));
    init_heap(face_lo, face_hi);
  }

  // Collapses the cheapest legal edges until `target` faces are left, no legal collapse remains
  // or (with a trace) `trace_limit` collapses are recorded. Returns whether the target was met.
  // `key_limit`: stop before the first candidate keyed above it (the region phase's rounds).
  bool run(std::size_t target, std::vector<CollapseRecord>* trace = nullptr, std::size_t trace_limit = 0,
           std::uint32_t key_limit = kNoKeyLimit) {
    if (regions_pending_) {
      regions_pending_ = false;
      if (!trace && target * kRegionPhaseEntry <= live_faces_) run_regions(target);
      init_heap(0, face_alive_.size());
    }
    std::size_t collapses_since_retry = 1;
    for (std::size_t round = 0; live_faces_ > target; ++round) {
      if (round % 1024 == 0) {
        report_faces(live_faces_);
        interruption_point();
      }
      if (trace && trace->size() >= trace_limit) return false;
      if (key_limit != kNoKeyLimit && next_key_above(key_limit)) break;
      if (ahead_empty() && heap_.empty()) {
        if (collapses_since_retry == 0 || !retry_blocked()) break;
        collapses_since_retry = 0;
        continue;
      }
      const Candidate c = next_candidate();
      const Index u = find(c.u), v = find(c.v);
      if (u == v) continue;
      const bool stale = u != c.u || v != c.v || vertex_[u].changed > c.tick || vertex_[v].changed > c.tick;
      const Placement p = place(u, v);
      if (p.status != Placement::kValid) {
        if (p.status == Placement::kNotNow) block(u, v);
        continue;
      }
      if (stale && key(p.cost) > next_key()) {
        // Re-keyed: it comes back when it is the cheapest.
        queue({key(p.cost), u, v, tick_});
        continue;
      }
      // Beyond the bound: dropped for good, since its cost can only grow.
      if (options_.max_error >= 0 && p.cost > options_.max_error * options_.max_error * std::max(p.area, 1e-300))
        continue;
      const Index keep = p.keep, gone = keep == u ? v : u;
      if (!legal(keep, gone, p.x, !worker_ && live_faces_ == target + 1)) {
        block(u, v);
        continue;
      }
      if (trace)
        trace->push_back({original_[keep],
                          original_[gone],
                          p.cost,
                          {p.x[0] + origin_[0], p.x[1] + origin_[1], p.x[2] + origin_[2]}});
      collapse(keep, gone, p.x);
      ++collapses_since_retry;
    }
    return live_faces_ <= target;
  }

  // The live mesh with compact numbering, its vertices and faces in input order: points, triangles and
  // each vertex's representative. O(V + F); the gathers are parallel.
  DecimatedLevel snapshot() const {
    const std::size_t n = vertex_.size(), m = face_alive_.size();
    std::vector<Index> new_index(n, -1);
    DecimatedLevel level;
    for (std::size_t o = 0; o < n; ++o) {
      const Index v = internal_[o];
      if (flags_[v] & kAlive) {
        new_index[v] = static_cast<Index>(level.source_vertex.size());
        level.source_vertex.push_back(static_cast<Index>(o));
      }
    }
    const std::size_t kept = level.source_vertex.size();
    level.points.resize(3 * kept);
    tbb::parallel_for(std::size_t{0}, kept, [&](std::size_t i) {
      const Index v = internal_[level.source_vertex[i]];
      const double* input = input_points_ + 3 * level.source_vertex[i];
      for (int d = 0; d < 3; ++d) {
        // Back from the local frame; a coordinate that never moved is handed back as it came in.
        const double local = pos_[3 * static_cast<std::size_t>(v) + d];
        level.points[3 * i + d] = local == input[d] - origin_[d] ? input[d] : local + origin_[d];
      }
    });
    std::vector<Index> live;  // in input order
    live.reserve(live_faces_);
    for (std::size_t f = 0; f < m; ++f)
      if (face_alive_[face_internal_[f]]) live.push_back(face_internal_[f]);
    level.triangles.resize(3 * live.size());
    tbb::parallel_for(std::size_t{0}, live.size(), [&](std::size_t i) {
      for (int k = 0; k < 3; ++k) level.triangles[3 * i + k] = new_index[tri_[3 * live[i] + k]];
    });
    return level;
  }

 private:
  struct Placement {
    enum Status { kNever, kNotNow, kValid } status = kNotNow;
    Index keep = -1;
    double x[3] = {0, 0, 0};
    double cost = 0.0, area = 0.0;
  };

  // ---- set-up, O(V + F), the per-vertex passes parallel
  // Vertices renumbered along a Morton curve through their bounding box and faces ordered by
  // their smallest vertex, so that neighbours sit close in memory (the collapse loop is bound by
  // memory latency; subdivided and scanned meshes often number neighbours far apart) and a range
  // of vertex numbers is a compact region of space. original_ maps back. O(V log V + F).
  void number_spatially(const HalfEdgeMesh& mesh) {
    const std::size_t n = mesh.n_vertices(), m = mesh.n_faces();
    const double* p = mesh.points();
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (std::size_t v = 0; v < n; ++v)
      for (int d = 0; d < 3; ++d) {
        lo[d] = v == 0 ? p[3 * v + d] : std::min(lo[d], p[3 * v + d]);
        hi[d] = v == 0 ? p[3 * v + d] : std::max(hi[d], p[3 * v + d]);
      }
    double scale[3], half_extent = 0;
    for (int d = 0; d < 3; ++d) {
      scale[d] = hi[d] > lo[d] ? 2097151.0 / (hi[d] - lo[d]) : 0.0;
      if (std::isfinite(hi[d] / 2 - lo[d] / 2)) half_extent = std::max(half_extent, hi[d] / 2 - lo[d] / 2);
    }
    cost_exponent_ = half_extent > 0 ? -4 * (std::ilogb(half_extent) + 1) : 0;
    // The local frame: coordinates relative to the bounding box's lowest corner, so that plane
    // offsets, quadrics and costs are of the mesh's size whatever its distance from the origin
    // (a mesh at 1e15 decimates as at 0). The corner is an input coordinate: where the input
    // translates exactly, so do the local coordinates. Axes too wide to subtract stay absolute.
    input_points_ = p;
    for (int d = 0; d < 3; ++d) origin_[d] = n > 0 && std::isfinite(hi[d] - lo[d]) ? lo[d] : 0.0;
    // A product by an exact power of two equals ldexp (both round once, and only below the
    // normal range); past double's exponent range key() falls back to ldexp.
    cost_scale_ = std::abs(cost_exponent_) <= 1000 ? std::ldexp(1.0, cost_exponent_) : 0.0;
    // 21 bits per axis, interleaved; the low bits hold the input index (a total order).
    std::vector<std::pair<std::uint64_t, Index>> order(n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t v) {
      std::uint64_t code = 0;
      for (int d = 0; d < 3; ++d) {
        const double t = (p[3 * v + d] - lo[d]) * scale[d];
        const auto cell = static_cast<std::uint64_t>(std::isfinite(t) ? std::clamp(t, 0.0, 2097151.0) : 0.0);
        code |= shapekit::detail::spread_bits_by_3(cell) << d;
      }
      order[v] = {code, static_cast<Index>(v)};
    });
    tbb::parallel_sort(order.begin(), order.end());
    interruption_point();
    original_.resize(n);
    internal_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (i % 65536 == 0) interruption_point();
      original_[i] = order[i].second;
      internal_[order[i].second] = static_cast<Index>(i);
    }
    // Faces by smallest vertex (a counting sort), corners in their input order.
    const Csr& faces = mesh.faces();
    face_start_.assign(n + 1, 0);
    std::vector<Index> smallest(m);
    for (std::size_t f = 0; f < m; ++f) {
      if (f % 65536 == 0) interruption_point();
      const Index* c = faces.indices.data() + 3 * f;
      smallest[f] = std::min({internal_[c[0]], internal_[c[1]], internal_[c[2]]});
      ++face_start_[smallest[f] + 1];
    }
    for (std::size_t v = 0; v < n; ++v) face_start_[v + 1] += face_start_[v];
    interruption_point();
    std::vector<std::size_t> fill(face_start_.begin(), face_start_.end() - 1);
    tri_.resize(3 * m);
    face_internal_.resize(m);
    for (std::size_t f = 0; f < m; ++f) {
      if (f % 65536 == 0) interruption_point();
      const std::size_t g = fill[smallest[f]]++;
      face_internal_[f] = static_cast<Index>(g);
      for (int k = 0; k < 3; ++k) tri_[3 * g + k] = internal_[faces.indices[3 * f + k]];
    }
    vertex_.assign(n, VertexData{});
    pos_.resize(3 * n);
    flags_.assign(n, kAlive);
    parent_.resize(n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
      for (int d = 0; d < 3; ++d) pos_[3 * i + d] = p[3 * original_[i] + d] - origin_[d];
    });
  }

  void build_vertex_faces() {
    const std::size_t n = vertex_.size();
    vf_start_.assign(n + 1, 0);
    for (const Index v : tri_) ++vf_start_[v + 1];
    for (std::size_t v = 0; v < n; ++v) vf_start_[v + 1] += vf_start_[v];
    vf_count_.assign(n, 0);
    pool_.resize(tri_.size());
    for (std::size_t c = 0; c < tri_.size(); ++c) {
      const Index v = tri_[c];
      pool_[vf_start_[v] + vf_count_[v]++] = static_cast<Index>(c / 3);
    }
    vf_start_.pop_back();
  }

  const Index* faces_of(Index v) const { return pool_.data() + vf_start_[v]; }
  int corner_of(Index f, Index v) const { return tri_[3 * f] == v ? 0 : tri_[3 * f + 1] == v ? 1 : 2; }
  double* point(Index v) { return pos_.data() + 3 * static_cast<std::size_t>(v); }
  const double* point(Index v) const { return pos_.data() + 3 * static_cast<std::size_t>(v); }

  // Slot k of face f is its edge from corner k to corner k + 1. A slot is on the boundary when no
  // face of its start vertex has the reverse edge (consistent orientation, manifold input).
  void mark_boundaries(bool any) {
    slot_boundary_.assign(tri_.size(), 0);
    if (!any) return;
    const std::size_t n = vertex_.size();
    // The face holding b -> v, the reverse of slot v -> b, is one of v's own faces (where b comes
    // just before v): v's ring alone decides, no other vertex's faces are read. O(d^2) per vertex.
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t vi) {
      if (vi % 4096 == 0) interruption_point();
      const Index v = static_cast<Index>(vi);
      thread_local std::vector<Corner> corners;
      ring(v, corners);
      for (const Corner& c : corners) {
        bool reversed = false;
        for (const Corner& d : corners) reversed = reversed || (d.face != c.face && d.prev == c.next);
        if (!reversed) slot_boundary_[3 * c.face + c.slot] = 1;
      }
    });
    for (std::size_t s = 0; s < tri_.size(); ++s)
      if (slot_boundary_[s]) {
        any_boundary_ = true;
        flags_[tri_[s]] |= kBoundary;
        flags_[tri_[s - s % 3 + (s % 3 + 1) % 3]] |= kBoundary;
      }
    if (options_.lock_boundary)
      for (std::uint8_t& f : flags_)
        if (f & kBoundary) f |= kFixed;
  }

  void face_normal(Index f, double* n) const {
    triangle_normal(point(tri_[3 * f]), point(tri_[3 * f + 1]), point(tri_[3 * f + 2]), n);
  }

  // The live face other than f holding the edge b -> a (the reverse of f's a -> b), found among
  // b's faces; -1 when a -> b is on the boundary. O(d).
  Index reverse_face(Index f, Index a, Index b) const {
    const Index* fs = faces_of(b);
    for (Index i = 0; i < vf_count_[b]; ++i) {
      const Index g = fs[i];
      if (g != f && tri_[3 * g + (corner_of(g, b) + 1) % 3] == a) return g;
    }
    return -1;
  }

  // The face across slot s; -1 on the boundary.
  Index face_across(std::size_t s) const {
    const Index f = static_cast<Index>(s / 3);
    return reverse_face(f, tri_[s], tri_[3 * f + (s % 3 + 1) % 3]);
  }

  // Interior edges with a dihedral angle above the limit, flagged in both faces' slots. O(F).
  void mark_features(double degrees) {
    const double cos_limit = std::cos(degrees * M_PI / 180.0);
    feature_.assign(tri_.size(), 0);
    for (std::size_t s = 0; s < tri_.size(); ++s) {
      if (s % 65536 == 0) interruption_point();
      const Index g = face_across(s);
      if (g < 0) continue;
      double n0[3], n1[3];
      face_normal(static_cast<Index>(s / 3), n0);
      face_normal(g, n1);
      const double l0 = std::sqrt(n0[0] * n0[0] + n0[1] * n0[1] + n0[2] * n0[2]);
      const double l1 = std::sqrt(n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2]);
      if (l0 > 0 && l1 > 0 && (n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2]) < cos_limit * l0 * l1) feature_[s] = 1;
    }
  }

  // Per vertex: its faces' planes weighted by area, and the constraint planes of its free
  // boundary edges. Parallel over vertices, O(F).
  void init_quadrics() {
    // Each face's unit normal, plane offset and area, computed once (each of its three vertices
    // sums the face's plane); area 0 for a degenerate face, which adds nothing.
    std::vector<double> planes(5 * face_alive_.size());
    tbb::parallel_for(std::size_t{0}, face_alive_.size(), [&](std::size_t fi) {
      if (fi % 8192 == 0) interruption_point();
      double n[3];
      face_normal(static_cast<Index>(fi), n);
      double* plane = planes.data() + 5 * fi;
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!(len > 0)) {
        std::fill(plane, plane + 5, 0.0);
        return;
      }
      const double* a = point(tri_[3 * fi]);
      for (int d = 0; d < 3; ++d) plane[d] = n[d] / len;
      plane[3] = -(plane[0] * a[0] + plane[1] * a[1] + plane[2] * a[2]);
      plane[4] = 0.5 * len;
    });
    tbb::parallel_for(std::size_t{0}, vertex_.size(), [&](std::size_t vi) {
      if (vi % 4096 == 0) interruption_point();
      const Index v = static_cast<Index>(vi);
      Quadric& Q = vertex_[v].q;
      const Index* fs = faces_of(v);
      for (Index i = 0; i < vf_count_[v]; ++i) {
        const Index f = fs[i];
        const double* plane = planes.data() + 5 * static_cast<std::size_t>(f);
        const double area = plane[4];
        if (!(area > 0)) continue;
        const double un[3] = {plane[0], plane[1], plane[2]};
        Q.add_plane(un[0], un[1], un[2], plane[3], area);
        Q.area += area;
        if (!lines_) continue;
        const int k = corner_of(f, v);
        // The line edges leaving and entering v.
        for (const int slot : {k, (k + 2) % 3}) {
          const bool free_boundary = !options_.lock_boundary && slot_boundary_[3 * f + slot];
          const bool feature = !feature_.empty() && feature_[3 * f + slot];
          if (!free_boundary && !feature) continue;
          const double* p = point(tri_[3 * f + slot]);
          const double* q = point(tri_[3 * f + (slot + 1) % 3]);
          const double e[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
          double c[3] = {e[1] * un[2] - e[2] * un[1], e[2] * un[0] - e[0] * un[2], e[0] * un[1] - e[1] * un[0]};
          const double cl = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
          if (!(cl > 0)) continue;
          for (double& x : c) x /= cl;
          const double e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
          const double weight = free_boundary ? kBoundaryWeight : kFeatureWeight;
          Q.add_plane(c[0], c[1], c[2], -(c[0] * p[0] + c[1] * p[1] + c[2] * p[2]), weight * e2);
        }
      }
    });
  }

  // One candidate per live edge of the faces [face_lo, face_hi) (its slot a -> b with a < b, or
  // its only slot on the boundary; in a worker only edges between interior vertices), costs
  // computed in parallel, then one O(E) heap build.
  void init_heap(std::size_t face_lo, std::size_t face_hi) {
    std::vector<Index> faces;  // the live ones (after the region phase, a small fraction)
    faces.reserve(face_hi - face_lo);
    for (std::size_t f = face_lo; f < face_hi; ++f)
      if (face_alive_[f]) faces.push_back(static_cast<Index>(f));
    const std::size_t slots = 3 * faces.size();
    std::vector<Candidate> all(slots);
    blocked_at_start_.assign(slots, 0);
    auto slot = [&](std::size_t i) { return 3 * static_cast<std::size_t>(faces[i / 3]) + i % 3; };
    auto each = [&](std::size_t i) {
      if (i % 4096 == 0) interruption_point();
      const std::size_t s = slot(i);
      all[i].u = -1;
      const Index a = tri_[s], b = tri_[s - s % 3 + (s % 3 + 1) % 3];
      if ((a < b || slot_boundary_[s]) && eligible(a, b)) {
        const Placement p = place(a, b);
        if (p.status == Placement::kValid)
          all[i] = {key(p.cost), a, b, tick_};
        else if (p.status == Placement::kNotNow)
          blocked_at_start_[i] = 1;
      }
    };
    if (worker_) {
      for (std::size_t i = 0; i < slots; ++i) each(i);  // workers already run in parallel
    } else {
      tbb::parallel_for(std::size_t{0}, slots, each);
    }
    for (const Candidate& c : all)
      if (c.u >= 0) heap_.push(c);
    for (std::size_t i = 0; i < slots; ++i)
      if (blocked_at_start_[i]) {
        const std::size_t s = slot(i);
        block(tri_[s], tri_[s - s % 3 + (s % 3 + 1) % 3]);
      }
    blocked_at_start_ = {};
  }

  // In a worker, only edges joining two interior vertices of its region collapse (both ends'
  // neighbours are then in the region: nothing another worker touches).
  bool eligible(Index a, Index b) const { return !worker_ || (interior_[a] && interior_[b]); }

  // The region phase: the vertex numbering cut into a power of two of equal ranges (compact
  // regions along the Morton curve), each decimated greedily by its own worker, concurrently,
  // with the vertices on region borders frozen; then again with pairs of neighbouring ranges
  // merged (what was a border between them is free now), down to two regions; then the exact
  // greedy phase starts afresh from every live edge. Ranges nest from level to level, so a live
  // face's vertices stay in the region of its first smallest vertex, whose worker owns it.
  // Deterministic: the regions depend on the mesh alone. O(F log F / threads) plus O(V + F) per level.
  void run_regions(std::size_t target) {
    std::size_t regions = 2;
    while (2 * regions <= std::min(kMaxRegions, face_alive_.size() / kRegionFaces)) regions *= 2;
    const std::size_t goal = (regions > 2 ? kRegionPhaseFactor : kHalvesPhaseFactor) * target;
    for (; regions >= 2; regions /= 2) decimate_regions(goal, target, regions);
  }

  // One level of the region phase: each region towards its share of `goal` faces plus the faces
  // around the frozen borders (which mostly stay).
  void decimate_regions(std::size_t goal, std::size_t target, std::size_t regions) {
    const std::size_t n = vertex_.size(), m = face_alive_.size();
    std::vector<Index> region_lo(regions + 1);
    for (std::size_t r = 0; r <= regions; ++r) region_lo[r] = static_cast<Index>(n * r / regions);
    std::vector<std::uint32_t> region_of(n);
    for (std::size_t r = 0; r < regions; ++r)
      std::fill(region_of.begin() + region_lo[r], region_of.begin() + region_lo[r + 1], static_cast<std::uint32_t>(r));
    interior_.assign(n, 1);
    for (std::size_t f = 0; f < m; ++f) {
      const Index* c = tri_.data() + 3 * f;
      if (face_alive_[f] && (region_of[c[0]] != region_of[c[1]] || region_of[c[0]] != region_of[c[2]]))
        interior_[c[0]] = interior_[c[1]] = interior_[c[2]] = 0;
    }
    std::size_t band = 0;
    for (std::size_t f = 0; f < m; ++f) {
      const Index* c = tri_.data() + 3 * f;
      band += face_alive_[f] && !(interior_[c[0]] && interior_[c[1]] && interior_[c[2]]);
    }
    goal += band;
    if (live_faces_ <= goal + live_faces_ / kLevelWorth) {
      interior_ = {};
      return;
    }
    std::vector<std::unique_ptr<QuadricDecimator>> workers(regions);
    std::vector<std::size_t> floor(regions);
    tbb::parallel_for(std::size_t{0}, regions, [&](std::size_t r) {
      const std::size_t face_lo = face_start_[region_lo[r]], face_hi = face_start_[region_lo[r + 1]];
      workers[r] = std::make_unique<QuadricDecimator>(*this, region_lo[r], region_lo[r + 1], face_lo, face_hi);
      floor[r] = (face_hi - face_lo) * target / std::max<std::size_t>(m, 1);
    });
    // Rounds of a rising cost limit shared by all regions (about x1.2 a round, in the keys' float
    // bits), so that every region stops near the same error, until the faces left reach the goal.
    std::uint32_t limit = kNoKeyLimit;
    for (auto& w : workers)
      if (!w->heap_.empty()) limit = std::min(limit, w->heap_.min_key());  // nothing is ahead yet
    std::size_t live = live_faces_;
    while (live > goal && limit != kNoKeyLimit) {
      report_faces(live);
      interruption_point();
      limit = limit > kNoKeyLimit - kRoundStep ? kNoKeyLimit - 1 : limit + kRoundStep;
      tbb::parallel_for(std::size_t{0}, regions, [&](std::size_t r) { workers[r]->run(floor[r], nullptr, 0, limit); });
      live = 0;
      bool more = false;
      for (std::size_t r = 0; r < regions; ++r) {
        live += workers[r]->live_faces_;
        more =
            more || (workers[r]->live_faces_ > floor[r] && !(workers[r]->ahead_empty() && workers[r]->heap_.empty()));
      }
      if (!more || limit == kNoKeyLimit - 1) break;
    }
    std::vector<Index> merged;
    merged.reserve(3 * m);
    live_faces_ = 0;
    for (std::size_t r = 0; r < regions; ++r) {
      const QuadricDecimator& w = *workers[r];
      for (Index v = region_lo[r]; v < region_lo[r + 1]; ++v) {
        const Index start = static_cast<Index>(merged.size());
        merged.insert(merged.end(), w.faces_of(v), w.faces_of(v) + vf_count_[v]);
        vf_start_[v] = start;
      }
      live_faces_ += w.live_faces_;
    }
    pool_ = std::move(merged);
    workers.clear();
    interior_ = {};
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t v) {
      vertex_[v].changed = 0;
      flags_[v] &= static_cast<std::uint8_t>(~kBlocked);
    });
    tick_ = 0;
    std::fill(mark_.begin(), mark_.end(), 0);
    tag_ = 0;
  }

  // ---- the one-ring view of a vertex: its faces with the neighbours before and after it
  struct Corner {
    Index face, next, prev;
    int slot;  // corner index of the vertex in the face
  };

  void ring(Index v, std::vector<Corner>& out) const {
    out.clear();
    const Index* fs = faces_of(v);
    for (Index i = 0; i < vf_count_[v]; ++i) {
      const Index f = fs[i];
      const int k = corner_of(f, v);
      out.push_back({f, tri_[3 * f + (k + 1) % 3], tri_[3 * f + (k + 2) % 3], k});
    }
  }

  // How a vertex may move: 2 fixed (locked boundary, or a feature corner or end: not exactly two
  // line edges), 1 on a line (feature or free boundary), 0 free. O(d^2) where lines exist.
  int vertex_class(Index v) const {
    if (flags_[v] & kFixed) return 2;
    if (!lines_) return 0;
    return line_class(v);
  }
  // vertex_class of a vertex that is not fixed, where lines exist.
  int line_class(Index v) const {
    thread_local std::vector<Corner> corners;  // place() runs in parallel while the heap is built
    thread_local std::vector<Index> line_ends;
    ring(v, corners);
    line_ends.clear();
    for (const Corner& c : corners) {
      if (slot_is_line_now(c.face, c.slot, v, c.next)) line_ends.push_back(c.next);
      if (slot_is_line_now(c.face, (c.slot + 2) % 3, c.prev, v)) line_ends.push_back(c.prev);
    }
    std::sort(line_ends.begin(), line_ends.end());
    const auto lines = std::unique(line_ends.begin(), line_ends.end()) - line_ends.begin();
    return lines == 0 ? 0 : lines == 2 ? 1 : 2;
  }

  // Whether the edge in slot k of face f (from a to b) is a line now: a feature, or (free
  // boundary) an edge no other live face holds reversed.
  bool slot_is_line_now(Index f, int k, Index a, Index b) const {
    if (!feature_.empty() && feature_[3 * f + k]) return true;
    if (options_.lock_boundary || !any_boundary_) return false;
    return reverse_face(f, a, b) < 0;
  }

  bool edge_is_line(Index u, Index v) const {
    const Index* fs = faces_of(u);
    for (Index i = 0; i < vf_count_[u]; ++i) {
      const Index f = fs[i];
      const int k = corner_of(f, u);
      if (tri_[3 * f + (k + 1) % 3] == v && slot_is_line_now(f, k, u, v)) return true;
      if (tri_[3 * f + (k + 2) % 3] == v && slot_is_line_now(f, (k + 2) % 3, v, u)) return true;
    }
    return false;
  }

  // Where the merged vertex goes and what it costs: the quadric's optimum, else the best point of
  // the segment (optimal()); a fixed vertex stays, a line vertex
  // stays unless the edge runs along its line. O(1) without lines, O(d^2) with them.
  Placement place(Index u, Index v) const {
    Placement p;
    Quadric q = vertex_[u].q;
    q += vertex_[v].q;
    p.area = q.area;
    if ((flags_[u] & kFixed) && (flags_[v] & kFixed)) {
      p.status = Placement::kNever;  // locked vertices stay locked
      return p;
    }
    const int cu = vertex_class(u), cv = vertex_class(v);
    const bool along = (cu > 0 || cv > 0) && lines_ && edge_is_line(u, v);
    if (cu == 2 && cv == 2) return p;
    const double *pu = point(u), *pv = point(v);
    auto at = [&](Index w) {
      p.keep = w;
      std::copy(point(w), point(w) + 3, p.x);
      p.cost = q.error(p.x);
    };
    if (cu == 2 || cv == 2) {
      const int other = cu == 2 ? cv : cu;
      if (other == 1 && !along) return p;
      at(cu == 2 ? u : v);
    } else if (cu == 1 && cv == 1) {
      if (!along) return p;
      p.cost = optimal(q, pu, pv, p.x);
      p.keep = u;
    } else if (cu == 1 || cv == 1) {
      at(cu == 1 ? u : v);
    } else {
      p.cost = optimal(q, pu, pv, p.x);
      p.keep = u;
    }
    p.cost = std::max(0.0, p.cost);
    p.status = std::isfinite(p.cost) ? Placement::kValid : Placement::kNever;
    return p;
  }

  // The placement and its error: the quadric's optimum (where A x = -b the error is b.x + c),
  // else the minimum of the error along the segment, in closed form: e(pv + t d) = e0 + 2 g t +
  // h t^2 with g = d.(A pv + b) and h = d.A d, at t = -g / h clamped to [0, 1] (the midpoint
  // where h is too small to tell, a direction the quadric does not see). O(1).
  static double optimal(const Quadric& q, const double* pu, const double* pv, double* x) {
    const double* Q = q.q;
    const double d[3] = {pu[0] - pv[0], pu[1] - pv[1], pu[2] - pv[2]};
    const double e2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (q.optimum(x)) {
      // Far from the edge the solve is trusted no more than the conditioning test: fall back.
      const double m[3] = {0.5 * (pu[0] + pv[0]) - x[0], 0.5 * (pu[1] + pv[1]) - x[1], 0.5 * (pu[2] + pv[2]) - x[2]};
      if (m[0] * m[0] + m[1] * m[1] + m[2] * m[2] <= 16.0 * e2) return Q[3] * x[0] + Q[6] * x[1] + Q[8] * x[2] + Q[9];
    }
    const double w[3] = {Q[0] * pv[0] + Q[1] * pv[1] + Q[2] * pv[2] + Q[3],
                         Q[1] * pv[0] + Q[4] * pv[1] + Q[5] * pv[2] + Q[6],
                         Q[2] * pv[0] + Q[5] * pv[1] + Q[7] * pv[2] + Q[8]};
    const double ad[3] = {Q[0] * d[0] + Q[1] * d[1] + Q[2] * d[2], Q[1] * d[0] + Q[4] * d[1] + Q[5] * d[2],
                          Q[2] * d[0] + Q[5] * d[1] + Q[7] * d[2]};
    const double g = d[0] * w[0] + d[1] * w[1] + d[2] * w[2], h = d[0] * ad[0] + d[1] * ad[1] + d[2] * ad[2];
    const double t = h > 1e-12 * (Q[0] + Q[4] + Q[7]) * e2 ? std::clamp(-g / h, 0.0, 1.0) : 0.5;
    for (int k = 0; k < 3; ++k) x[k] = pv[k] + t * d[k];
    return q.error(x);
  }

  // The next cheapest candidate. The heap is read a few candidates ahead, their vertex records
  // prefetched: taken in cost order, candidates touch memory at random, and this hides the
  // latency. The look-ahead stays sorted and takes any cheaper key queued meanwhile, so the order
  // is exactly the heap's.
  Candidate next_candidate() {
    if (head_ >= kLookAhead) {  // drop the taken ones now and then, not one memmove per take
      ahead_.erase(ahead_.begin(), ahead_.begin() + static_cast<std::ptrdiff_t>(head_));
      head_ = 0;
    }
    while (ahead_.size() - head_ < kLookAhead && !heap_.empty()) {
      const Candidate c = heap_.pop();
      for (const Index w : {c.u, c.v}) {
        const char* record = reinterpret_cast<const char*>(&vertex_[w]);
        __builtin_prefetch(record);
        __builtin_prefetch(record + 64);
        __builtin_prefetch(point(w));
        __builtin_prefetch(&parent_[w]);
        __builtin_prefetch(&flags_[w]);
        __builtin_prefetch(&vf_start_[w]);
        __builtin_prefetch(&vf_count_[w]);
      }
      ahead_.push_back(c);
    }
    // Later stages, once the earlier lines have arrived: the face lists, then the triangles, then
    // the neighbours' records (what legal() and collapse() walk).
    const std::size_t n = ahead_.size() - head_;
    if (n > 16) prefetch_faces(ahead_[head_ + 16], 0);
    if (n > 8) prefetch_faces(ahead_[head_ + 8], 1);
    if (n > 3) prefetch_faces(ahead_[head_ + 3], 2);
    return ahead_[head_++];
  }

  bool ahead_empty() const { return head_ == ahead_.size(); }
  bool next_key_above(std::uint32_t limit) {
    return !ahead_empty() ? ahead_[head_].key > limit : !heap_.empty() && heap_.min_key() > limit;
  }
  std::uint32_t next_key() const { return ahead_empty() ? heap_.last() : ahead_[head_].key; }

  void prefetch_faces(const Candidate& c, int stage) const {
    for (const Index w : {c.u, c.v}) {
      const Index* fs = pool_.data() + vf_start_[w];
      if (stage == 0) {
        __builtin_prefetch(fs);
        __builtin_prefetch(fs + 8);
        continue;
      }
      const Index n = std::min<Index>(vf_count_[w], 12);
      for (Index i = 0; i < n; ++i) {
        const Index* t = tri_.data() + 3 * fs[i];
        if (stage == 1) {
          __builtin_prefetch(t);
        } else {
          for (int k = 0; k < 3; ++k) __builtin_prefetch(point(t[k]));
        }
      }
    }
  }

  void queue(const Candidate& c) {
    if (ahead_empty() || c.key >= ahead_.back().key) {
      heap_.push(c);
      return;
    }
    ahead_.insert(std::upper_bound(ahead_.begin() + static_cast<std::ptrdiff_t>(head_), ahead_.end(), c,
                                   [](const Candidate& a, const Candidate& b) { return a.key < b.key; }),
                  c);
    if (ahead_.size() - head_ > kLookAhead) {
      heap_.push(ahead_.back());  // its key is the heap's last: it comes out first again
      ahead_.pop_back();
    }
  }

  // The surviving vertex a vertex was merged into (path halving).
  Index find(Index v) {
    while (parent_[v] != v) {
      parent_[v] = parent_[parent_[v]];
      v = parent_[v];
    }
    return v;
  }

  // A refused edge: the next collapse beside either end queues its edges again.
  void block(Index u, Index v) {
    flags_[u] |= kBlocked;
    flags_[v] |= kBlocked;
  }

  // The heap key: the cost as a float rounded up (no key underrates its cost), whose bit pattern
  // orders like the value for non-negative floats. Costs grow as the mesh's size to the fourth:
  // they are taken relative to it (times a power of two), or a mesh of size 1e-21 would have
  // every cost below float's range, all keys 0 and collapses in no order.
  std::uint32_t key(double cost) const {
    cost = cost_scale_ > 0 ? cost * cost_scale_ : std::ldexp(cost, cost_exponent_);
    const float k = static_cast<float>(std::min(cost, 3e38));
    std::uint32_t bits;
    std::memcpy(&bits, &k, sizeof bits);
    // k is finite and >= 0: the next float up is the next bit pattern (no libm call on the hot path).
    return static_cast<double>(k) < cost ? bits + 1 : bits;
  }

  std::uint32_t next_tag() {
    if (++tag_ == 0) {
      std::fill(mark_.begin() + lo_, mark_.begin() + hi_, 0);  // a worker marks its own vertices only
      tag_ = 1;
    }
    return tag_;
  }

  // The link condition (with a virtual vertex joined to every boundary vertex): the neighbours
  // u and v share are exactly the apexes of the faces on edge uv, no edge joins those apexes on
  // both sides (a tetrahedron), an interior edge never joins two boundary vertices and a lone
  // triangle never collapses. Then no face may turn by more than the normal limit or degenerate.
  // `last_face`: one face is left to remove, so only a boundary edge may go. O(d).
  bool legal(Index keep, Index gone, const double* x, bool last_face) {
    ring(keep, ring_keep_);
    ring(gone, ring_gone_);
    Index apex[2] = {-1, -1};
    int shared = 0;
    for (const Corner& c : ring_keep_)
      if (c.next == gone || c.prev == gone) {
        if (shared == 2) return false;
        apex[shared++] = c.next == gone ? c.prev : c.next;
      }
    if (shared == 0) return false;
    const bool boundary_edge = shared == 1;
    if (last_face && !boundary_edge) return false;
    if (!boundary_edge && (flags_[keep] & kBoundary) && (flags_[gone] & kBoundary)) return false;
    const std::uint32_t tag = next_tag();
    for (const Corner& c : ring_keep_) mark_[c.next] = mark_[c.prev] = tag;
    for (const Corner& c : ring_gone_)
      for (const Index w : {c.next, c.prev})
        if (w != keep && mark_[w] == tag && w != apex[0] && w != apex[1]) return false;
    if (boundary_edge) {
      // A lone triangle: all three of its edges on the boundary.
      int boundary_sides = 0;
      for (const Corner& c : ring_keep_)
        if (c.next == gone || c.prev == gone)
          for (int k = 0; k < 3; ++k) boundary_sides += face_across(3 * c.face + k) < 0;
      if (boundary_sides == 3) return false;
    } else {
      auto has_face_with = [&](const std::vector<Corner>& r, Index other) {
        for (const Corner& c : r)
          if (c.next != other && c.prev != other &&
              ((c.next == apex[0] && c.prev == apex[1]) || (c.next == apex[1] && c.prev == apex[0])))
            return true;
        return false;
      };
      if (has_face_with(ring_keep_, gone) && has_face_with(ring_gone_, keep)) return false;
    }
    // Normals of the faces that stay, before and after the move.
    for (const auto* r : {&ring_keep_, &ring_gone_}) {
      const Index moving = r == &ring_keep_ ? keep : gone;
      const Index other = r == &ring_keep_ ? gone : keep;
      for (const Corner& c : *r) {
        if (c.next == other || c.prev == other) continue;
        const double *a = point(moving), *b = point(c.next), *d = point(c.prev);
        double before[3], after[3];
        triangle_normal(a, b, d, before);
        triangle_normal(x, b, d, after);
        const double lb = dot(before, before), la = dot(after, after);
        if (!(lb > 0)) continue;  // already degenerate: no direction to keep
        if (!(la > 1e-24 * lb)) return false;
        if (dot(before, after) < cos_limit_ * std::sqrt(lb * la)) return false;
      }
    }
    return true;
  }

  static double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  static void triangle_normal(const double* a, const double* b, const double* c, double* n) {
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
  }

  void remove_face_from(Index v, Index f) {
    Index* fs = pool_.data() + vf_start_[v];
    for (Index i = 0; i < vf_count_[v]; ++i)
      if (fs[i] == f) {
        fs[i] = fs[--vf_count_[v]];
        return;
      }
  }

  // Merges `gone` into `keep` at x: the faces on the edge die (their other two edges fuse, and
  // keep a feature flag either had), gone's faces switch to keep, keep's face list is rewritten at
  // the pool's end, and the edges around keep (and around blocked neighbours) are re-queued. O(d log E).
  void collapse(Index keep, Index gone, const double* x) {
    for (const Corner& c : ring_keep_) {
      if (c.next != gone && c.prev != gone) continue;
      const Index f = c.face;
      const Index apex = c.next == gone ? c.prev : c.next;
      if (!feature_.empty()) fuse_feature_flags(f, keep, gone, apex);
      face_alive_[f] = 0;
      --live_faces_;
      remove_face_from(apex, f);
    }
    const std::size_t start = pool_.size();
    for (const Corner& c : ring_keep_)
      if (face_alive_[c.face]) pool_.push_back(c.face);
    for (const Corner& c : ring_gone_)
      if (face_alive_[c.face]) {
        tri_[3 * c.face + c.slot] = keep;
        pool_.push_back(c.face);
      }
    vf_start_[keep] = static_cast<Index>(start);
    vf_count_[keep] = static_cast<Index>(pool_.size() - start);
    vf_count_[gone] = 0;
    vertex_[keep].q += vertex_[gone].q;
    std::copy(x, x + 3, point(keep));
    flags_[keep] |= flags_[gone] & kBoundary;
    flags_[gone] = 0;
    vertex_[keep].changed = ++tick_;
    parent_[gone] = keep;
    if (flags_[keep] & kBlocked) {
      flags_[keep] &= ~kBlocked;
      requeue_edges(keep);
    }
    // Neighbours with refused edges: their legality may have changed with keep's move. They are
    // the neighbours of keep and gone before the collapse (the rings legal() gathered; keep's and
    // gone's own flags are clear by now).
    neighbour_scratch_.clear();
    for (const auto* r : {&ring_keep_, &ring_gone_})
      for (const Corner& c : *r)
        for (const Index w : {c.next, c.prev})
          if (flags_[w] & kBlocked) {
            flags_[w] &= ~kBlocked;
            neighbour_scratch_.push_back(w);
          }
    for (const Index w : neighbour_scratch_) requeue_edges(w);
    if (pool_.size() > 2 * 3 * live_faces_ + 4096) compact_pool();
    if (heap_.size() > 6 * live_faces_ + 4096) compact_heap();
  }

  // The two edges of dying face f other than keep-gone become one: each face across them takes
  // the union of their feature flags.
  void fuse_feature_flags(Index f, Index keep, Index gone, Index apex) {
    std::size_t slots[2] = {0, 0};
    for (int k = 0; k < 3; ++k) {
      const Index a = tri_[3 * f + k], b = tri_[3 * f + (k + 1) % 3];
      if ((a == gone && b == apex) || (a == apex && b == gone)) slots[0] = 3 * f + k;
      if ((a == keep && b == apex) || (a == apex && b == keep)) slots[1] = 3 * f + k;
    }
    const std::uint8_t flag = feature_[slots[0]] | feature_[slots[1]];
    for (const std::size_t s : slots) {
      const Index g = face_across(s);
      if (g < 0) continue;
      const Index a = tri_[s], b = tri_[s - s % 3 + (s % 3 + 1) % 3];
      for (int k = 0; k < 3; ++k)
        if (tri_[3 * g + k] == b && tri_[3 * g + (k + 1) % 3] == a) feature_[3 * g + k] = flag;
    }
  }

  void requeue_edges(Index v) {
    if (worker_ && !interior_[v]) return;
    ring(v, ring_scratch2_);
    const std::uint32_t tag = next_tag();
    mark_[v] = tag;
    for (const Corner& c : ring_scratch2_)
      for (const Index w : {c.next, c.prev}) {
        if (mark_[w] == tag) continue;
        mark_[w] = tag;
        if (!eligible(v, w)) continue;
        const Placement p = place(v, w);
        if (p.status != Placement::kValid) continue;
        queue({key(p.cost), v, w, tick_});
      }
  }

  // The heap ran dry with faces above the target: every refused edge gets another chance. O(V).
  bool retry_blocked() {
    bool any = false;
    for (Index v = lo_; v < hi_; ++v)
      if ((flags_[v] & kAlive) && (flags_[v] & kBlocked)) {
        flags_[v] &= ~kBlocked;
        requeue_edges(v);
        any = true;
      }
    return any;
  }

  void compact_pool() {
    std::vector<Index> fresh;
    fresh.reserve(3 * live_faces_ + 1024);
    for (Index v = lo_; v < hi_; ++v) {
      const Index start = static_cast<Index>(fresh.size());
      fresh.insert(fresh.end(), pool_.begin() + vf_start_[v], pool_.begin() + vf_start_[v] + vf_count_[v]);
      vf_start_[v] = start;
    }
    pool_ = std::move(fresh);
  }

  // Entries mapped to their survivors, self-edges dropped, one entry per edge (the lowest key:
  // still a lower bound). O(H log H), when duplicates have piled up.
  void compact_heap() {
    std::vector<Candidate> items = heap_.drain();
    for (Candidate& c : items) {
      const Index u = find(c.u), v = find(c.v);
      if (u != c.u || v != c.v) c.tick = 0;  // stale
      c.u = std::min(u, v);
      c.v = std::max(u, v);
    }
    items.erase(std::remove_if(items.begin(), items.end(), [](const Candidate& c) { return c.u == c.v; }), items.end());
    // In (u, v, key) order: a counting sort by u over this decimator's vertices, then each
    // vertex's few entries sorted by (v, key); the first of each edge is kept. O(H + V).
    std::vector<std::size_t> start(static_cast<std::size_t>(hi_ - lo_) + 1, 0);
    for (const Candidate& c : items) ++start[c.u - lo_ + 1];
    for (std::size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
    std::vector<Candidate> sorted(items.size());
    {
      std::vector<std::size_t> fill(start.begin(), start.end() - 1);
      for (const Candidate& c : items) sorted[fill[c.u - lo_]++] = c;
    }
    auto by_edge = [](const Candidate& a, const Candidate& b) { return a.v != b.v ? a.v < b.v : a.key < b.key; };
    for (std::size_t i = 0; i + 1 < start.size(); ++i) {
      const auto first = sorted.begin() + static_cast<std::ptrdiff_t>(start[i]);
      const auto last = sorted.begin() + static_cast<std::ptrdiff_t>(start[i + 1]);
      if (last - first < 2) continue;
      std::sort(first, last, by_edge);
    }
    for (std::size_t i = 0; i < sorted.size(); ++i)
      if (i == 0 || sorted[i].u != sorted[i - 1].u || sorted[i].v != sorted[i - 1].v) heap_.push(sorted[i]);
  }

  std::shared_ptr<DecimationState> owned_;  // the main decimator's; workers borrow it
  DecimationState& state_;
  std::vector<VertexData>& vertex_ = state_.vertex;
  std::vector<double>& pos_ = state_.pos;
  std::vector<std::uint8_t>& flags_ = state_.flags;
  std::vector<Index>& parent_ = state_.parent;
  std::vector<Index>& tri_ = state_.tri;
  void report_faces(std::size_t live) const {
    if (worker_ || progress_from_ <= progress_to_) return;
    report_progress(progress_from_ - std::min(live, progress_from_), progress_from_ - progress_to_);
  }

  std::vector<std::uint8_t>&face_alive_ = state_.face_alive, &slot_boundary_ = state_.slot_boundary,
  &feature_ = state_.feature;
  std::vector<Index>&vf_start_ = state_.vf_start, &vf_count_ = state_.vf_count;
  std::vector<std::uint32_t>& mark_ = state_.mark;
  std::vector<Index>&original_ = state_.original, &internal_ = state_.internal;
  std::vector<std::uint8_t>& interior_ = state_.interior;
  const DecimateOptions& options_;
  int cost_exponent_ = 0;    // key() scales costs by 2^cost_exponent_: -4 x the size's exponent
  double cost_scale_ = 1.0;  // 2^cost_exponent_ where representable, else 0 (key() calls ldexp)
  bool worker_ = false, regions_pending_ = false;
  Index lo_ = 0, hi_ = 0;  // the vertices this decimator owns
  std::vector<Index> pool_;
  std::vector<std::size_t> face_start_;  // main: the first face whose smallest vertex is v, per v
  std::vector<Index> face_internal_;     // main: input face -> internal face
  std::vector<std::uint8_t> blocked_at_start_;
  std::uint32_t tag_ = 0, tick_ = 0;
  CandidateHeap heap_;
  static constexpr std::size_t kLookAhead = 32;
  std::vector<Candidate> ahead_;  // sorted by key; ahead_[head_] is next
  std::size_t head_ = 0;
  std::size_t live_faces_ = 0;
  double cos_limit_ = -2.0;
  double origin_[3] = {0, 0, 0};          // main: the local frame's origin (input coordinates = local + origin_)
  const double* input_points_ = nullptr;  // main: the input's n x 3 points (the mesh outlives the decimator)
  bool any_boundary_ = false, lines_ = false;
  std::size_t progress_from_ = 0, progress_to_ = 0;
  std::vector<Corner> ring_keep_, ring_gone_, ring_scratch2_;
  std::vector<Index> neighbour_scratch_;
};

}  // namespace

struct detail::QuadricDecimation::Impl {
  Impl(const HalfEdgeMesh& mesh, const DecimateOptions& options) : decimator(mesh, options) {}
  QuadricDecimator decimator;
};

detail::QuadricDecimation::QuadricDecimation(const HalfEdgeMesh& mesh, const DecimateOptions& options)
    : impl_(std::make_unique<Impl>(mesh, options)) {}
detail::QuadricDecimation::~QuadricDecimation() = default;
bool detail::QuadricDecimation::run(std::size_t target) { return impl_->decimator.run(target); }
void detail::QuadricDecimation::set_progress(std::size_t from, std::size_t to) {
  impl_->decimator.set_progress(from, to);
}
DecimatedLevel detail::QuadricDecimation::snapshot() const { return impl_->decimator.snapshot(); }

std::vector<CollapseRecord> quadric_collapse_trace(const HalfEdgeMesh& mesh, std::size_t count,
                                                   const DecimateOptions& options) {
  detail::require_triangles(mesh, "decimation");
  QuadricDecimator decimator(mesh, options);
  std::vector<CollapseRecord> trace;
  decimator.run(0, &trace, count);
  return trace;
}

}  // namespace shapekit::processing
