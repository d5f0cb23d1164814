#pragma once
// The exact self-intersection test of this area's checks: the pairs of triangles of one mesh
// that meet other than in the vertices or the edge they share, as CGAL PMP's
// self_intersections decides them, in about half its time: candidates come from a grid of
// the triangles' boxes instead of CGAL's box intersection, and most candidates are neighbours
// (every triangle's box meets those of the triangles around its corners), which one or two
// orientation tests (exact, filtered predicates) clear before any segment or triangle test. Optionally only the
// pairs with at least one `active` triangle are tested (faces a rounding or a cleaning moved:
// two triangles that stayed where they were in an embedded surface cannot meet).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/intersections.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <mutex>
#include <utility>
#include <vector>

#include "injective_patches.hpp"
#include "orientation.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/types.hpp"

namespace shapekit::cgal_detail {

// Whether the closed angular sectors at w of the triangles (w, a, b) and (w, c, d), both in
// the plane x_k = const and not degenerate, share more than w: then, near w, the triangles
// overlap, else they meet only at w (each lies in its sector). Two such convex sectors share
// more than their apex exactly when a boundary ray of one lies in the other.
inline bool corner_sectors_overlap(const SiPoint& w, const SiPoint& a, const SiPoint& b, const SiPoint& c,
                                   const SiPoint& d, int k) {
  auto in_sector = [&](const SiPoint& x, const SiPoint& y, int turn, const SiPoint& z) {
    return projected_orientation(w, x, z, k) * turn >= 0 && projected_orientation(w, z, y, k) * turn >= 0;
  };
  const int t = projected_orientation(w, a, b, k), u = projected_orientation(w, c, d, k);
  return in_sector(a, b, t, c) || in_sector(a, b, t, d) || in_sector(c, d, u, a) || in_sector(c, d, u, b);
}

// Whether the closed triangles p and q, both in the plane x_k = const and not degenerate,
// meet: unless the line of an edge of one has the other strictly on its far side (two
// disjoint convex polygons are always separated so), they do.
inline bool flat_triangles_meet(const std::array<const SiPoint*, 3>& p, const std::array<const SiPoint*, 3>& q, int k) {
  auto separates = [&](const std::array<const SiPoint*, 3>& x, const std::array<const SiPoint*, 3>& y) {
    for (int e = 0; e < 3; ++e) {
      const SiPoint &s = *x[e], &t = *x[(e + 1) % 3];
      const int inside = projected_orientation(s, t, *x[(e + 2) % 3], k);
      if (std::all_of(y.begin(), y.end(),
                      [&](const SiPoint* v) { return projected_orientation(s, t, *v, k) == -inside; }))
        return true;
    }
    return false;
  };
  return !separates(p, q) && !separates(q, p);
}

// Whether triangles t = (t[0], t[1], t[2]) and u over `points` meet other than in the corners
// or the edge they share (indices compared: a shared corner is the same vertex). Neither is
// degenerate (the caller reports those itself). Pairs in one axis plane are decided in that
// plane; of the others, the common cases (neighbours that only touch, triangles strictly on one
// side of the other's plane) by certain_orientation, and what it leaves undecided by CGAL's
// exact predicates.
inline bool triangles_meet(const SiPoint* points, const std::array<Index, 3>& t, const std::array<Index, 3>& u) {
  int shared = 0, ti[3] = {0, 0, 0}, ui[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (t[i] == u[j]) ti[shared] = i, ui[shared] = j, ++shared;
  auto P = [&](Index v) -> const SiPoint& { return points[static_cast<std::size_t>(v)]; };
  if (shared >= 3) return true;  // the same triangle twice: they overlap
  if (shared == 2) {
    // Edge (a, b) shared, p and q the other corners: they meet beyond the edge only folded
    // onto each other (coplanar, p and q on one side of the edge).
    const SiPoint &a = P(t[ti[0]]), &b = P(t[ti[1]]), &p = P(t[3 - ti[0] - ti[1]]), &q = P(u[3 - ui[0] - ui[1]]);
    if (const int k = common_axis({&a, &b, &p, &q}); k >= 0)
      return projected_orientation(a, b, p, k) == projected_orientation(a, b, q, k);  // folded: p, q on one side
    if (certain_orientation(a, b, p, q) != 0) return false;  // not coplanar: they cannot be folded
    // First a plane through the edge about square to t (any plane through a and b will do, so
    // rounding its third point costs no exactness): p strictly on one side, q on the other,
    // and they cannot be folded. This decides the common case of neighbours in one plane
    // (flat regions, the quads of a grid) on the fast filter instead of an exact zero.
    const SiPoint square_to_t = a + CGAL::cross_product(b - a, p - a);
    const CGAL::Orientation side_p = CGAL::orientation(a, b, square_to_t, p);
    if (side_p != CGAL::COPLANAR && CGAL::orientation(a, b, square_to_t, q) == -side_p) return false;
    return CGAL::orientation(a, b, p, q) == CGAL::COPLANAR && CGAL::coplanar_orientation(a, b, p, q) == CGAL::POSITIVE;
  }
  if (shared == 1) {
    // Corner w shared: if the other two corners of one triangle lie strictly on one side of
    // the other's plane, the triangle touches that plane (and so the other) only at w.
    const int i = ti[0], j = ui[0];
    const SiPoint &w = P(t[i]), &a = P(t[(i + 1) % 3]), &b = P(t[(i + 2) % 3]);
    const SiPoint &c = P(u[(j + 1) % 3]), &d = P(u[(j + 2) % 3]);
    if (const int k = common_axis({&w, &a, &b, &c, &d}); k >= 0) return corner_sectors_overlap(w, a, b, c, d, k);
    const int fa = certain_orientation(w, c, d, a);
    if (fa != 0 && fa == certain_orientation(w, c, d, b)) return false;
    const int fc = certain_orientation(w, a, b, c);
    if (fc != 0 && fc == certain_orientation(w, a, b, d)) return false;
    const CGAL::Orientation oa = CGAL::orientation(w, c, d, a), ob = CGAL::orientation(w, c, d, b);
    if (oa != CGAL::COPLANAR && oa == ob) return false;
    const CGAL::Orientation oc = CGAL::orientation(w, a, b, c), od = CGAL::orientation(w, a, b, d);
    if (oc != CGAL::COPLANAR && oc == od) return false;
    // As CGAL PMP decides it: the edge opposite w of either triangle meets the other.
    const SiKernel::Triangle_3 tt(w, a, b), tu(w, c, d);
    return CGAL::do_intersect(tt, SiKernel::Segment_3(c, d)) || CGAL::do_intersect(tu, SiKernel::Segment_3(a, b));
  }
  const SiPoint &p0 = P(t[0]), &p1 = P(t[1]), &p2 = P(t[2]), &q0 = P(u[0]), &q1 = P(u[1]), &q2 = P(u[2]);
  if (const int k = common_axis({&p0, &p1, &p2, &q0, &q1, &q2}); k >= 0)
    return flat_triangles_meet({&p0, &p1, &p2}, {&q0, &q1, &q2}, k);
  const int f0 = certain_orientation(p0, p1, p2, q0);
  if (f0 != 0 && f0 == certain_orientation(p0, p1, p2, q1) && f0 == certain_orientation(p0, p1, p2, q2)) return false;
  const int g0 = certain_orientation(q0, q1, q2, p0);
  if (g0 != 0 && g0 == certain_orientation(q0, q1, q2, p1) && g0 == certain_orientation(q0, q1, q2, p2)) return false;
  const CGAL::Orientation o0 = CGAL::orientation(p0, p1, p2, q0);
  if (o0 != CGAL::COPLANAR && o0 == CGAL::orientation(p0, p1, p2, q1) && o0 == CGAL::orientation(p0, p1, p2, q2))
    return false;
  return CGAL::do_intersect(SiKernel::Triangle_3(p0, p1, p2), SiKernel::Triangle_3(q0, q1, q2));
}

// Sorts (cell key, box) entries by key, the key packing cell indices (x, y, z) as
// overlapping_boxes does: by counting when the grid (indices below `dims`) has no more cells
// than about twice the entries (O(entries + cells)), else by comparison. Entries of one cell
// keep no particular order.
inline void sort_by_cell(std::vector<std::pair<std::uint64_t, std::uint32_t>>& entries,
                         const std::array<std::uint64_t, 3>& dims) {
  constexpr std::uint64_t kMask = (1u << 21) - 1;
  if (dims[0] * dims[1] * dims[2] > 2 * entries.size() + 1024) {
    std::sort(entries.begin(), entries.end());
    return;
  }
  auto dense = [&](std::uint64_t key) {
    return ((key >> 42) * dims[1] + ((key >> 21) & kMask)) * dims[2] + (key & kMask);
  };
  std::vector<std::uint32_t> start(dims[0] * dims[1] * dims[2] + 1, 0);
  for (const auto& e : entries) ++start[dense(e.first) + 1];
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(entries.size());
  for (const auto& e : entries) sorted[start[dense(e.first)]++] = e;
  entries.swap(sorted);
}

// Calls report(i, j) once for every pair i < j of boxes (lo, hi: 3 doubles each) that overlap
// or touch, from several threads at once (report must be thread-safe; once it returns true the
// calls stop soon, not at once), from a uniform grid of cells about twice the median box's size: each box is
// listed in every cell it meets, and a pair is reported in the one cell that holds the lower
// corner of the two boxes' overlap (cell indices are monotone in the coordinates, so that
// cell is one both boxes meet). O(n log n) for n boxes of similar sizes.
// With `active` (a flag per box, or empty for all), only the pairs with an active box are
// reported, and the other boxes are listed only in the cells an active box meets. With
// `progress`, the sweep adds `units` to it in all, in proportion to the cells swept, and is an
// interruption point.
template <class Report>
void overlapping_boxes(const std::vector<std::array<double, 6>>& boxes, Report&& report,
                       const std::vector<char>& active = {}, ProgressCounter* progress = nullptr,
                       std::size_t units = 0) {
  const std::size_t n = boxes.size();
  if (n < 2) return;
  std::array<double, 3> lo, hi;
  for (int a = 0; a < 3; ++a) lo[a] = boxes[0][a], hi[a] = boxes[0][3 + a];
  std::vector<double> sizes(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& b = boxes[i];
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], b[a]), hi[a] = std::max(hi[a], b[3 + a]);
    sizes[i] = std::max({b[3] - b[0], b[4] - b[1], b[5] - b[2]});
  }
  std::nth_element(sizes.begin(), sizes.begin() + n / 2, sizes.end());
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  // At most 2^20 cells along an axis (the cell keys pack three indices in 63 bits).
  double cell = std::max(2 * sizes[n / 2], extent / double(1 << 20));
  if (!(cell > 0)) cell = 1;  // all boxes one point (or no extent): one cell
  auto index = [&](double x, int a) {
    const double c = std::floor((x - lo[a]) / cell);
    return static_cast<std::uint64_t>(std::min(std::max(c, 0.0), double((1 << 21) - 1)));
  };
  auto key = [](std::uint64_t i, std::uint64_t j, std::uint64_t k) { return (i << 42) | (j << 21) | k; };
  // Boxes that meet many cells (much larger than the median) go to a list tested against all.
  constexpr std::uint64_t kMaxCells = 64;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> entries;
  std::vector<std::uint32_t> large;
  std::vector<std::array<std::uint64_t, 6>> range(n);
  const bool all = active.empty();
  // Too many large boxes (sizes spread widely: half the triangles tiny) would make the test
  // against all quadratic: then the cells grow fourfold and the boxes are listed again.
  for (;;) {
    entries.clear(), entries.reserve(4 * n);
    large.clear();
    std::vector<std::uint64_t> active_cells;  // sorted: the cells an active box meets
    for (int pass = all ? 1 : 0; pass < 2; ++pass) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!all && (pass == 0) != (active[i] != 0)) continue;
        auto& r = range[i];
        for (int a = 0; a < 3; ++a) r[a] = index(boxes[i][a], a), r[3 + a] = index(boxes[i][3 + a], a);
        if ((r[3] - r[0] + 1) * (r[4] - r[1] + 1) * (r[5] - r[2] + 1) > kMaxCells) {
          large.push_back(std::uint32_t(i));
          continue;
        }
        for (std::uint64_t x = r[0]; x <= r[3]; ++x)
          for (std::uint64_t y = r[1]; y <= r[4]; ++y)
            for (std::uint64_t z = r[2]; z <= r[5]; ++z) {
              const std::uint64_t k = key(x, y, z);
              if (pass == 1 && !all && !std::binary_search(active_cells.begin(), active_cells.end(), k)) continue;
              entries.emplace_back(k, std::uint32_t(i));
            }
      }
      if (pass == 0) {
        for (const auto& e : entries) active_cells.push_back(e.first);
        std::sort(active_cells.begin(), active_cells.end());
        active_cells.erase(std::unique(active_cells.begin(), active_cells.end()), active_cells.end());
      }
    }
    if (large.size() <= std::max<std::size_t>(64, n / 64) || cell >= extent) break;
    cell *= 4;
  }
  sort_by_cell(entries, {index(hi[0], 0) + 1, index(hi[1], 1) + 1, index(hi[2], 2) + 1});
  auto overlap = [&](std::size_t i, std::size_t j) {
    const auto &a = boxes[i], &b = boxes[j];
    return a[0] <= b[3] && b[0] <= a[3] && a[1] <= b[4] && b[1] <= a[4] && a[2] <= b[5] && b[2] <= a[5];
  };
  // Runs of one cell; the cells are independent, so their pairs are found in parallel (chunks
  // of cells, one task each: the sweeps and the caller's tests of two 20k-face spheres' pairs
  // take about 20 ms on one core).
  std::vector<std::size_t> runs;
  for (std::size_t s = 0; s < entries.size(); ++s)
    if (s == 0 || entries[s].first != entries[s - 1].first) runs.push_back(s);
  runs.push_back(entries.size());
  std::atomic<bool> stop{false};
  // A cell's boxes copied side by side with their lowest cell indices (the sweep reads them
  // in order instead of through two index arrays: it was a third of the test's time).
  struct CellBox {
    double lo[3], hi[3];
    std::uint32_t cell[3], box;
  };
  auto sweep = [&](std::size_t s, std::size_t e, std::vector<CellBox>& cell_boxes) {
    const std::uint64_t cx = entries[s].first >> 42, cy = (entries[s].first >> 21) & ((1u << 21) - 1),
                        cz = entries[s].first & ((1u << 21) - 1);
    cell_boxes.clear();
    for (std::size_t k = s; k < e; ++k) {
      const std::uint32_t i = entries[k].second;
      const auto& b = boxes[i];
      const auto& r = range[i];
      cell_boxes.push_back(
          {{b[0], b[1], b[2]}, {b[3], b[4], b[5]}, {std::uint32_t(r[0]), std::uint32_t(r[1]), std::uint32_t(r[2])}, i});
    }
    // Sweep along x within the cell: with its boxes in order of their lower x, box p meets
    // only those after it that start before its upper x (a crowded cell, as at a sphere's
    // pole, then costs about its overlapping pairs instead of all its pairs); those overlap
    // in x, so y and z decide.
    std::sort(cell_boxes.begin(), cell_boxes.end(),
              [](const CellBox& x, const CellBox& y) { return x.lo[0] < y.lo[0]; });
    const std::size_t m = cell_boxes.size();
    for (std::size_t p = 0; p < m; ++p) {
      const CellBox& a = cell_boxes[p];
      for (std::size_t q = p + 1; q < m && cell_boxes[q].lo[0] <= a.hi[0]; ++q) {
        const CellBox& b = cell_boxes[q];
        if (!all && !active[a.box] && !active[b.box]) continue;
        // Reported in the one cell that holds the lower corner of the overlap.
        if (std::max(a.cell[0], b.cell[0]) != cx || std::max(a.cell[1], b.cell[1]) != cy ||
            std::max(a.cell[2], b.cell[2]) != cz)
          continue;
        if (a.lo[1] <= b.hi[1] && b.lo[1] <= a.hi[1] && a.lo[2] <= b.hi[2] && b.lo[2] <= a.hi[2] &&
            report(std::min(a.box, b.box), std::max(a.box, b.box))) {
          stop.store(true, std::memory_order_relaxed);
          return;
        }
      }
    }
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, runs.size() - 1, 256),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      std::vector<CellBox> cell_boxes;
                      for (std::size_t k = r.begin(); k != r.end() && !stop.load(std::memory_order_relaxed); ++k)
                        sweep(runs[k], runs[k + 1], cell_boxes);
                      if (progress) {
                        // Chunk [b, e) of the R cells adds units * e / R - units * b / R: the
                        // chunks' shares sum to `units` exactly.
                        const std::size_t n_runs = runs.size() - 1;
                        progress->add(units * r.end() / n_runs - units * r.begin() / n_runs);
                        interruption_point();
                      }
                    });
  if (stop.load()) return;
  std::vector<char> is_large(large.empty() ? 0 : n, 0);
  for (std::uint32_t i : large) is_large[i] = 1;
  for (std::uint32_t i : large)
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && !(is_large[j] && j < i) && (all || active[i] || active[j]) && overlap(i, j) &&
          report(std::min<std::size_t>(i, j), std::max<std::size_t>(i, j)))
        return;
}

// Whether triangles f and g lie in one of `patch` (empty: none), where they cannot meet.
inline bool one_patch(const std::vector<std::uint32_t>& patch, Index f, Index g) {
  return !patch.empty() && patch[static_cast<std::size_t>(f)] != kNoPatch &&
         patch[static_cast<std::size_t>(f)] == patch[static_cast<std::size_t>(g)];
}

// Pairs (f, g), f < g, of triangles that meet other than in shared corners or a shared edge,
// sorted; a degenerate triangle (collinear corners) is reported as the pair (f, f), as CGAL
// PMP reports it. With `active` (one flag per triangle, or empty for all), only pairs with an
// active triangle are tested. With first_only, stops at the first pair found. With `progress`,
// adds about one unit per triangle to it (overlapping_boxes). Pairs in one of `patch`
// (injective_patches, or empty) are not tested. O(n log n) for n triangles plus the
// candidates' tests.
inline std::vector<std::pair<Index, Index>> intersecting_triangles(
    const SiPoint* points, const std::vector<std::array<Index, 3>>& triangles, const std::vector<char>& active = {},
    bool first_only = false, ProgressCounter* progress = nullptr, const std::vector<std::uint32_t>& patch = {}) {
  std::vector<std::pair<Index, Index>> found;
  std::vector<std::array<double, 6>> boxes;
  std::vector<Index> face_of;
  std::vector<char> box_active;
  boxes.reserve(triangles.size());
  face_of.reserve(triangles.size());
  auto P = [&](Index v) -> const SiPoint& { return points[static_cast<std::size_t>(v)]; };
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const auto& t = triangles[f];
    const SiPoint &a = P(t[0]), &b = P(t[1]), &c = P(t[2]);
    if (collinear_points(a, b, c)) {
      if (active.empty() || active[f]) found.emplace_back(Index(f), Index(f));
      if (first_only && !found.empty()) return found;
      continue;
    }
    boxes.push_back({std::min({a.x(), b.x(), c.x()}), std::min({a.y(), b.y(), c.y()}), std::min({a.z(), b.z(), c.z()}),
                     std::max({a.x(), b.x(), c.x()}), std::max({a.y(), b.y(), c.y()}),
                     std::max({a.z(), b.z(), c.z()})});
    face_of.push_back(Index(f));
    if (!active.empty()) box_active.push_back(active[f]);
  }
  std::mutex found_lock;  // taken only for a pair found: rare but for broken input
  overlapping_boxes(
      boxes,
      [&](std::size_t i, std::size_t j) {
        const Index f = face_of[i], g = face_of[j];
        if (one_patch(patch, f, g) ||
            !triangles_meet(points, triangles[static_cast<std::size_t>(f)], triangles[static_cast<std::size_t>(g)]))
          return false;
        const std::lock_guard<std::mutex> hold(found_lock);
        found.emplace_back(f, g);
        return first_only;
      },
      box_active, progress, triangles.size());
  std::sort(found.begin(), found.end());
  return found;
}

// The triangles' pairs that meet on two coordinate sets at once, in one sweep: every pair on
// `points` (returned first) and, on `second`, the pairs with a `second_active` triangle
// (returned second), as two calls of intersecting_triangles would find them (each box covers
// the triangle on both sets). A triangle degenerate on `points` is reported as (f, f) there and
// tested no further; one degenerate on `second` is reported there if active and tested there
// no further. Pairs in one of `patch` (injective_patches on `points`, or empty) are not tested
// on `points`. O(n log n) plus the candidates' tests.
inline std::pair<std::vector<std::pair<Index, Index>>, std::vector<std::pair<Index, Index>>>
intersecting_triangles_twice(const SiPoint* points, const SiPoint* second,
                             const std::vector<std::array<Index, 3>>& triangles, const std::vector<char>& second_active,
                             const std::vector<std::uint32_t>& patch = {}) {
  std::vector<std::pair<Index, Index>> found, found_second;
  std::vector<std::array<double, 6>> boxes;
  std::vector<Index> face_of;
  std::vector<char> testable;  // per box: its triangle is not degenerate on `second`
  boxes.reserve(triangles.size());
  face_of.reserve(triangles.size());
  testable.reserve(triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const auto& t = triangles[f];
    const SiPoint* sets[2] = {points, second};
    std::array<double, 6> box{};
    bool degenerate[2] = {false, false};
    for (int s = 0; s < 2; ++s) {
      const SiPoint &a = sets[s][t[0]], &b = sets[s][t[1]], &c = sets[s][t[2]];
      degenerate[s] = collinear_points(a, b, c);
      for (int k = 0; k < 3; ++k) {
        const double lo = std::min({a[k], b[k], c[k]}), hi = std::max({a[k], b[k], c[k]});
        box[k] = s ? std::min(box[k], lo) : lo;
        box[3 + k] = s ? std::max(box[3 + k], hi) : hi;
      }
    }
    if (degenerate[1] && second_active[f]) found_second.emplace_back(Index(f), Index(f));
    if (degenerate[0]) {
      found.emplace_back(Index(f), Index(f));
      continue;
    }
    boxes.push_back(box);
    face_of.push_back(Index(f));
    testable.push_back(!degenerate[1]);
  }
  std::mutex found_lock;  // taken only for a pair found: rare but for broken input
  overlapping_boxes(boxes, [&](std::size_t i, std::size_t j) {
    const Index f = face_of[i], g = face_of[j];
    const auto &t = triangles[static_cast<std::size_t>(f)], &u = triangles[static_cast<std::size_t>(g)];
    const bool meet = !one_patch(patch, f, g) && triangles_meet(points, t, u);
    const bool meet_second =
        testable[i] && testable[j] &&
        (second_active[static_cast<std::size_t>(f)] || second_active[static_cast<std::size_t>(g)]) &&
        triangles_meet(second, t, u);
    if (meet || meet_second) {
      const std::lock_guard<std::mutex> hold(found_lock);
      if (meet) found.emplace_back(f, g);
      if (meet_second) found_second.emplace_back(f, g);
    }
    return false;
  });
  std::sort(found.begin(), found.end());
  std::sort(found_second.begin(), found_second.end());
  return {std::move(found), std::move(found_second)};
}

// The vertices of a Surface_mesh at `positions` (indexed by vertex index; removed ones left at
// the origin) as the self-intersection tests take them.
template <class Point, class PositionMap>
std::vector<SiPoint> test_points(const CGAL::Surface_mesh<Point>& mesh, const PositionMap& positions) {
  std::vector<SiPoint> points(mesh.num_vertices());
  for (auto v : mesh.vertices()) {
    const auto& p = get(positions, v);
    points[static_cast<std::size_t>(v)] = SiPoint(p.x(), p.y(), p.z());
  }
  return points;
}

// The faces of a Surface_mesh (removed ones skipped) as vertex-index triangles, the face
// index of each and, if `active_faces` (a flag per face index) is not empty, its flag.
struct TestTriangles {
  std::vector<std::array<Index, 3>> triangles;
  std::vector<Index> face_index;
  std::vector<char> active;

  template <class Mesh>
  TestTriangles(const Mesh& mesh, const std::vector<char>& active_faces) {
    triangles.reserve(mesh.number_of_faces());
    face_index.reserve(mesh.number_of_faces());
    for (auto f : mesh.faces()) {
      std::array<Index, 3> t{};
      int k = 0;
      for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
        if (k < 3) t[k++] = static_cast<Index>(v);
      triangles.push_back(t);
      face_index.push_back(static_cast<Index>(f));
      if (!active_faces.empty()) active.push_back(active_faces[static_cast<std::size_t>(f)]);
    }
  }
  bool none_active() const { return std::find(active.begin(), active.end(), 1) == active.end(); }
  // injective_patches of the triangles at `points` (the mesh's vertices), the triangles across
  // their edges read from the mesh's half-edges; none for a small mesh, one with a polygon (its
  // first three corners are tested), or with `use` false.
  template <class Mesh>
  std::vector<std::uint32_t> patches(const Mesh& mesh, const std::vector<SiPoint>& points, bool use) const {
    constexpr std::size_t kPatchesFrom = 1024;
    if (!use || triangles.size() < kPatchesFrom || !CGAL::is_triangle_mesh(mesh)) return {};
    std::vector<Index> position(mesh.num_faces(), -1);
    for (std::size_t k = 0; k < face_index.size(); ++k) position[static_cast<std::size_t>(face_index[k])] = Index(k);
    std::vector<std::array<Index, 3>> across(triangles.size());
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, triangles.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
          for (std::size_t k = r.begin(); k < r.end(); ++k) {
            const auto h = mesh.halfedge(typename Mesh::Face_index(face_index[k]));
            for (auto g : {h, mesh.next(h), mesh.prev(h)}) {
              const auto e = static_cast<std::size_t>(
                  std::find(triangles[k].begin(), triangles[k].end(), Index(mesh.source(g))) - triangles[k].begin());
              const auto other = mesh.face(mesh.opposite(g));
              across[k][e] = other == Mesh::null_face() ? -1 : position[static_cast<std::size_t>(other)];
            }
          }
        });
    return injective_patches(points.data(), points.size(), triangles, std::move(across));
  }
  // Pairs of positions in `triangles` as pairs of face indices, sorted.
  std::vector<std::pair<Index, Index>> faces_of(std::vector<std::pair<Index, Index>> pairs) const {
    for (auto& [f, g] : pairs) f = face_index[static_cast<std::size_t>(f)], g = face_index[static_cast<std::size_t>(g)];
    std::sort(pairs.begin(), pairs.end());
    return pairs;
  }
};

// intersecting_triangles on the faces of a Surface_mesh (removed ones skipped) with the
// vertices at `positions`; pairs of face indices. `active_faces`, if not empty, holds one flag
// per face index. Without `use_patches`, every candidate pair is tested (the same pairs).
template <class Point, class PositionMap>
std::vector<std::pair<Index, Index>> mesh_self_intersections(
    const CGAL::Surface_mesh<Point>& mesh, const PositionMap& positions, const std::vector<char>& active_faces = {},
    bool first_only = false, ProgressCounter* progress = nullptr, bool use_patches = true) {
  const std::vector<SiPoint> points = test_points(mesh, positions);
  const TestTriangles faces(mesh, active_faces);
  if (!active_faces.empty() && faces.none_active()) return {};
  // (With few active triangles their pairs cost less than the patches.)
  const auto patch = faces.patches(mesh, points, use_patches && active_faces.empty());
  return faces.faces_of(
      intersecting_triangles(points.data(), faces.triangles, faces.active, first_only, progress, patch));
}

// intersecting_triangles_twice on the faces of a Surface_mesh: every pair at `positions`, and
// at `second` the pairs with an active face (`active_faces`: a flag per face index); pairs of
// face indices.
template <class Point, class PositionMap, class SecondMap>
std::pair<std::vector<std::pair<Index, Index>>, std::vector<std::pair<Index, Index>>> mesh_self_intersections_twice(
    const CGAL::Surface_mesh<Point>& mesh, const PositionMap& positions, const SecondMap& second,
    const std::vector<char>& active_faces) {
  const std::vector<SiPoint> points = test_points(mesh, positions), second_points = test_points(mesh, second);
  const TestTriangles faces(mesh, active_faces);
  auto [found, found_second] = intersecting_triangles_twice(points.data(), second_points.data(), faces.triangles,
                                                            faces.active, faces.patches(mesh, points, true));
  return {faces.faces_of(std::move(found)), faces.faces_of(std::move(found_second))};
}

}  // namespace shapekit::cgal_detail
