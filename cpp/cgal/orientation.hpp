#pragma once
// Exact orientation predicates on double coordinates for the self-intersection tests: a double
// evaluation with Shewchuk's first-stage error bound decides nearly every case, CGAL's exact
// predicates (Epick: filtered, then Mpzf) the rest, and points in one axis plane or on one
// axis-parallel line are decided without arithmetic.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>

namespace shapekit::cgal_detail {

using SiKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SiPoint = SiKernel::Point_3;

// The sign of CGAL::orientation(p, q, r, s) where a double evaluation decides it, else 0:
// undecided, not coplanar. The determinant of the differences is trusted beyond 8e-16 times its
// permanent (Shewchuk's first-stage bound for orient3d is 7.8e-16; the margin covers the
// absolute error of products that underflow, as the permanent is kept above 1e-250 and below
// overflow; anything else is left undecided). About a tenth of the cost of a filter failure in CGAL's predicate (an
// interval evaluation, then exact Mpzf arithmetic), which nearly coplanar neighbours (the two
// triangles of a planar quad beside a third) cause on every mesh of planar quads.
[[gnu::always_inline]] inline int certain_orientation(const SiPoint& p, const SiPoint& q, const SiPoint& r,
                                                      const SiPoint& s) {
  const double ax = q.x() - p.x(), ay = q.y() - p.y(), az = q.z() - p.z();
  const double bx = r.x() - p.x(), by = r.y() - p.y(), bz = r.z() - p.z();
  const double cx = s.x() - p.x(), cy = s.y() - p.y(), cz = s.z() - p.z();
  const double m1 = by * cz, m2 = bz * cy, m3 = bz * cx, m4 = bx * cz, m5 = bx * cy, m6 = by * cx;
  const double det = ax * (m1 - m2) + ay * (m3 - m4) + az * (m5 - m6);
  const double permanent = std::fabs(ax) * (std::fabs(m1) + std::fabs(m2)) +
                           std::fabs(ay) * (std::fabs(m3) + std::fabs(m4)) +
                           std::fabs(az) * (std::fabs(m5) + std::fabs(m6));
  constexpr double kBound = 8e-16;
  if (!(permanent > 1e-250 && permanent < 1e250)) return 0;  // also NaN
  if (det > kBound * permanent) return 1;
  if (-det > kBound * permanent) return -1;
  return 0;
}

// The axis k (0, 1, 2) on which all of `points` have the same coordinate, or -1: then they lie
// exactly in the plane x_k = const (the faces of boxes and other axis-aligned flat regions), where
// CGAL's 3D predicates meet exact zeros on every pair and decide them in interval and Mpzf
// arithmetic.
inline int common_axis(std::initializer_list<const SiPoint*> points) {
  for (int k = 0; k < 3; ++k) {
    const double x = (*points.begin())->cartesian(k);
    if (std::all_of(points.begin(), points.end(), [&](const SiPoint* p) { return p->cartesian(k) == x; })) return k;
  }
  return -1;
}

// The orientation of (p, q, r) projected along axis k (the other two coordinates in cyclic
// order), exact: three points on one line parallel to an axis are collinear without
// arithmetic, a double evaluation decides beyond 4e-16 times its permanent (Shewchuk's orient2d
// bound is 3.3e-16; the margin as in certain_orientation), and CGAL's exact 2D predicate the rest.
[[gnu::always_inline]] inline int projected_orientation(const SiPoint& p, const SiPoint& q, const SiPoint& r, int k) {
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  if ((p[i] == q[i] && q[i] == r[i]) || (p[j] == q[j] && q[j] == r[j])) return 0;
  const double left = (q[i] - p[i]) * (r[j] - p[j]), right = (q[j] - p[j]) * (r[i] - p[i]);
  const double det = left - right, permanent = std::fabs(left) + std::fabs(right);
  if (permanent > 1e-250 && permanent < 1e250) {
    if (det > 4e-16 * permanent) return 1;
    if (-det > 4e-16 * permanent) return -1;
  }
  using P2 = SiKernel::Point_2;
  return static_cast<int>(CGAL::orientation(P2(p[i], p[j]), P2(q[i], q[j]), P2(r[i], r[j])));
}

// Whether a, b and c lie on one line (CGAL::collinear's answer): every projection along an axis
// is collinear. Exact; box faces decide without arithmetic where CGAL's filter meets exact zeros.
inline bool collinear_points(const SiPoint& a, const SiPoint& b, const SiPoint& c) {
  for (int k = 0; k < 3; ++k)
    if (projected_orientation(a, b, c, k) != 0) return false;
  return true;
}

}  // namespace shapekit::cgal_detail
