#pragma once
// Patches of a triangle mesh proven free of intersections among their own triangles, so that a
// self-intersection test need not test the pairs inside one: the neighbours around every corner,
// which are most of its candidates. A patch is an edge-connected set of triangles forming a
// topological disk whose projection along a coordinate axis is injective, which is decided
// exactly: every triangle projects with the same strict orientation, the triangles around each
// interior vertex wind once around it, and the boundary projects to a simple polygon. The
// projection is then a local homeomorphism on the open disk whose boundary maps to a Jordan
// curve; its degree is one inside that curve and zero outside, so it is injective, and two
// triangles of the patch meet only where the mesh joins them (shared corners and edges). (The
// degree argument alone excludes a vertex wound twice; its check is a cheap second guard.)
// Growth is a heuristic (any patch that passes the checks is sound); a refused patch costs
// only the time to grow it, its triangles are tested as before.
// O(n) for n triangles, plus O(b log b) for the b boundary edges of a patch.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "orientation.hpp"
#include "shapekit/types.hpp"

namespace shapekit::cgal_detail {

constexpr std::uint32_t kNoPatch = std::numeric_limits<std::uint32_t>::max();

namespace injective_detail {

// Triangles grow patches only with triangles of their own cell of a coarse grid (by first
// corner), so that cells run in parallel and each writes only its own triangles' patch numbers
// (a mesh's triangle order need not be local: a uv-sphere's lists one triangle of each quad,
// then the other). About kCellFaces triangles a cell; the size cap keeps boundaries short and a
// refused patch cheap (it costs only its own pairs).
constexpr std::size_t kCellFaces = 16384, kMaxPatch = 4096, kMinPatch = 16;
constexpr std::uint32_t kRefused = kNoPatch - 1;

// Per-thread vertex records of the patch being grown and checked: a vertex is a corner of the
// patch where `member` holds the growth's number, and its counts are valid where `stamp` holds
// the check's (a patch grown again smaller keeps its patch number, not these).
struct VertexScratch {
  explicit VertexScratch(std::size_t n_vertices)
      : member(n_vertices, 0), stamp(n_vertices, 0), boundary_edges(n_vertices), windings(n_vertices) {}
  std::vector<std::uint32_t> member, stamp;
  std::vector<int> boundary_edges, windings;
  std::uint32_t growth = 0, check = 0;
};

// The cell of each triangle (its first corner's, in a grid of about kCellFaces triangles a
// cell) and the triangles of each cell, in order.
struct Cells {
  std::vector<std::uint32_t> of;
  std::vector<std::size_t> start;  // triangles of cell c: faces[start[c] .. start[c + 1])
  std::vector<Index> faces;
  std::vector<std::array<Index, 3>> across;  // the caller's, -1 where that triangle is in another cell
  // Bit 2 axis + (sign > 0) of triangle f: it projects along the axis with that orientation
  // (exact), its normal within about 72 degrees of the axis. (Rounded arithmetic for the cone:
  // it only keeps patches from reaching round a surface, where their projections fold.) Bits 6
  // and 7: the axis of the normal's largest component, along which a patch seeded there grows.
  std::vector<std::uint8_t> joins;

  Cells(const SiPoint* points, const std::vector<std::array<Index, 3>>& triangles,
        std::vector<std::array<Index, 3>> across_any)
      : across(std::move(across_any)) {
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (std::size_t f = 0; f < triangles.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const double x = points[triangles[f][0]][k];
        lo[k] = f ? std::min(lo[k], x) : x, hi[k] = f ? std::max(hi[k], x) : x;
      }
    // A surface meets about m^2 of the m^3 cells.
    const auto m =
        static_cast<std::uint32_t>(std::max(1.0, std::round(std::sqrt(double(triangles.size()) / double(kCellFaces)))));
    auto index = [&](double x, int k) {
      const double t = hi[k] > lo[k] ? (x - lo[k]) / (hi[k] - lo[k]) : 0;
      return std::min(m - 1, static_cast<std::uint32_t>(std::max(0.0, t * m)));
    };
    of.resize(triangles.size());
    start.assign(std::size_t(m) * m * m + 1, 0);
    for (std::size_t f = 0; f < triangles.size(); ++f) {
      const SiPoint& p = points[triangles[f][0]];
      of[f] = (index(p.x(), 0) * m + index(p.y(), 1)) * m + index(p.z(), 2);
      ++start[of[f] + 1];
    }
    for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    faces.resize(triangles.size());
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t f = 0; f < triangles.size(); ++f) faces[fill[of[f]]++] = static_cast<Index>(f);
    joins.resize(triangles.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, triangles.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t f = r.begin(); f < r.end(); ++f) {
                          for (Index& g : across[f])
                            if (g >= 0 && of[static_cast<std::size_t>(g)] != of[f]) g = -1;
                          joins[f] = projections(points, triangles[f]);
                        }
                      });
  }

  static std::uint8_t projections(const SiPoint* points, const std::array<Index, 3>& t) {
    const SiPoint &p = points[t[0]], &q = points[t[1]], &r = points[t[2]];
    const SiKernel::Vector_3 n = CGAL::cross_product(q - p, r - p);
    const double cone = 0.3 * std::sqrt(n.squared_length());
    const int largest = std::fabs(n.x()) >= std::max(std::fabs(n.y()), std::fabs(n.z())) ? 0
                        : std::fabs(n.y()) >= std::fabs(n.z())                           ? 1
                                                                                         : 2;
    auto bits = static_cast<std::uint8_t>(largest << 6);
    for (int axis = 0; axis < 3; ++axis)
      if (std::fabs(n[axis]) >= cone) {
        const int sign = projected_orientation(p, q, r, axis);
        if (sign != 0) bits |= std::uint8_t(1u << (2 * axis + (sign > 0)));
      }
    return bits;
  }
};

// Grows and checks the patches of the triangles of one cell, writing their patch numbers (a
// patch's number is its first triangle's index) into `patch`.
class CellPatches {
 public:
  CellPatches(const SiPoint* points, const std::vector<std::array<Index, 3>>& triangles, const Cells& cells,
              std::uint32_t cell, std::vector<std::uint32_t>& patch, VertexScratch& scratch)
      : points_(points),
        triangles_(triangles),
        across_(cells.across),
        cells_(cells),
        cell_(cell),
        patch_(patch),
        scratch_(scratch) {}

  void run() {
    for (std::size_t k = cells_.start[cell_]; k < cells_.start[cell_ + 1]; ++k) {
      const auto seed = static_cast<std::size_t>(cells_.faces[k]);
      if (patch_[seed] != kNoPatch) continue;
      const int axis = cells_.joins[seed] >> 6;
      const int sign = joins(seed, axis, 1) ? 1 : joins(seed, axis, -1) ? -1 : 0;
      if (sign == 0) continue;
      // A patch whose boundary folds over itself in the projection (a large one on a curved,
      // bumpy surface) is cut back to the first quarter of its triangles (each added to the
      // ones before it as a disk, so any first ones form a disk too), and the cell's next
      // patches start that small.
      grow(seed, axis, sign);
      while (!injective(seed, axis, sign)) {
        const std::size_t keep = members_.size() / 4;
        for (std::size_t k = keep; k < members_.size(); ++k) patch_[static_cast<std::size_t>(members_[k])] = kNoPatch;
        members_.resize(keep);
        cap_ = std::max(kMinPatch, keep);
        if (keep < kMinPatch) {
          for (Index f : members_) patch_[static_cast<std::size_t>(f)] = kNoPatch;
          patch_[seed] = kRefused;
          members_.clear();
          break;
        }
      }
      if (!members_.empty()) cap_ = std::min(kMaxPatch, 2 * cap_);
    }
  }

 private:
  // (Triangles across in another cell are -1 in across_: no triangle of another cell is read.)
  bool in_patch(Index f, std::uint32_t id) const { return f >= 0 && patch_[static_cast<std::size_t>(f)] == id; }
  bool joins(std::size_t f, int axis, int sign) const { return cells_.joins[f] >> (2 * axis + (sign > 0)) & 1; }

  // Breadth-first growth from `seed` over triangles of the same projected orientation, each
  // added where the patch stays a disk: along one boundary edge with its third corner new, or
  // along two boundary edges (filling the notch between them).
  void grow(std::size_t seed, int axis, int sign) {
    const auto id = static_cast<std::uint32_t>(seed);
    const std::uint32_t growth = ++scratch_.growth;
    members_.clear();
    queue_.clear();
    auto add = [&](std::size_t f) {
      patch_[f] = id;
      members_.push_back(static_cast<Index>(f));
      for (Index v : triangles_[f]) scratch_.member[static_cast<std::size_t>(v)] = growth;
      for (Index g : across_[f])
        if (g >= 0 && patch_[static_cast<std::size_t>(g)] == kNoPatch) queue_.push_back(g);
    };
    add(seed);
    for (std::size_t next = 0; next < queue_.size() && members_.size() < cap_; ++next) {
      const auto f = static_cast<std::size_t>(queue_[next]);
      if (patch_[f] != kNoPatch) continue;
      int shared_edges = 0, shared_corners = 0;
      for (int e = 0; e < 3; ++e) {
        shared_edges += in_patch(across_[f][e], id);
        shared_corners += scratch_.member[static_cast<std::size_t>(triangles_[f][e])] == growth;
      }
      if (!((shared_edges == 1 && shared_corners == 2) || shared_edges == 2)) continue;
      if (!joins(f, axis, sign)) continue;
      add(f);
    }
  }

  // Whether the patch's projection along `axis` is injective (its triangles all have
  // orientation `sign` there): each vertex on 0 or 2 boundary edges, each interior vertex
  // wound once by the triangles around it, the boundary a simple polygon.
  bool injective(std::size_t seed, int axis, int sign) {
    const auto id = static_cast<std::uint32_t>(seed);
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    auto& s = scratch_;
    const std::uint32_t check = ++s.check;
    boundary_.clear();
    for (Index f : members_) {
      const auto& t = triangles_[static_cast<std::size_t>(f)];
      for (int c = 0; c < 3; ++c) {
        const auto v = static_cast<std::size_t>(t[c]);
        if (s.stamp[v] != check) s.stamp[v] = check, s.boundary_edges[v] = 0, s.windings[v] = 0;
        // The link of v runs from a to b counter-clockwise in the projection; it crosses the
        // half-line from v along +i upwards (winding once) exactly when a_j <= v_j < b_j, as v
        // lies left of it (the triangle (v, a, b) is positive). No arithmetic, so exact.
        Index a = t[(c + 1) % 3], b = t[(c + 2) % 3];
        if (sign < 0) std::swap(a, b);
        const double vj = points_[t[c]][j];
        s.windings[v] += points_[a][j] <= vj && vj < points_[b][j];
        if (!in_patch(across_[static_cast<std::size_t>(f)][c], id)) {
          boundary_.push_back({t[c], t[(c + 1) % 3]});
          ++s.boundary_edges[v];
          const auto w = static_cast<std::size_t>(t[(c + 1) % 3]);
          if (s.stamp[w] != check) s.stamp[w] = check, s.boundary_edges[w] = 0, s.windings[w] = 0;
          ++s.boundary_edges[w];
        }
      }
    }
    for (Index f : members_)
      for (Index v : triangles_[static_cast<std::size_t>(f)]) {
        const int edges = s.boundary_edges[static_cast<std::size_t>(v)];
        if (edges != 0 && edges != 2) return false;
        if (edges == 0 && s.windings[static_cast<std::size_t>(v)] != 1) return false;
      }
    return simple_polygon(axis, i, j);
  }

  // Whether the boundary edges, projected along `axis`, pairwise meet only at the corner two
  // consecutive ones share (every vertex is on two of them): a sweep over their boxes along i.
  bool simple_polygon(int axis, int i, int j) {
    segments_.clear();
    for (const auto& [a, b] : boundary_) {
      const SiPoint &p = points_[a], &q = points_[b];
      segments_.push_back(
          {std::min(p[i], q[i]), std::max(p[i], q[i]), std::min(p[j], q[j]), std::max(p[j], q[j]), a, b});
    }
    std::sort(segments_.begin(), segments_.end(), [](const Segment& x, const Segment& y) { return x.lo_i < y.lo_i; });
    for (std::size_t x = 0; x < segments_.size(); ++x)
      for (std::size_t y = x + 1; y < segments_.size() && segments_[y].lo_i <= segments_[x].hi_i; ++y) {
        const Segment &s = segments_[x], &u = segments_[y];
        if (s.lo_j > u.hi_j || u.lo_j > s.hi_j) continue;
        if (!apart(s.a, s.b, u.a, u.b, axis, i, j)) return false;
      }
    return true;
  }

  // Whether the projected segments ab and cd meet at most in a corner they share (conservative:
  // touching segments without a shared corner, or collinear ones, count as meeting).
  bool apart(Index a, Index b, Index c, Index d, int axis, int i, int j) const {
    const int shared = (a == c) + (a == d) + (b == c) + (b == d);
    if (shared > 1) return false;
    const SiPoint &pa = points_[a], &pb = points_[b], &pc = points_[c], &pd = points_[d];
    if (shared == 1) {
      // Corner v, other ends x and y: they overlap beyond v only on one line, on one side of v.
      const SiPoint& v = (a == c || a == d) ? pa : pb;
      const SiPoint& x = (a == c || a == d) ? pb : pa;
      const SiPoint& y = (c == a || c == b) ? pd : pc;
      if (projected_orientation(v, x, y, axis) != 0) return true;
      const int k = x[i] != v[i] ? i : j;  // along the line, x differs from v in k
      return (x[k] < v[k]) != (y[k] < v[k]) && y[k] != v[k];
    }
    const int o1 = projected_orientation(pa, pb, pc, axis), o2 = projected_orientation(pa, pb, pd, axis);
    if (o1 * o2 > 0) return true;
    const int o3 = projected_orientation(pc, pd, pa, axis), o4 = projected_orientation(pc, pd, pb, axis);
    return o3 * o4 > 0;
  }

  const SiPoint* points_;
  const std::vector<std::array<Index, 3>>& triangles_;
  const std::vector<std::array<Index, 3>>& across_;
  const Cells& cells_;
  std::uint32_t cell_;
  std::vector<std::uint32_t>& patch_;
  VertexScratch& scratch_;
  std::size_t cap_ = kMaxPatch;  // the size a patch grows to
  std::vector<Index> members_, queue_;
  std::vector<std::array<Index, 2>> boundary_;
  struct Segment {  // a boundary edge ab and its projected box
    double lo_i, hi_i, lo_j, hi_j;
    Index a, b;
  };
  std::vector<Segment> segments_;
};

}  // namespace injective_detail

// The patch of each triangle (kNoPatch where none is proven): two triangles with one patch
// number meet only in the corners or the edge they share. Triangles are vertex-index triples
// into `points`, none of them degenerate; across[f][e] is the triangle on the other side of
// edge (t[e], t[e + 1]) of triangle f (in the opposite direction), or -1 for none. O(n) for n
// triangles, plus O(b log b) for a patch of b boundary edges.
inline std::vector<std::uint32_t> injective_patches(const SiPoint* points, std::size_t n_points,
                                                    const std::vector<std::array<Index, 3>>& triangles,
                                                    std::vector<std::array<Index, 3>> across) {
  using namespace injective_detail;
  std::vector<std::uint32_t> patch(triangles.size(), kNoPatch);
  tbb::enumerable_thread_specific<VertexScratch> scratch([&] { return VertexScratch(n_points); });
  const Cells cells(points, triangles, std::move(across));
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, static_cast<std::uint32_t>(cells.start.size() - 1), 1),
                    [&](const tbb::blocked_range<std::uint32_t>& r) {
                      for (std::uint32_t c = r.begin(); c < r.end(); ++c)
                        if (cells.start[c + 1] > cells.start[c])
                          CellPatches(points, triangles, cells, c, patch, scratch.local()).run();
                    });
  for (auto& p : patch)
    if (p == kRefused) p = kNoPatch;
  return patch;
}

}  // namespace shapekit::cgal_detail
