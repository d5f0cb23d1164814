// Parametric curves over arrays of parameters. Each evaluator checks its input once, then runs
// the parameters in TBB blocks; per parameter the work is O(dim) for cubic segments, O(p^2 dim)
// for de Casteljau, O(p dim) for Bernstein and O(p^2 + p dim) for B-splines.
#include "shapekit/curves.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>

#include "finite_values.hpp"
#include "shapekit/error.hpp"

namespace shapekit {

namespace {

constexpr std::size_t kGrain = 2048;

template <class Fn>
void for_blocks(std::size_t n, Fn&& fn) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain),
                    [&](const tbb::blocked_range<std::size_t>& r) { fn(r.begin(), r.end()); });
}

// d^k/du^k of [u^3, u^2, u, 1].
void power_row(double u, int k, double out[4]) {
  switch (k) {
    case 0:
      out[0] = u * u * u;
      out[1] = u * u;
      out[2] = u;
      out[3] = 1;
      break;
    case 1:
      out[0] = 3 * u * u;
      out[1] = 2 * u;
      out[2] = 1;
      out[3] = 0;
      break;
    case 2:
      out[0] = 6 * u;
      out[1] = 2;
      out[2] = 0;
      out[3] = 0;
      break;
    case 3:
      out[0] = 6;
      out[1] = 0;
      out[2] = 0;
      out[3] = 0;
      break;
    default: out[0] = out[1] = out[2] = out[3] = 0;
  }
}

void check_derivs(int n_derivs) {
  if (n_derivs < 0 || n_derivs > 16)
    throw InvalidInput("derivative order must be in 0..16, got " + std::to_string(n_derivs));
}

double binomial(int n, int k) {
  double r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

// The k-th hodograph's control points scaled by p! / (p - k)!: k-th forward differences.
std::vector<std::vector<double>> hodographs(const double* control, std::size_t n_ctrl, std::size_t dim, int n_derivs) {
  std::vector<std::vector<double>> h(static_cast<std::size_t>(n_derivs) + 1);
  h[0].assign(control, control + n_ctrl * dim);
  for (int k = 1; k <= n_derivs; ++k) {
    const auto& prev = h[k - 1];
    const std::size_t m = prev.size() / dim;
    if (m <= 1) break;  // degree exhausted: the derivative is zero
    const double scale = static_cast<double>(m - 1);
    h[k].resize((m - 1) * dim);
    for (std::size_t i = 0; i + 1 < m; ++i)
      for (std::size_t d = 0; d < dim; ++d) h[k][i * dim + d] = scale * (prev[(i + 1) * dim + d] - prev[i * dim + d]);
  }
  return h;
}

void de_casteljau(const double* control, std::size_t m, std::size_t dim, double t, double* work, double* out) {
  std::copy(control, control + m * dim, work);
  const double s = 1 - t;
  for (std::size_t level = m - 1; level > 0; --level)
    for (std::size_t i = 0; i < level; ++i)
      for (std::size_t d = 0; d < dim; ++d) work[i * dim + d] = s * work[i * dim + d] + t * work[(i + 1) * dim + d];
  std::copy(work, work + dim, out);
}

void bernstein(const double* control, std::size_t m, std::size_t dim, double t, const double* binomials, double* work,
               double* out) {
  // work[i] = t^i, then times (1-t)^(p-i) from the top down.
  const std::size_t p = m - 1;
  double power = 1;
  for (std::size_t i = 0; i <= p; ++i, power *= t) work[i] = power;
  double other = 1;
  std::fill(out, out + dim, 0.0);
  for (std::size_t i = p + 1; i-- > 0; other *= 1 - t) {
    const double b = binomials[i] * work[i] * other;
    for (std::size_t d = 0; d < dim; ++d) out[d] += b * control[i * dim + d];
  }
}

// knots[span] <= t < knots[span + 1] by binary search (O(log n)); t = upper maps to the last
// non-empty span. Inline here: the exported find_span would be called through the PLT.
inline std::size_t span_of(const KnotVector& kv, double t) {
  const double* first = kv.knots + kv.degree;
  const double* last = kv.knots + kv.n_ctrl;  // the domain's upper knot
  std::size_t span = static_cast<std::size_t>(std::upper_bound(first, last, t) - kv.knots) - 1;
  if (span >= kv.n_ctrl) span = kv.n_ctrl - 1;
  while (span > static_cast<std::size_t>(kv.degree) && kv.knots[span] == kv.knots[span + 1]) --span;
  return span;
}

// The p + 1 non-zero basis values N_{span-p..span, p}(t) by the triangular Cox-de Boor recurrence
// (p (p + 1) / 2 divisions); left and right hold p + 1 doubles each.
inline void basis_values(const KnotVector& kv, std::size_t span, double t, double* N, double* left, double* right) {
  const double* U = kv.knots;
  N[0] = 1;
  for (int j = 1; j <= kv.degree; ++j) {
    left[j] = t - U[span + 1 - j];
    right[j] = U[span + j] - t;
    double saved = 0;
    for (int r = 0; r < j; ++r) {
      const double temp = N[r] / (right[r + 1] + left[j - r]);
      N[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    N[j] = saved;
  }
}

}  // namespace

std::vector<double> checked_parameters(const double* t, std::size_t n, double lower, double upper, const char* what) {
  std::vector<double> out(t, t + n);
  const double slack = 1e-12 * std::max(1.0, upper - lower);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = t[i];
    if (!std::isfinite(x) || x < lower - slack || x > upper + slack)
      throw InvalidInput(std::string(what) + "[" + std::to_string(i) + "] = " + std::to_string(x) +
                         " lies outside the parameter domain [" + std::to_string(lower) + ", " + std::to_string(upper) +
                         "]");
    out[i] = std::min(std::max(x, lower), upper);
  }
  return out;
}

std::vector<double> cubic_basis_evaluate(const double* basis, const double* geometry, std::size_t n_segments,
                                         std::size_t dim, const double* u, std::size_t n, int n_derivs) {
  check_derivs(n_derivs);
  if (n_segments == 0) throw InvalidInput("a cubic curve needs at least one segment of 4 geometry rows");
  detail::validate_values(basis, 16, "the basis matrix");
  detail::validate_values(geometry, n_segments * 4 * dim, "the geometry");
  const std::vector<double> params = checked_parameters(u, n, 0.0, static_cast<double>(n_segments), "u");
  const std::size_t terms = static_cast<std::size_t>(n_derivs) + 1;
  std::vector<double> out(n * terms * dim);
  for_blocks(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t seg = std::min(static_cast<std::size_t>(params[i]), n_segments - 1);
      const double local = params[i] - static_cast<double>(seg);
      const double* g = geometry + seg * 4 * dim;
      for (std::size_t k = 0; k < terms; ++k) {
        double row[4], w[4];
        power_row(local, static_cast<int>(k), row);
        for (int c = 0; c < 4; ++c)
          w[c] = row[0] * basis[c] + row[1] * basis[4 + c] + row[2] * basis[8 + c] + row[3] * basis[12 + c];
        double* o = out.data() + (i * terms + k) * dim;
        for (std::size_t d = 0; d < dim; ++d)
          o[d] = w[0] * g[d] + w[1] * g[dim + d] + w[2] * g[2 * dim + d] + w[3] * g[3 * dim + d];
      }
    }
  });
  return out;
}

std::vector<double> bezier_evaluate(const double* control, std::size_t n_ctrl, std::size_t dim, const double* t,
                                    std::size_t n, int n_derivs, BezierMethod method) {
  check_derivs(n_derivs);
  if (n_ctrl < 1 || dim < 1) throw InvalidInput("a Bezier curve needs at least one control point of dimension >= 1");
  if (method == BezierMethod::Bernstein && n_ctrl > 1001)
    throw InvalidInput("the Bernstein form is limited to degree 1000 (binomials overflow); use de Casteljau");
  detail::validate_values(control, n_ctrl * dim, "the control points");
  const std::vector<double> params = checked_parameters(t, n, 0.0, 1.0, "t");
  const auto hodo = hodographs(control, n_ctrl, dim, n_derivs);
  std::vector<std::vector<double>> binomials(hodo.size());
  for (std::size_t k = 0; k < hodo.size(); ++k) {
    const int p = static_cast<int>(hodo[k].size() / dim) - 1;
    for (int i = 0; i <= p; ++i) binomials[k].push_back(binomial(p, i));
  }
  const std::size_t terms = static_cast<std::size_t>(n_derivs) + 1;
  std::vector<double> out(n * terms * dim, 0.0);
  for_blocks(n, [&](std::size_t begin, std::size_t end) {
    std::vector<double> work(std::max(n_ctrl * dim, n_ctrl + 1));
    for (std::size_t i = begin; i < end; ++i)
      for (std::size_t k = 0; k < terms; ++k) {
        const std::size_t m = hodo[k].size() / dim;
        if (m == 0) continue;
        double* o = out.data() + (i * terms + k) * dim;
        if (method == BezierMethod::DeCasteljau)
          de_casteljau(hodo[k].data(), m, dim, params[i], work.data(), o);
        else
          bernstein(hodo[k].data(), m, dim, params[i], binomials[k].data(), work.data(), o);
      }
  });
  return out;
}

void validate_knots(const KnotVector& kv, const char* what) {
  const std::string name(what);
  if (kv.degree < 1) throw InvalidInput(name + ": degree must be >= 1, got " + std::to_string(kv.degree));
  if (kv.n_ctrl < static_cast<std::size_t>(kv.degree) + 1)
    throw InvalidInput(name + ": degree " + std::to_string(kv.degree) + " needs at least " +
                       std::to_string(kv.degree + 1) + " control points, got " + std::to_string(kv.n_ctrl));
  const std::size_t m = kv.n_ctrl + kv.degree + 1;
  detail::validate_values(kv.knots, m, (name + " knots").c_str());
  std::size_t run = 1;
  for (std::size_t i = 1; i < m; ++i) {
    if (kv.knots[i] < kv.knots[i - 1])
      throw InvalidInput(name + " knots must be non-decreasing: knot " + std::to_string(i) + " = " +
                         std::to_string(kv.knots[i]) + " < knot " + std::to_string(i - 1) + " = " +
                         std::to_string(kv.knots[i - 1]));
    run = kv.knots[i] == kv.knots[i - 1] ? run + 1 : 1;
    const bool interior = kv.knots[i] > kv.lower() && kv.knots[i] < kv.upper();
    if (interior && run > static_cast<std::size_t>(kv.degree))
      throw InvalidInput(name + ": interior knot " + std::to_string(kv.knots[i]) + " (index " + std::to_string(i) +
                         ") repeats more than degree = " + std::to_string(kv.degree) + " times");
    if (run > static_cast<std::size_t>(kv.degree) + 1)
      throw InvalidInput(name + ": knot " + std::to_string(kv.knots[i]) + " (index " + std::to_string(i) +
                         ") repeats more than degree + 1 times");
  }
  if (!(kv.upper() > kv.lower()))
    throw InvalidInput(name + ": the parameter domain [knot p, knot n] = [" + std::to_string(kv.lower()) + ", " +
                       std::to_string(kv.upper()) + "] is empty");
}

void validate_weights(const double* weights, std::size_t n, const char* what) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(weights[i]) || weights[i] <= 0)
      throw InvalidInput(std::string(what) + ": weight " + std::to_string(i) + " is " + std::to_string(weights[i]) +
                         "; NURBS weights must be finite and > 0");
}

std::size_t find_span(const KnotVector& kv, double t) { return span_of(kv, t); }

void basis_derivatives(const KnotVector& kv, std::size_t span, double t, int n_derivs, double* ders, double* scratch) {
  const int p = kv.degree;
  const std::size_t w = static_cast<std::size_t>(p) + 1;
  if (n_derivs == 0) return basis_values(kv, span, t, ders, scratch, scratch + w);
  double* ndu = scratch;  // ndu[j * w + r]: basis values (upper triangle) and knot differences (lower)
  double* left = ndu + w * w;
  double* right = left + w;
  double* a = right + w;  // two rows of w
  const double* U = kv.knots;
  ndu[0] = 1;
  for (int j = 1; j <= p; ++j) {
    left[j] = t - U[span + 1 - j];
    right[j] = U[span + j] - t;
    double saved = 0;
    for (int r = 0; r < j; ++r) {
      ndu[j * w + r] = right[r + 1] + left[j - r];
      const double temp = ndu[r * w + j - 1] / ndu[j * w + r];
      ndu[r * w + j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j * w + j] = saved;
  }
  for (int j = 0; j <= p; ++j) ders[j] = ndu[j * w + p];
  const int top = std::min(n_derivs, p);
  for (int r = 0; r <= p; ++r) {
    double* a1 = a;
    double* a2 = a + w;
    a1[0] = 1;
    for (int k = 1; k <= top; ++k) {
      double d = 0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a2[0] = a1[0] / ndu[(pk + 1) * w + rk];
        d = a2[0] * ndu[rk * w + pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a2[j] = (a1[j] - a1[j - 1]) / ndu[(pk + 1) * w + rk + j];
        d += a2[j] * ndu[(rk + j) * w + pk];
      }
      if (r <= pk) {
        a2[k] = -a1[k - 1] / ndu[(pk + 1) * w + r];
        d += a2[k] * ndu[r * w + pk];
      }
      ders[k * w + r] = d;
      std::swap(a1, a2);
    }
  }
  double factor = p;
  for (int k = 1; k <= top; ++k) {
    for (int j = 0; j <= p; ++j) ders[k * w + j] *= factor;
    factor *= p - k;
  }
  for (int k = top + 1; k <= n_derivs; ++k)
    for (int j = 0; j <= p; ++j) ders[k * w + j] = 0;
}

std::vector<double> bspline_evaluate(const KnotVector& kv, const double* control, const double* weights,
                                     std::size_t dim, const double* t, std::size_t n, int n_derivs) {
  check_derivs(n_derivs);
  validate_knots(kv, "curve");
  detail::validate_values(control, kv.n_ctrl * dim, "the control points");
  if (weights) validate_weights(weights, kv.n_ctrl, "curve");
  const std::vector<double> params = checked_parameters(t, n, kv.lower(), kv.upper(), "t");
  const std::size_t terms = static_cast<std::size_t>(n_derivs) + 1;
  const std::size_t w = static_cast<std::size_t>(kv.degree) + 1;
  const std::size_t hdim = dim + 1;  // homogeneous: (w x, w); w = 1 for a plain B-spline
  std::vector<double> hom(kv.n_ctrl * hdim);
  for (std::size_t i = 0; i < kv.n_ctrl; ++i) {
    const double wt = weights ? weights[i] : 1.0;
    for (std::size_t d = 0; d < dim; ++d) hom[i * hdim + d] = wt * control[i * dim + d];
    hom[i * hdim + dim] = wt;
  }
  std::vector<double> out(n * terms * dim);
  // H: the homogeneous width known at compile time (4 for 3-D points), 0 when only known at run time.
  auto run = [&](auto width) {
    constexpr std::size_t H = decltype(width)::value;
    const std::size_t h = H ? H : hdim;
    for_blocks(n, [&](std::size_t begin, std::size_t end) {
      std::vector<double> scratch(basis_scratch_size(kv.degree)), ders(terms * w), acc(terms * h);
      for (std::size_t i = begin; i < end; ++i) {
        const std::size_t span = span_of(kv, params[i]);
        if (n_derivs == 0)  // inline: most calls evaluate points only
          basis_values(kv, span, params[i], ders.data(), scratch.data(), scratch.data() + w);
        else
          basis_derivatives(kv, span, params[i], n_derivs, ders.data(), scratch.data());
        const double* first = hom.data() + (span - kv.degree) * h;
        for (std::size_t k = 0; k < terms; ++k) {
          double* a = acc.data() + k * h;
          for (std::size_t d = 0; d < h; ++d) a[d] = 0;
          for (std::size_t j = 0; j < w; ++j) {
            const double b = ders[k * w + j];
            const double* c = first + j * h;
            for (std::size_t d = 0; d < h; ++d) a[d] += b * c[d];
          }
        }
        double* o = out.data() + i * terms * dim;
        // C_k = (A_k - sum_{j=1..k} binom(k, j) w_j C_{k-j}) / w_0 (w_j = 0 without weights).
        for (std::size_t k = 0; k < terms; ++k) {
          double* ok = o + k * dim;
          for (std::size_t d = 0; d < dim; ++d) ok[d] = acc[k * h + d];
          if (weights) {
            double binom = 1;
            for (std::size_t j = 1; j <= k; ++j) {
              binom = binom * static_cast<double>(k - j + 1) / static_cast<double>(j);
              const double wj = acc[j * h + dim];
              for (std::size_t d = 0; d < dim; ++d) ok[d] -= binom * wj * o[(k - j) * dim + d];
            }
            const double inv = 1.0 / acc[dim];
            for (std::size_t d = 0; d < dim; ++d) ok[d] *= inv;
          }
        }
      }
    });
  };
  if (hdim == 4)
    run(std::integral_constant<std::size_t, 4>{});
  else if (hdim == 3)
    run(std::integral_constant<std::size_t, 3>{});
  else
    run(std::integral_constant<std::size_t, 0>{});
  return out;
}

std::vector<double> bezier_split(const double* control, std::size_t n_ctrl, std::size_t dim, double t) {
  if (n_ctrl < 1 || dim < 1) throw InvalidInput("a Bezier curve needs at least one control point of dimension >= 1");
  if (!(t >= 0.0 && t <= 1.0)) throw InvalidInput("the split parameter must be in [0, 1], got " + std::to_string(t));
  detail::validate_values(control, n_ctrl * dim, "the control points");
  std::vector<double> work(control, control + n_ctrl * dim), out(2 * n_ctrl * dim);
  double* left = out.data();
  double* right = out.data() + n_ctrl * dim;
  for (std::size_t level = 0; level < n_ctrl; ++level) {
    const std::size_t m = n_ctrl - level;  // points left at this level
    std::copy(work.begin(), work.begin() + dim, left + level * dim);
    std::copy(work.begin() + (m - 1) * dim, work.begin() + m * dim, right + (n_ctrl - 1 - level) * dim);
    for (std::size_t i = 0; i + 1 < m; ++i)
      for (std::size_t d = 0; d < dim; ++d)
        work[i * dim + d] = (1 - t) * work[i * dim + d] + t * work[(i + 1) * dim + d];
  }
  return out;
}

std::vector<double> bezier_elevate(const double* control, std::size_t n_ctrl, std::size_t dim, int times) {
  if (n_ctrl < 1 || dim < 1) throw InvalidInput("a Bezier curve needs at least one control point of dimension >= 1");
  if (times < 0) throw InvalidInput("times must be >= 0, got " + std::to_string(times));
  detail::validate_values(control, n_ctrl * dim, "the control points");
  std::vector<double> pts(control, control + n_ctrl * dim);
  for (int step = 0; step < times; ++step) {
    const std::size_t n = pts.size() / dim;  // degree n - 1 -> n
    std::vector<double> next((n + 1) * dim);
    for (std::size_t i = 0; i <= n; ++i) {
      const double a = static_cast<double>(i) / static_cast<double>(n);
      for (std::size_t d = 0; d < dim; ++d) {
        const double prev = i > 0 ? pts[(i - 1) * dim + d] : 0.0;
        const double here = i < n ? pts[i * dim + d] : 0.0;
        next[i * dim + d] = a * prev + (1 - a) * here;
      }
    }
    pts.swap(next);
  }
  return pts;
}

KnotInsertion bspline_insert_knot(const KnotVector& kv, const double* control, const double* weights, std::size_t dim,
                                  double t, int times) {
  validate_knots(kv, "curve");
  detail::validate_values(control, kv.n_ctrl * dim, "the control points");
  if (weights) validate_weights(weights, kv.n_ctrl, "curve");
  if (!(t > kv.lower() && t < kv.upper()))
    throw InvalidInput("knot insertion needs a parameter inside the domain (" + std::to_string(kv.lower()) + ", " +
                       std::to_string(kv.upper()) + "), got " + std::to_string(t));
  if (times < 0) throw InvalidInput("times must be >= 0, got " + std::to_string(times));
  const int p = kv.degree;
  std::vector<double> knots(kv.knots, kv.knots + kv.n_ctrl + p + 1);
  const int existing = static_cast<int>(std::count(knots.begin(), knots.end(), t));
  if (existing + times > p)
    throw InvalidInput("knot " + std::to_string(t) + " already has multiplicity " + std::to_string(existing) +
                       "; inserting it " + std::to_string(times) + " more times exceeds the maximum multiplicity " +
                       std::to_string(p));
  const std::size_t h = dim + 1;
  std::vector<double> hom(kv.n_ctrl * h);
  for (std::size_t i = 0; i < kv.n_ctrl; ++i) {
    const double w = weights ? weights[i] : 1.0;
    for (std::size_t d = 0; d < dim; ++d) hom[i * h + d] = w * control[i * dim + d];
    hom[i * h + dim] = w;
  }
  for (int step = 0; step < times; ++step) {
    const std::size_t n = hom.size() / h;
    // k: the last knot <= t, so knots[k] <= t < knots[k + 1]; Q_i = a_i P_i + (1 - a_i) P_{i-1} on k-p+1..k.
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(knots.begin(), knots.end(), t) - knots.begin()) - 1;
    std::vector<double> next((n + 1) * h);
    for (std::size_t i = 0; i <= n; ++i) {
      double* q = next.data() + i * h;
      if (i + p <= k) {
        std::copy(hom.begin() + i * h, hom.begin() + (i + 1) * h, q);
      } else if (i > k) {
        std::copy(hom.begin() + (i - 1) * h, hom.begin() + i * h, q);
      } else {
        const double a = (t - knots[i]) / (knots[i + p] - knots[i]);
        for (std::size_t d = 0; d < h; ++d) q[d] = a * hom[i * h + d] + (1 - a) * hom[(i - 1) * h + d];
      }
    }
    hom.swap(next);
    knots.insert(knots.begin() + static_cast<std::ptrdiff_t>(k) + 1, t);
  }
  KnotInsertion out;
  out.knots = std::move(knots);
  const std::size_t n = hom.size() / h;
  out.control.resize(n * dim);
  if (weights) out.weights.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = hom[i * h + dim];
    for (std::size_t d = 0; d < dim; ++d) out.control[i * dim + d] = hom[i * h + d] / w;
    if (weights) out.weights[i] = w;
  }
  return out;
}

Contours marching_squares(const double* values, std::size_t rows, std::size_t cols, double x0, double y0, double dx,
                          double dy, double level) {
  if (rows < 2 || cols < 2) throw InvalidInput("marching squares needs a grid of at least 2 x 2 values");
  if (!std::isfinite(level) || !std::isfinite(x0) || !std::isfinite(y0) || !(dx > 0) || !(dy > 0) ||
      !std::isfinite(dx) || !std::isfinite(dy))
    throw InvalidInput("the level, origin and (positive) spacing must be finite");
  for (std::size_t i = 0; i < rows * cols; ++i)
    if (!std::isfinite(values[i]))
      throw InvalidInput("value at grid point (row " + std::to_string(i / cols) + ", column " +
                         std::to_string(i % cols) + ") is not finite");
  // Edge ids: horizontal edge (r, c)-(r, c+1) is r * (cols - 1) + c; vertical edge (r, c)-(r+1, c)
  // is n_horizontal + r * cols + c. Every crossing lies on one edge and joins at most two segments.
  const std::size_t n_horizontal = rows * (cols - 1), n_edges = n_horizontal + (rows - 1) * cols;
  auto inside = [&](std::size_t r, std::size_t c) { return values[r * cols + c] >= level; };
  std::vector<std::int64_t> link(2 * n_edges, -1);  // the (up to two) edges each crossing is joined to
  auto join = [&](std::int64_t a, std::int64_t b) {
    link[2 * a + (link[2 * a] >= 0)] = b;
    link[2 * b + (link[2 * b] >= 0)] = a;
  };
  for (std::size_t r = 0; r + 1 < rows; ++r)
    for (std::size_t c = 0; c + 1 < cols; ++c) {
      // Corners counter-clockwise from (r, c): 0 (r, c), 1 (r, c+1), 2 (r+1, c+1), 3 (r+1, c);
      // side k runs from corner k to corner k + 1.
      const std::int64_t side[4] = {
          static_cast<std::int64_t>(r * (cols - 1) + c), static_cast<std::int64_t>(n_horizontal + r * cols + c + 1),
          static_cast<std::int64_t>((r + 1) * (cols - 1) + c), static_cast<std::int64_t>(n_horizontal + r * cols + c)};
      const bool in[4] = {inside(r, c), inside(r, c + 1), inside(r + 1, c + 1), inside(r + 1, c)};
      const int code = in[0] | in[1] << 1 | in[2] << 2 | in[3] << 3;
      if (code == 0 || code == 15) continue;
      if (code == 5 || code == 10) {  // saddle: the centre decides which corners are joined
        const double centre = 0.25 * (values[r * cols + c] + values[r * cols + c + 1] + values[(r + 1) * cols + c + 1] +
                                      values[(r + 1) * cols + c]);
        const bool joined = centre >= level;  // the inside corners connect through the centre
        // code 5: corners 0 and 2 inside. Joined: cut off corners 1 and 3 (sides 0-1, 2-3);
        // separated: cut off corners 0 and 2 (sides 3-0, 1-2). Code 10 mirrors this.
        if ((code == 5) == joined) {
          join(side[0], side[1]);
          join(side[2], side[3]);
        } else {
          join(side[3], side[0]);
          join(side[1], side[2]);
        }
        continue;
      }
      std::int64_t crossing[2];
      int k = 0;
      for (int s = 0; s < 4; ++s)
        if (in[s] != in[(s + 1) % 4]) crossing[k++] = side[s];
      join(crossing[0], crossing[1]);
    }
  auto point = [&](std::int64_t e, std::vector<double>& out) {
    std::size_t r, c, r2, c2;
    if (static_cast<std::size_t>(e) < n_horizontal) {
      r = r2 = e / (cols - 1), c = e % (cols - 1), c2 = c + 1;
    } else {
      const std::size_t v = e - n_horizontal;
      r = v / cols, c = c2 = v % cols, r2 = r + 1;
    }
    const double a = values[r * cols + c], b = values[r2 * cols + c2];
    const double t = (level - a) / (b - a);
    out.push_back(x0 + dx * (c + t * (static_cast<double>(c2) - c)));
    out.push_back(y0 + dy * (r + t * (static_cast<double>(r2) - r)));
  };
  Contours out;
  std::vector<char> used(n_edges, 0);
  auto walk = [&](std::int64_t start, bool closed) {
    std::int64_t previous = -1, current = start;
    while (current >= 0 && !used[current]) {
      used[current] = 1;
      point(current, out.points);
      const std::int64_t a = link[2 * current], b = link[2 * current + 1];
      const std::int64_t next = a != previous && a >= 0 && !used[a] ? a : (b >= 0 && !used[b] ? b : -1);
      previous = current;
      current = next;
    }
    out.offsets.push_back(static_cast<std::int64_t>(out.points.size() / 2));
    out.closed.push_back(closed);
  };
  for (std::size_t e = 0; e < n_edges; ++e)  // open lines: crossings with a single neighbour
    if (!used[e] && link[2 * e] >= 0 && link[2 * e + 1] < 0) walk(static_cast<std::int64_t>(e), false);
  for (std::size_t e = 0; e < n_edges; ++e)
    if (!used[e] && link[2 * e] >= 0) walk(static_cast<std::int64_t>(e), true);
  return out;
}

}  // namespace shapekit
