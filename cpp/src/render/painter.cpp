// Painter's algorithm by depth sorting (Newell, Newell and Sancha), in screen space: after
// the perspective divide depth z_ndc is affine on every triangle, so planes stay planes and
// the view is a parallel projection along z (smaller z is nearer).
#include <algorithm>
#include <cmath>
#include <list>

#include "render/polygon_pieces.hpp"
#include "render/screen_setup.hpp"
#include "shapekit/visible_surface.hpp"

namespace shapekit::render {

using namespace detail;

namespace {

constexpr double kDepthEps = 1e-9;  // NDC depth: "on the plane" within this
constexpr double kAreaEps = 1e-7;   // pixels: projections touching along an edge do not overlap

struct Poly {
  std::uint32_t source;
  std::vector<double> w;  // barycentric weights of the source triangle's corners, 3 per corner
  std::vector<double> p;  // screen x, y, z per corner
  double xmin, xmax, ymin, ymax, zmin, zmax;
  bool moved = false;     // already moved in front once: meeting it again means a cycle
  bool unsorted = false;  // not in the sorted tail of the list (moved, or a split piece)
};

struct Plane {  // z = a x + b y + c
  double a, b, c;
  // Positive when (x, y, z) lies in front of (nearer than) the plane.
  double in_front(const double* q) const { return a * q[0] + b * q[1] + c - q[2]; }
};

class DepthSort {
 public:
  DepthSort(const ScreenTriangles& tris) : tris_(tris) {}

  Poly make(std::uint32_t source, std::vector<double> w) const {
    Poly P;
    P.source = source;
    P.w = std::move(w);
    const double* c = &tris_.corners[12 * std::size_t(source)];
    const std::size_t n = P.w.size() / 3;
    P.p.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d)
        P.p[3 * i + d] = P.w[3 * i] * c[d] + P.w[3 * i + 1] * c[4 + d] + P.w[3 * i + 2] * c[8 + d];
    P.xmin = P.ymin = P.zmin = INFINITY;
    P.xmax = P.ymax = P.zmax = -INFINITY;
    for (std::size_t i = 0; i < n; ++i) {
      P.xmin = std::min(P.xmin, P.p[3 * i]), P.xmax = std::max(P.xmax, P.p[3 * i]);
      P.ymin = std::min(P.ymin, P.p[3 * i + 1]), P.ymax = std::max(P.ymax, P.p[3 * i + 1]);
      P.zmin = std::min(P.zmin, P.p[3 * i + 2]), P.zmax = std::max(P.zmax, P.p[3 * i + 2]);
    }
    return P;
  }

  Plane plane(const Poly& P) const {
    const double* c = &tris_.corners[12 * std::size_t(P.source)];
    const double ux = c[4] - c[0], uy = c[5] - c[1], uz = c[6] - c[2];
    const double vx = c[8] - c[0], vy = c[9] - c[1], vz = c[10] - c[2];
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    Plane pl;
    pl.a = -nx / nz;
    pl.b = -ny / nz;
    pl.c = c[2] - pl.a * c[0] - pl.b * c[1];
    return pl;
  }

  // Every corner of A satisfies sign * plane.in_front >= -eps.
  static bool all_on_side(const Poly& A, const Plane& pl, double sign) {
    for (std::size_t i = 0; i < A.p.size(); i += 3)
      if (sign * pl.in_front(&A.p[i]) < -kDepthEps) return false;
    return true;
  }

  // Test 5: a separating axis among the edges of A and B (both convex).
  static bool projections_disjoint(const Poly& A, const Poly& B) { return separated_by(A, B) || separated_by(B, A); }

  static bool separated_by(const Poly& A, const Poly& B) {
    const std::size_t n = A.p.size() / 3, m = B.p.size() / 3;
    double area = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = (i + 1) % n;
      area += A.p[3 * i] * A.p[3 * j + 1] - A.p[3 * j] * A.p[3 * i + 1];
    }
    const double orient = area > 0 ? 1.0 : -1.0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = (i + 1) % n;
      const double ex = A.p[3 * j] - A.p[3 * i], ey = A.p[3 * j + 1] - A.p[3 * i + 1];
      const double len = std::hypot(ex, ey);
      if (len == 0) continue;
      bool all_out = true;
      for (std::size_t k = 0; k < m && all_out; ++k) {
        const double inside = orient * (ex * (B.p[3 * k + 1] - A.p[3 * i + 1]) - ey * (B.p[3 * k] - A.p[3 * i])) / len;
        all_out = inside <= kAreaEps;
      }
      if (all_out) return true;
    }
    return false;
  }

  // The five tests: may P be painted before Q (Q does not lie behind P anywhere)?
  bool p_before_q(const Poly& P, const Poly& Q) const {
    if (P.xmax <= Q.xmin || Q.xmax <= P.xmin) return true;  // 1. x extents disjoint
    if (P.ymax <= Q.ymin || Q.ymax <= P.ymin) return true;  // 2. y extents disjoint
    if (all_on_side(P, plane(Q), -1.0)) return true;        // 3. P behind Q's plane
    if (all_on_side(Q, plane(P), +1.0)) return true;        // 4. Q in front of P's plane
    return projections_disjoint(P, Q);                      // 5. projections disjoint
  }
  // Tests 3 and 4 with the roles swapped (whether Q may go first).
  bool q_before_p(const Poly& P, const Poly& Q) const {
    return all_on_side(Q, plane(P), -1.0) || all_on_side(P, plane(Q), +1.0);
  }

  // Pieces of A on both sides of B's plane, or false if the plane does not cross A.
  bool split(const Poly& A, const Poly& B, std::vector<Poly>& out) const {
    const Plane pl = plane(B);
    std::vector<double> d(A.p.size() / 3);
    bool pos = false, neg = false;
    for (std::size_t i = 0; i < d.size(); ++i) {
      d[i] = pl.in_front(&A.p[3 * i]);
      pos |= d[i] > kDepthEps;
      neg |= d[i] < -kDepthEps;
    }
    if (!(pos && neg)) return false;
    std::vector<double> front, back;
    split_by_plane(A.w, d, kDepthEps, front, back);
    if (front.empty() || back.empty()) return false;
    out.push_back(make(A.source, std::move(back)));
    out.push_back(make(A.source, std::move(front)));
    return true;
  }

 private:
  const ScreenTriangles& tris_;
};

}  // namespace

RasterResult painter(const ScreenTriangles& tris, const RasterOptions& options, PainterStats* stats_out) {
  const ScreenSetup screen(tris, options);  // classification only: culling, degeneracy, off screen
  PainterStats stats;

  const DepthSort sorter(tris);
  std::vector<Poly> polys;
  for (std::size_t t = 0; t < tris.size(); ++t)
    if (screen.keep[t] == kKept) polys.push_back(sorter.make(std::uint32_t(t), {1, 0, 0, 0, 1, 0, 0, 0, 1}));
  // Farthest first (largest z_max); on equal z_max later input first, so that it is painted
  // over by the earlier one as the z-buffer's tie rule keeps the earlier triangle.
  std::vector<std::size_t> order(polys.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return polys[a].zmax > polys[b].zmax || (polys[a].zmax == polys[b].zmax && a > b);
  });
  std::list<Poly> list;
  for (std::size_t i : order) list.push_back(std::move(polys[i]));
  polys.clear();

  const std::int64_t budget = 16 * std::int64_t(list.size()) + 1024;  // splits and moves: guards termination
  std::vector<Poly> painted, pieces;
  while (!list.empty()) {
    Poly& P = list.front();
    bool paint = true;
    for (auto it = std::next(list.begin()); it != list.end(); ++it) {
      Poly& Q = *it;
      if (Q.zmax <= P.zmin) {
        if (!Q.unsorted) break;  // the sorted tail: nothing further overlaps P in depth
        continue;
      }
      ++stats.tested_pairs;
      if (sorter.p_before_q(P, Q)) continue;
      const bool over_budget = stats.splits + stats.reordered > budget;
      if (!over_budget && sorter.q_before_p(P, Q) && !Q.moved) {
        Q.moved = Q.unsorted = true;  // Q goes first: move it to the front and start over
        list.splice(list.begin(), list, it);
        ++stats.reordered;
        paint = false;
        break;
      }
      // Cyclic overlap (Q was moved before) or interpenetration: split one by the other's plane.
      pieces.clear();
      if (!over_budget && sorter.split(Q, P, pieces)) {
        list.erase(it);
      } else if (!over_budget && sorter.split(P, Q, pieces)) {
        list.pop_front();
      } else {
        ++stats.unresolved;  // coplanar or over budget: keep the order as it is
        continue;
      }
      ++stats.splits;
      for (Poly& piece : pieces) {
        piece.unsorted = true;
        list.push_front(std::move(piece));
      }
      paint = false;
      break;
    }
    if (paint) {
      painted.push_back(std::move(list.front()));
      list.pop_front();
    }
  }
  stats.painted = std::int64_t(painted.size());

  // Paint far to near: every piece fan-triangulated, corners and perspective-correct
  // attributes from its weights, drawn in order without a depth test.
  ScreenTriangles paint;
  const std::size_t k = tris.n_attributes;
  paint.n_attributes = k;
  for (const Poly& P : painted) {
    const double* c = &tris.corners[12 * std::size_t(P.source)];
    const float* a = &tris.attributes[std::size_t(P.source) * 3 * k];
    const std::size_t n = P.w.size() / 3;
    auto emit = [&](std::size_t i) {
      const double* w = &P.w[3 * i];
      const double q = w[0] * c[3] + w[1] * c[7] + w[2] * c[11];
      for (int d = 0; d < 3; ++d) paint.corners.push_back(P.p[3 * i + d]);
      paint.corners.push_back(q);
      for (std::size_t j = 0; j < k; ++j)
        paint.attributes.push_back(
            float((w[0] * c[3] * a[j] + w[1] * c[7] * a[k + j] + w[2] * c[11] * a[2 * k + j]) / q));
    };
    for (std::size_t i = 1; i + 1 < n; ++i) {
      emit(0), emit(i), emit(i + 1);
      paint.face_id.push_back(tris.face_id[P.source]);
    }
  }
  RasterOptions paint_options = options;
  paint_options.depth_test = false;
  paint_options.cull_backfaces = false;  // culled above, on the unsplit triangles
  RasterResult result = rasterize_screen(paint, paint_options);
  result.stats.culled = screen.stats.culled;
  result.stats.degenerate = screen.stats.degenerate;
  if (stats_out) *stats_out = stats;
  return result;
}

}  // namespace shapekit::render
