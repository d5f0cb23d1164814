// Analytic quadrics in a RayScene: the roots of A x^2 + B y^2 + C z^2 + D xy + E xz + F yz +
// G x + H y + I z + J = 0 along a ray, clipped to the quadric's box, as Embree user-geometry
// callbacks; and the closest point on a clipped quadric (critical points of the distance on the
// surface, on its crossings with the box's faces and edges).
#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "rays/polynomial.hpp"
#include "rays/scene.hpp"

namespace shapekit {

using namespace rays::detail;
using detail::Poly;
using detail::poly_mul;
using detail::real_roots;

namespace {

// ------------------------------------------------------------------ analytic quadrics

// Whether p lies in the quadric's box: p in world space, or in the scene's Embree frame
// (`embree`, where the ray callbacks work).
bool in_box(const Shape& s, const double* p, bool embree = false) {
  if (s.kind == Kind::Sphere) return true;
  double local[3];
  const double *lo = s.lo, *hi = s.hi;
  if (s.box_in_local_frame) {
    const double* m = embree ? s.embree_to_local : s.world_to_local;
    for (int r = 0; r < 3; ++r) local[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
    p = local;
  } else if (embree) {
    lo = s.elo;
    hi = s.ehi;
  }
  for (int k = 0; k < 3; ++k) {
    const double tol = 1e-9 * (1.0 + std::abs(hi[k] - lo[k]));
    if (p[k] < lo[k] - tol || p[k] > hi[k] + tol) return false;
  }
  return true;
}

// The gradient of the quadric with coefficients q (world: Shape::q, Embree frame: Shape::eq) at p.
void quadric_gradient(const double* q, const double* p, double* g) {
  g[0] = 2 * q[0] * p[0] + q[3] * p[1] + q[4] * p[2] + q[6];
  g[1] = 2 * q[1] * p[1] + q[3] * p[0] + q[5] * p[2] + q[7];
  g[2] = 2 * q[2] * p[2] + q[4] * p[0] + q[5] * p[1] + q[8];
}

// Roots of the quadric along o + t d, ascending; returns how many (0..2).
int quadric_roots(const double* q, const double* o, const double* d, double* roots) {
  const double a = q[0] * d[0] * d[0] + q[1] * d[1] * d[1] + q[2] * d[2] * d[2] + q[3] * d[0] * d[1] +
                   q[4] * d[0] * d[2] + q[5] * d[1] * d[2];
  const double b = 2 * (q[0] * o[0] * d[0] + q[1] * o[1] * d[1] + q[2] * o[2] * d[2]) +
                   q[3] * (o[0] * d[1] + o[1] * d[0]) + q[4] * (o[0] * d[2] + o[2] * d[0]) +
                   q[5] * (o[1] * d[2] + o[2] * d[1]) + q[6] * d[0] + q[7] * d[1] + q[8] * d[2];
  const double c = q[0] * o[0] * o[0] + q[1] * o[1] * o[1] + q[2] * o[2] * o[2] + q[3] * o[0] * o[1] +
                   q[4] * o[0] * o[2] + q[5] * o[1] * o[2] + q[6] * o[0] + q[7] * o[1] + q[8] * o[2] + q[9];
  const double scale = std::abs(b) + std::abs(c) + 1e-300;
  if (std::abs(a) <= 1e-14 * scale) {  // linear along this ray
    if (b == 0) return 0;
    roots[0] = -c / b;
    return 1;
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return 0;
  const double sq = std::sqrt(disc);
  const double qq = -0.5 * (b + (b >= 0 ? sq : -sq));
  double t0 = qq / a, t1 = qq != 0 ? c / qq : t0;
  if (t0 > t1) std::swap(t0, t1);
  roots[0] = t0;
  roots[1] = t1;
  return 2;
}

// The accepted roots of ray i of a packet of N (in the Embree frame), in [tnear, tfar], inside
// the box.
int quadric_candidates(const Shape& s, RTCRayN* ray, unsigned N, unsigned i, double* out) {
  const double o[3] = {RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)};
  const double d[3] = {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)};
  const double tnear = RTCRayN_tnear(ray, N, i), tfar = RTCRayN_tfar(ray, N, i);
  double roots[2];
  const int n = quadric_roots(s.eq, o, d, roots);
  int m = 0;
  for (int k = 0; k < n; ++k) {
    const double t = roots[k];
    if (!(t >= tnear && t <= tfar)) continue;  // t < tnear (behind the origin) is no hit
    const double p[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
    if (in_box(s, p, true)) out[m++] = t;
  }
  return m;
}

// Cyclic Jacobi rotations on a symmetric n x n matrix (n <= 3): a's diagonal ends as the
// eigenvalues, v's columns as the eigenvectors. Quadratically convergent: a few sweeps.
void jacobi_eigen(int n, double a[3][3], double v[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v[i][j] = i == j;
  for (int sweep = 0; sweep < 30; ++sweep) {
    double off = 0, total = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) (i == j ? total : off) += a[i][j] * a[i][j];
    if (off <= 1e-32 * (total + off) || off < 1e-300) return;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) {
        if (a[p][q] == 0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = std::abs(theta) > 1e150
                             ? 0.5 / theta
                             : (theta >= 0 ? 1 : -1) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < n; ++k) {
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < n; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < n; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
}

// Points of the quadric z^T A z + b^T z + c = 0 (n <= 3 dimensions, A symmetric) that include
// every critical point of the distance to the origin, passed to emit(z). Lagrange: z = -lambda
// (I + 2 lambda A)^-1 b; in A's eigenbasis (alpha_i, beta = Q^T b) the constraint is
// g(lambda) = c - sum_i beta_i^2 lambda (1 + alpha_i lambda) / (1 + 2 alpha_i lambda)^2 = 0, a
// rational function with poles at -1 / (2 alpha_i); its numerator polynomial (degree <= 6) is
// solved on the whole real line. Where a pole's weight beta_i^2 vanishes (the origin on a
// symmetry plane) the critical points sit at the pole with a free coordinate: those circles
// (or point pairs) are emitted directly, sampled. A singular A (cylinders, planes,
// paraboloids) just drops its poles; a cone's apex (the centre, on the surface) is emitted too.
template <class Emit>
void quadric_critical_points(int n, const double A[3][3], const double* b, double c, Emit&& emit) {
  double a[3][3], Q[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a[i][j] = i < n && j < n ? A[i][j] : 0;
  jacobi_eigen(n, a, Q);
  double alpha[3] = {0, 0, 0}, beta[3] = {0, 0, 0};
  double s = 0, b2 = 0;
  for (int i = 0; i < n; ++i) {
    alpha[i] = a[i][i];
    s = std::max(s, std::abs(alpha[i]));
    for (int k = 0; k < n; ++k) beta[i] += Q[k][i] * b[k];
    b2 += beta[i] * beta[i];
  }
  // Back to the caller's frame, polished onto the surface by Newton steps along the gradient.
  auto finish = [&](const double* y) {
    double z[3] = {0, 0, 0};
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < n; ++i) z[k] += Q[k][i] * y[i];
    double f = 0, size = 0;
    for (int it = 0; it < 8; ++it) {
      double g[3];
      f = c;
      size = std::abs(c);
      for (int k = 0; k < n; ++k) {
        g[k] = b[k];
        for (int j = 0; j < n; ++j) g[k] += 2 * A[k][j] * z[j];
        f += b[k] * z[k];
        size += std::abs(b[k] * z[k]);
        for (int j = 0; j < n; ++j) {
          f += A[k][j] * z[k] * z[j];
          size += std::abs(A[k][j] * z[k] * z[j]);
        }
      }
      double gg = 0;
      for (int k = 0; k < n; ++k) gg += g[k] * g[k];
      if (std::abs(f) <= 1e-15 * size || !(gg > 0)) break;
      for (int k = 0; k < n; ++k) z[k] -= f * g[k] / gg;
    }
    // Off the surface after polishing (a degenerate conic, e.g. a tangent face's single point,
    // approached too slowly): not a point of the surface, dropped.
    if (!(std::abs(f) <= 1e-10 * size)) return;
    if (std::isfinite(z[0]) && std::isfinite(z[1]) && std::isfinite(z[2])) emit(z);
  };
  if (s == 0) {  // a plane (or nothing, or everything)
    if (b2 > 0) {
      double y[3];
      for (int i = 0; i < n; ++i) y[i] = -c * beta[i] / b2;
      finish(y);
    } else if (c == 0) {
      const double y[3] = {0, 0, 0};
      finish(y);
    }
    return;
  }
  // Eigenvalue groups (equal within rounding: one pole each) and the null space.
  int group[3];
  int n_groups = 0;
  double galpha[3], gweight[3];
  double null_weight = 0;
  bool has_null = false;
  for (int i = 0; i < n; ++i) {
    if (std::abs(alpha[i]) <= 1e-13 * s) {
      alpha[i] = 0;
      group[i] = -1;
      has_null = true;
      null_weight += beta[i] * beta[i];
      continue;
    }
    group[i] = -1;
    for (int g = 0; g < n_groups; ++g)
      if (std::abs(alpha[i] - galpha[g]) <= 1e-10 * s) group[i] = g;
    if (group[i] < 0) {
      group[i] = n_groups;
      galpha[n_groups] = alpha[i];
      gweight[n_groups++] = 0;
    }
    gweight[group[i]] += beta[i] * beta[i];
  }
  for (int i = 0; i < n; ++i)
    if (group[i] >= 0) alpha[i] = galpha[group[i]];
  // In mu = s lambda: s g = s c - sum_g w_g mu (1 + a_g mu) / D_g^2 - w_0 mu, a_g = alpha_g / s,
  // D_g = 1 + 2 a_g mu; times prod D_g^2 over the weighted groups, a polynomial.
  Poly P;
  P.c[0] = s * c;
  Poly square[3];
  for (int g = 0; g < n_groups; ++g) {
    const double ag = galpha[g] / s;
    square[g].degree = 2;
    square[g].c[0] = 1;
    square[g].c[1] = 4 * ag;
    square[g].c[2] = 4 * ag * ag;
  }
  for (int g = 0; g < n_groups; ++g)
    if (gweight[g] > 0) P = poly_mul(P, square[g]);
  for (int k = -1; k < n_groups; ++k) {
    const double w = k < 0 ? null_weight : gweight[k];
    if (!(w > 0)) continue;
    Poly term;
    term.degree = k < 0 ? 1 : 2;
    term.c[1] = -w;
    if (k >= 0) term.c[2] = -w * galpha[k] / s;
    for (int g = 0; g < n_groups; ++g)
      if (g != k && gweight[g] > 0) term = poly_mul(term, square[g]);
    P.degree = std::max(P.degree, term.degree);
    for (int j = 0; j <= term.degree; ++j) P.c[j] += term.c[j];
  }
  double pmax = 0;
  for (int k = 0; k <= P.degree; ++k) pmax = std::max(pmax, std::abs(P.c[k]));
  if (pmax == 0) {  // the origin lies on the surface where every weight vanishes
    const double y[3] = {0, 0, 0};
    finish(y);
  } else {
    for (int k = 0; k <= P.degree; ++k) P.c[k] /= pmax;
    // The leading coefficient is s f(centre) prod 4 a_g^2: with the centre on the surface (a
    // cone's apex, emitted below) it vanishes up to rounding, a root at infinity; dropping it
    // keeps the other roots well conditioned.
    if (null_weight == 0) {
      double fc = c, size = std::abs(c);
      for (int g = 0; g < n_groups; ++g) {
        fc -= gweight[g] / (4 * galpha[g]);
        size += std::abs(gweight[g] / (4 * galpha[g]));
      }
      if (std::abs(fc) <= 1e-12 * size && P.degree > 0) P.c[P.degree--] = 0;
    }
    // Fujiwara's bound on the roots' magnitude: 2 max_k |c_(d-k) / c_d|^(1/k).
    double bound = 0;
    for (int k = 1; k <= P.degree; ++k)
      bound = std::max(bound, std::pow(std::abs(P.c[P.degree - k] / P.c[P.degree]), 1.0 / k));
    bound = std::min(2 * bound * (1 + 1e-12) + 1e-300, 1e16);
    double mus[8];
    const int m = real_roots(P, -bound, bound, mus);
    for (int r = 0; r < m; ++r) {
      double mu = mus[r];
      // Polish on the rational g itself, better conditioned than the expanded polynomial.
      for (int it = 0; it < 2; ++it) {
        double gv = s * c - null_weight * mu, dg = -null_weight;
        for (int g = 0; g < n_groups; ++g) {
          const double ag = galpha[g] / s, D = 1 + 2 * ag * mu;
          gv -= gweight[g] * mu * (1 + ag * mu) / (D * D);
          dg -= gweight[g] / (D * D * D);
        }
        if (!(dg != 0) || !std::isfinite(gv / dg)) break;
        mu -= gv / dg;
      }
      double y[3] = {0, 0, 0};
      bool near_pole = false;
      for (int i = 0; i < n; ++i) {
        const double D = 1 + 2 * alpha[i] / s * mu;
        if (group[i] >= 0 && std::abs(D) < 1e-8) near_pole = true;
        y[i] = -(mu / s) * beta[i] / D;
      }
      if (!near_pole) finish(y);
    }
  }
  // At each pole: the coordinates outside the group follow from lambda, those inside lie on a
  // sphere (a point pair, a circle) of the group's subspace, sampled (nearest point first).
  for (int g = 0; g < n_groups; ++g) {
    const double lambda = -1 / (2 * galpha[g]);
    double y[3] = {0, 0, 0}, centre[3] = {0, 0, 0};
    double rest = c, centre_len2 = 0;
    int members[3], n_members = 0;
    bool ok = true;
    for (int i = 0; i < n; ++i) {
      if (group[i] == g) {
        members[n_members++] = i;
        centre[i] = -beta[i] / (2 * galpha[g]);
        centre_len2 += centre[i] * centre[i];
        continue;
      }
      const double D = 1 + 2 * alpha[i] * lambda;
      if (D == 0) ok = false;
      y[i] = -lambda * beta[i] / D;
      rest += alpha[i] * y[i] * y[i] + beta[i] * y[i];
    }
    const double r2 = (gweight[g] / (4 * galpha[g]) - rest) / galpha[g];
    if (!ok || !(r2 >= 0)) continue;
    const double r = std::sqrt(r2), clen = std::sqrt(centre_len2);
    double dirs[16][3];
    int n_dirs = 0;
    if (clen > 0) {
      for (int sign = -1; sign <= 1; sign += 2) {
        for (int k = 0; k < n_members; ++k) dirs[n_dirs][k] = sign * centre[members[k]] / clen;
        ++n_dirs;
      }
    }
    if (n_members == 1) {
      dirs[n_dirs++][0] = 1;
      dirs[n_dirs++][0] = -1;
    } else if (n_members == 2) {
      for (int k = 0; k < 8; ++k) {
        dirs[n_dirs][0] = std::cos(k * M_PI / 4);
        dirs[n_dirs++][1] = std::sin(k * M_PI / 4);
      }
    } else {
      for (int k = 0; k < 6; ++k) {
        for (int j = 0; j < 3; ++j) dirs[n_dirs][j] = j == k / 2 ? (k % 2 ? -1 : 1) : 0;
        ++n_dirs;
      }
      for (int k = 0; k < 8; ++k) {
        for (int j = 0; j < 3; ++j) dirs[n_dirs][j] = (k >> j & 1 ? -1 : 1) / std::sqrt(3.0);
        ++n_dirs;
      }
    }
    for (int d = 0; d < n_dirs; ++d) {
      for (int k = 0; k < n_members; ++k) y[members[k]] = centre[members[k]] + r * dirs[d][k];
      finish(y);
    }
  }
  // A singular point (a cone's apex) is no Lagrange point: the centre, when it is on the surface.
  if (!has_null || null_weight == 0) {
    double y[3] = {0, 0, 0}, fc = c, size = std::abs(c);
    for (int i = 0; i < n; ++i) {
      if (alpha[i] == 0) continue;
      y[i] = -beta[i] / (2 * alpha[i]);
      fc -= beta[i] * beta[i] / (4 * alpha[i]);
      size += std::abs(beta[i] * beta[i] / (4 * alpha[i]));
    }
    if (std::abs(fc) <= 1e-10 * size) finish(y);
  }
}

double quadric_value(const Shape& s, const double* p) {
  const double* q = s.q;
  return q[0] * p[0] * p[0] + q[1] * p[1] * p[1] + q[2] * p[2] * p[2] + q[3] * p[0] * p[1] + q[4] * p[0] * p[2] +
         q[5] * p[1] * p[2] + q[6] * p[0] + q[7] * p[1] + q[8] * p[2] + q[9];
}

}  // namespace

namespace rays::detail {

double refine_quadric_hit(const Shape& s, const double* o, const double* d, double estimate) {
  double roots[2];
  const int n = quadric_roots(s.eq, o, d, roots);
  double best = estimate, gap = 1e-4 * (1 + std::abs(estimate));  // float32 rounding is far below
  for (int k = 0; k < n; ++k)
    if (std::abs(roots[k] - estimate) < gap) gap = std::abs(roots[k] - estimate), best = roots[k];
  return best;
}

void quadric_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* s = static_cast<const Shape*>(args->geometryUserPtr);
  RTCBounds* b = args->bounds_o;
  // Padded outward so that float rounding never culls a hit on the box's faces.
  auto down = [](double x) { return static_cast<float>(x) - 1e-5f * (1 + std::abs(static_cast<float>(x))); };
  auto up = [](double x) { return static_cast<float>(x) + 1e-5f * (1 + std::abs(static_cast<float>(x))); };
  b->lower_x = down(s->ebounds_lo[0]);
  b->lower_y = down(s->ebounds_lo[1]);
  b->lower_z = down(s->ebounds_lo[2]);
  b->upper_x = up(s->ebounds_hi[0]);
  b->upper_y = up(s->ebounds_hi[1]);
  b->upper_z = up(s->ebounds_hi[2]);
}

void quadric_intersect(const RTCIntersectFunctionNArguments* args) {
  const auto* s = static_cast<const Shape*>(args->geometryUserPtr);
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  const unsigned N = args->N;
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] != -1) continue;
    double ts[2];
    const int m = quadric_candidates(*s, ray, N, i, ts);
    const double o[3] = {RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)};
    const double d[3] = {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)};
    for (int k = 0; k < m; ++k) {
      const double p[3] = {o[0] + ts[k] * d[0], o[1] + ts[k] * d[1], o[2] + ts[k] * d[2]};
      double g[3];
      quadric_gradient(s->eq, p, g);
      RTCHit h;
      h.Ng_x = static_cast<float>(g[0]);
      h.Ng_y = static_cast<float>(g[1]);
      h.Ng_z = static_cast<float>(g[2]);
      h.u = 0;
      h.v = 0;
      h.primID = args->primID;
      h.geomID = args->geomID;
      h.instID[0] = args->context->instID[0];
      if (N == 1) {
        // Let the context filter (all-hits collection) see the hit; it may reject it.
        int valid = -1;
        RTCFilterFunctionNArguments fargs;
        fargs.valid = &valid;
        fargs.geometryUserPtr = args->geometryUserPtr;
        fargs.context = args->context;
        fargs.ray = ray;
        fargs.hit = reinterpret_cast<RTCHitN*>(&h);
        fargs.N = 1;
        const float old_tfar = RTCRayN_tfar(ray, N, i);
        RTCRayN_tfar(ray, N, i) = static_cast<float>(ts[k]);
        rtcFilterIntersection(args, &fargs);
        if (valid == -1) {
          std::memcpy(hit, &h, sizeof(RTCHit));
          break;
        }
        RTCRayN_tfar(ray, N, i) = old_tfar;
      } else {
        RTCRayN_tfar(ray, N, i) = static_cast<float>(ts[k]);
        RTCHitN_Ng_x(hit, N, i) = h.Ng_x;
        RTCHitN_Ng_y(hit, N, i) = h.Ng_y;
        RTCHitN_Ng_z(hit, N, i) = h.Ng_z;
        RTCHitN_u(hit, N, i) = 0;
        RTCHitN_v(hit, N, i) = 0;
        RTCHitN_primID(hit, N, i) = h.primID;
        RTCHitN_geomID(hit, N, i) = h.geomID;
        RTCHitN_instID(hit, N, i, 0) = h.instID[0];
        break;
      }
    }
  }
}

void quadric_occluded(const RTCOccludedFunctionNArguments* args) {
  const auto* s = static_cast<const Shape*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    double ts[2];
    if (quadric_candidates(*s, args->ray, args->N, i, ts) > 0)
      RTCRayN_tfar(args->ray, args->N, i) = -std::numeric_limits<float>::infinity();
  }
}

// The closest point of the quadric clipped to its box, in world space (the world coefficients
// are exact, and distances are measured there even under a non-rigid placement). Candidates:
// the surface's critical points (3D), those of the conic in each box face plane (the same
// solver in 2D, in an orthonormal frame of the plane) and the surface's crossings of the 12
// box edges; those outside the box are dropped, the nearest wins. Faces farther than the best
// so far are skipped. Returns the squared distance (inf: the clipped surface is empty).
double closest_on_quadric(const Shape& s, const double* p, double bound_d2, double* out) {
  double best = kInf;
  auto consider = [&](const double* x) {
    const double d2 = (x[0] - p[0]) * (x[0] - p[0]) + (x[1] - p[1]) * (x[1] - p[1]) + (x[2] - p[2]) * (x[2] - p[2]);
    if (d2 < best && in_box(s, x)) {
      best = d2;
      std::copy(x, x + 3, out);
    }
  };
  const double* q = s.q;
  const double A[3][3] = {{q[0], q[3] / 2, q[4] / 2}, {q[3] / 2, q[1], q[5] / 2}, {q[4] / 2, q[5] / 2, q[2]}};
  double g[3];
  quadric_gradient(s.q, p, g);
  quadric_critical_points(3, A, g, quadric_value(s, p), [&](const double* z) {
    const double x[3] = {p[0] + z[0], p[1] + z[1], p[2] + z[2]};
    consider(x);
  });
  // The box's corners and edge vectors in world space.
  auto to_world = [&](const double* local, double* w, bool vector) {
    for (int r = 0; r < 3; ++r)
      w[r] = s.xf[4 * r] * local[0] + s.xf[4 * r + 1] * local[1] + s.xf[4 * r + 2] * local[2] +
             (vector ? 0 : s.xf[4 * r + 3]);
  };
  double edge[3][3];
  for (int a = 0; a < 3; ++a) {
    double local[3] = {0, 0, 0};
    local[a] = s.hi[a] - s.lo[a];
    to_world(local, edge[a], true);
  }
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      double local[3];
      std::copy(s.lo, s.lo + 3, local);
      local[axis] = side ? s.hi[axis] : s.lo[axis];
      double o[3];
      to_world(local, o, false);
      // Edges of this face along u (at v = lo, hi): each edge once over the six faces.
      for (int e = 0; e < 2; ++e) {
        double eo[3];
        for (int k = 0; k < 3; ++k) eo[k] = o[k] + (e ? edge[v][k] : 0);
        double roots[2];
        const int m = quadric_roots(s.q, eo, edge[u], roots);
        for (int r = 0; r < m; ++r)
          if (roots[r] >= -1e-9 && roots[r] <= 1 + 1e-9) {
            const double x[3] = {eo[0] + roots[r] * edge[u][0], eo[1] + roots[r] * edge[u][1],
                                 eo[2] + roots[r] * edge[u][2]};
            consider(x);
          }
      }
      // The face plane: an orthonormal frame e1, e2 from its edge vectors (degenerate box: skip).
      double e1[3], e2[3], nrm[3];
      const double l1 = std::sqrt(edge[u][0] * edge[u][0] + edge[u][1] * edge[u][1] + edge[u][2] * edge[u][2]);
      if (!(l1 > 0)) continue;
      for (int k = 0; k < 3; ++k) e1[k] = edge[u][k] / l1;
      const double dv = edge[v][0] * e1[0] + edge[v][1] * e1[1] + edge[v][2] * e1[2];
      for (int k = 0; k < 3; ++k) e2[k] = edge[v][k] - dv * e1[k];
      const double l2 = std::sqrt(e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]);
      if (!(l2 > 0)) continue;
      for (int k = 0; k < 3; ++k) e2[k] /= l2;
      nrm[0] = e1[1] * e2[2] - e1[2] * e2[1];
      nrm[1] = e1[2] * e2[0] - e1[0] * e2[2];
      nrm[2] = e1[0] * e2[1] - e1[1] * e2[0];
      const double h = (p[0] - o[0]) * nrm[0] + (p[1] - o[1]) * nrm[1] + (p[2] - o[2]) * nrm[2];
      if (h * h >= std::min(best, bound_d2)) continue;  // nothing on this face can be closer
      const double x0[3] = {p[0] - h * nrm[0], p[1] - h * nrm[1], p[2] - h * nrm[2]};
      const double* E[2] = {e1, e2};
      double A2[3][3] = {{0}}, b2[3] = {0, 0, 0}, gx[3];
      quadric_gradient(s.q, x0, gx);
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j)
          for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) A2[i][j] += E[i][r] * A[r][k] * E[j][k];
        for (int r = 0; r < 3; ++r) b2[i] += E[i][r] * gx[r];
      }
      quadric_critical_points(2, A2, b2, quadric_value(s, x0), [&](const double* w) {
        const double x[3] = {x0[0] + w[0] * e1[0] + w[1] * e2[0], x0[1] + w[0] * e1[1] + w[1] * e2[1],
                             x0[2] + w[0] * e1[2] + w[1] * e2[2]};
        consider(x);
      });
    }
  }
  return best;
}

}  // namespace rays::detail
}  // namespace shapekit
