#include "rays/polynomial.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace shapekit {
namespace detail {

Poly poly_mul(const Poly& a, const Poly& b) {
  Poly r;
  r.degree = a.degree + b.degree;
  for (int i = 0; i <= a.degree; ++i)
    for (int j = 0; j <= b.degree; ++j) r.c[i + j] += a.c[i] * b.c[j];
  return r;
}

// The root of p in [a, b], where p(a) and p(b) have opposite signs: Newton steps, falling back
// to bisection whenever a step leaves the bracket.
double bracketed_root(const Poly& p, const Poly& dp, double a, double b) {
  double fa = p(a);
  double x = 0.5 * (a + b);
  for (int it = 0; it < 200; ++it) {
    const double fx = p(x);
    double size = 0;  // the rounding scale of p(x): below it the sign is noise
    for (int j = p.degree; j >= 0; --j) size = size * std::abs(x) + std::abs(p.c[j]);
    if (std::abs(fx) <= 4e-16 * size) return x;
    if ((fx < 0) == (fa < 0)) {
      a = x;
      fa = fx;
    } else {
      b = x;
    }
    const double d = dp(x);
    double next = d != 0 ? x - fx / d : 0.5 * (a + b);
    if (!(next > std::min(a, b) && next < std::max(a, b))) next = 0.5 * (a + b);
    // 1e-14 relative: the roots are polished on the rational function afterwards.
    if (std::abs(next - x) <= 1e-14 * std::abs(x) || std::abs(b - a) <= 1e-14 * (std::abs(a) + std::abs(b)))
      return next;
    x = next;
  }
  return x;
}

// Real roots of p in (lo, hi), ascending: the derivative's roots cut the interval into
// monotone pieces, each holding at most one root (recursion on the degree, O(degree^3)). A
// derivative root where p nearly vanishes is reported too (a double root).
int real_roots(Poly p, double lo, double hi, double* out) {
  double scale = 0;
  for (int k = 0; k <= p.degree; ++k) scale = std::max(scale, std::abs(p.c[k]));
  while (p.degree > 0 && std::abs(p.c[p.degree]) <= 1e-300) --p.degree;
  if (p.degree == 0 || scale == 0) return 0;
  if (p.degree <= 2) {  // closed form (the stable quadratic formula)
    double r[2];
    int m = 0;
    if (p.degree == 1) {
      r[m++] = -p.c[0] / p.c[1];
    } else {
      const double disc = p.c[1] * p.c[1] - 4 * p.c[2] * p.c[0];
      if (disc >= 0) {
        const double qq = -0.5 * (p.c[1] + (p.c[1] >= 0 ? 1 : -1) * std::sqrt(disc));
        r[m++] = qq / p.c[2];
        if (qq != 0) r[m++] = p.c[0] / qq;
        if (m == 2 && r[0] > r[1]) std::swap(r[0], r[1]);
      }
    }
    int n = 0;
    for (int k = 0; k < m; ++k)
      if (r[k] > lo && r[k] < hi) out[n++] = r[k];
    return n;
  }
  Poly dp;
  dp.degree = p.degree - 1;
  for (int k = 1; k <= p.degree; ++k) dp.c[k - 1] = k * p.c[k];
  double cuts[9];
  int n_cuts = 0;
  cuts[n_cuts++] = lo;
  if (p.degree > 1) n_cuts += real_roots(dp, lo, hi, cuts + 1);
  cuts[n_cuts++] = hi;
  int n = 0;
  for (int k = 0; k + 1 < n_cuts; ++k) {
    const double a = cuts[k], b = cuts[k + 1];
    const double fa = p(a), fb = p(b);
    if (k > 0) {
      double size = 0;  // the rounding scale of p(a)
      for (int j = p.degree; j >= 0; --j) size = size * std::abs(a) + std::abs(p.c[j]);
      if (std::abs(fa) <= 1e-14 * size) {
        out[n++] = a;
        continue;  // a (near) double root: p keeps its sign on both sides
      }
    }
    if ((fa < 0) != (fb < 0) && fb != 0) out[n++] = bracketed_root(p, dp, a, b);
  }
  return n;
}

}  // namespace detail
}  // namespace shapekit
