// Real polynomials of small degree (< 8) with ascending coefficients, and their real roots in
// an interval: the closed form up to degree 2, above it the derivative's roots cut the interval
// into monotone pieces, each searched by safeguarded Newton steps. Used by the quadrics' closest
// points (quadrics.cpp), where a degree-6 numerator is solved on the real line.
#pragma once

namespace shapekit {
namespace detail {

struct Poly {
  double c[8] = {0};
  int degree = 0;
  double operator()(double x) const {
    double r = 0;
    for (int k = degree; k >= 0; --k) r = r * x + c[k];
    return r;
  }
};

Poly poly_mul(const Poly& a, const Poly& b);

// The root of p in [a, b], where p(a) and p(b) have opposite signs (dp: p's derivative).
double bracketed_root(const Poly& p, const Poly& dp, double a, double b);

// Real roots of p in (lo, hi), ascending, written to out (at most p.degree of them); returns
// how many. A derivative root where p nearly vanishes is reported too (a double root).
// O(degree^3).
int real_roots(Poly p, double lo, double hi, double* out);

}  // namespace detail
}  // namespace shapekit
