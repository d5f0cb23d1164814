#pragma once
// Parametric curves evaluated over whole arrays of parameters: cubic segments in basis-matrix
// form P(u) = U·M·G, Bezier curves of any degree (de Casteljau or Bernstein) and B-spline /
// NURBS curves (Cox-de Boor). Control points have any dimension `dim`; results are row-major
// (n_params, n_derivs + 1, dim). Every function validates its input (InvalidInput names the
// offending index) and runs over the parameters with TBB.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace shapekit {

enum class BezierMethod { DeCasteljau, Bernstein };

// Cubic segments: `basis` is the 4x4 matrix M (row-major, rows multiply U = [u^3, u^2, u, 1]),
// `geometry` (n_segments, 4, dim). Global parameter u in [0, n_segments]: segment floor(u)
// (the last one for u = n_segments) at local u - floor(u). Output derivatives 0..n_derivs.
std::vector<double> cubic_basis_evaluate(const double* basis, const double* geometry, std::size_t n_segments,
                                         std::size_t dim, const double* u, std::size_t n, int n_derivs);

// Bezier curve of degree n_ctrl - 1 on t in [0, 1]; derivatives through the hodographs.
std::vector<double> bezier_evaluate(const double* control, std::size_t n_ctrl, std::size_t dim, const double* t,
                                    std::size_t n, int n_derivs, BezierMethod method);

// A B-spline basis: degree p, knots (n_ctrl + p + 1, non-decreasing).
struct KnotVector {
  int degree;
  const double* knots;
  std::size_t n_ctrl;
  double lower() const { return knots[degree]; }
  double upper() const { return knots[n_ctrl]; }
};

// Throws InvalidInput unless the knots are finite, non-decreasing, no interior knot repeats
// more than degree times and the domain [knots[p], knots[n_ctrl]] is not empty.
void validate_knots(const KnotVector& kv, const char* what);
// Throws InvalidInput unless every weight is finite and > 0.
void validate_weights(const double* weights, std::size_t n, const char* what);

// The span index i with knots[i] <= t < knots[i + 1] (t = upper maps to the last non-empty span).
std::size_t find_span(const KnotVector& kv, double t);
// ders[k * (p + 1) + j]: the k-th derivative of basis N_{span - p + j, p} at t, k = 0..n_derivs
// (Cox-de Boor triangle with the derivative recurrence; O(p^2 + n_derivs p^2)). `scratch`
// holds basis_scratch_size(p) doubles.
inline std::size_t basis_scratch_size(int p) { return std::size_t(p + 1) * (p + 1) + 4 * std::size_t(p + 1); }
void basis_derivatives(const KnotVector& kv, std::size_t span, double t, int n_derivs, double* ders, double* scratch);

// Throws InvalidInput naming the first parameter that is not finite or lies outside [lower, upper]
// (beyond a relative 1e-12, which is clamped away). Returns the clamped parameters.
std::vector<double> checked_parameters(const double* t, std::size_t n, double lower, double upper, const char* what);

// B-spline (weights = nullptr) or NURBS curve, derivatives 0..n_derivs (rational quotient rule).
std::vector<double> bspline_evaluate(const KnotVector& kv, const double* control, const double* weights,
                                     std::size_t dim, const double* t, std::size_t n, int n_derivs);

// The Bezier curves on [0, t] and [t, 1] (the edges of the de Casteljau triangle; O(p^2 dim)):
// left then right, each n_ctrl x dim.
std::vector<double> bezier_split(const double* control, std::size_t n_ctrl, std::size_t dim, double t);
// The same curve at degree p + times: Q_i = i/(p+1) P_{i-1} + (1 - i/(p+1)) P_i, repeated; O(times p dim).
std::vector<double> bezier_elevate(const double* control, std::size_t n_ctrl, std::size_t dim, int times);

// Knot t inserted `times` times by Boehm's algorithm on the homogeneous control points (weights
// nullptr: plain B-spline); lower < t < upper and the multiplicity stays <= degree.
struct KnotInsertion {
  std::vector<double> knots, control, weights;  // weights empty for a plain B-spline
};
KnotInsertion bspline_insert_knot(const KnotVector& kv, const double* control, const double* weights, std::size_t dim,
                                  double t, int times);

// The level set f = level of values sampled on a grid (rows x cols, row-major; row r at
// y0 + r * dy, column c at x0 + c * dx), by marching squares. A grid point counts as inside
// when its value is >= level; each edge between an inside and an outside point holds one
// crossing, linearly interpolated; a saddle cell (inside corners diagonal) joins its inside
// corners when the mean of its four values is >= level, and separates them otherwise. The
// crossings are chained into polylines: first the open ones (ending on the grid's border), each
// started from its crossing of smallest edge id, then the closed ones (not repeating their first
// point). Points (n, 2) as (x, y); offsets (n_lines + 1); closed flags per line. Non-finite
// values are refused (InvalidInput names the grid point).
struct Contours {
  std::vector<double> points;
  std::vector<std::int64_t> offsets{0};
  std::vector<std::uint8_t> closed;
};
Contours marching_squares(const double* values, std::size_t rows, std::size_t cols, double x0, double y0, double dx,
                          double dy, double level);

}  // namespace shapekit
