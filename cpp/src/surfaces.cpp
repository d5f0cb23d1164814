// Parametric surfaces over arrays of parameters. Per point: O(16 dim) per term for bicubic
// patches; O(p^2 + q^2 + p q dim) per term for B-spline / NURBS points, and in grid mode the
// u-basis is contracted once per row so each point costs O(q dim) per term.
#include "shapekit/surfaces.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "finite_values.hpp"
#include "shapekit/error.hpp"

namespace shapekit {

namespace {

// (du order, dv order) of the terms S, Su, Sv, Suu, Suv, Svv.
constexpr int kTermU[6] = {0, 1, 0, 2, 1, 0};
constexpr int kTermV[6] = {0, 0, 1, 0, 1, 2};

void check_order(int order) {
  if (order < 0 || order > 2)
    throw InvalidInput("surface derivative order must be 0, 1 or 2, got " + std::to_string(order));
}

// Weights U^(k)·M for k = 0..2 (rows of 4).
void cubic_weights(const double* m, double u, double out[3][4]) {
  const double rows[3][4] = {{u * u * u, u * u, u, 1}, {3 * u * u, 2 * u, 1, 0}, {6 * u, 2, 0, 0}};
  for (int k = 0; k < 3; ++k)
    for (int c = 0; c < 4; ++c)
      out[k][c] = rows[k][0] * m[c] + rows[k][1] * m[4 + c] + rows[k][2] * m[8 + c] + rows[k][3] * m[12 + c];
}

// Rational terms from homogeneous ones: hom[t * (dim + 1) + d], the last entry the weight's.
void rational_terms(const double* hom, std::size_t dim, int terms, double* out) {
  const std::size_t h = dim + 1;
  auto w = [&](int t) { return hom[t * h + dim]; };
  const double w00 = w(0);
  for (std::size_t d = 0; d < dim; ++d) {
    const double s00 = hom[d] / w00;
    out[d] = s00;
    if (terms == 1) continue;
    const double s10 = (hom[h + d] - w(1) * s00) / w00;
    const double s01 = (hom[2 * h + d] - w(2) * s00) / w00;
    out[dim + d] = s10;
    out[2 * dim + d] = s01;
    if (terms == 3) continue;
    out[3 * dim + d] = (hom[3 * h + d] - 2 * w(1) * s10 - w(3) * s00) / w00;
    out[4 * dim + d] = (hom[4 * h + d] - w(1) * s01 - w(2) * s10 - w(4) * s00) / w00;
    out[5 * dim + d] = (hom[5 * h + d] - 2 * w(2) * s01 - w(5) * s00) / w00;
  }
}

struct Basis1D {
  std::vector<std::size_t> first;  // index of the first non-zero basis function
  std::vector<double> ders;        // per parameter (order + 1) x (p + 1)
};

Basis1D basis_table(const KnotVector& kv, const std::vector<double>& params, int order) {
  const std::size_t w = static_cast<std::size_t>(kv.degree) + 1, stride = (order + 1) * w;
  Basis1D b{std::vector<std::size_t>(params.size()), std::vector<double>(params.size() * stride)};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, params.size(), 1024),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      std::vector<double> scratch(basis_scratch_size(kv.degree));
                      for (std::size_t i = r.begin(); i < r.end(); ++i) {
                        const std::size_t span = find_span(kv, params[i]);
                        b.first[i] = span - kv.degree;
                        basis_derivatives(kv, span, params[i], order, b.ders.data() + i * stride, scratch.data());
                      }
                    });
  return b;
}

}  // namespace

std::vector<double> basis_patches_evaluate(const double* basis_u, const double* basis_v, const double* patches,
                                           std::size_t n_patches, std::size_t dim, const int* patch_id, const double* u,
                                           const double* v, std::size_t n, int order) {
  check_order(order);
  detail::validate_values(basis_u, 16, "the u basis matrix");
  detail::validate_values(basis_v, 16, "the v basis matrix");
  detail::validate_values(patches, n_patches * 16 * dim, "the patch control points");
  const std::vector<double> us = checked_parameters(u, n, 0.0, 1.0, "u"), vs = checked_parameters(v, n, 0.0, 1.0, "v");
  for (std::size_t i = 0; i < n; ++i)
    if (patch_id[i] < 0 || static_cast<std::size_t>(patch_id[i]) >= n_patches)
      throw InvalidInput("patch_id[" + std::to_string(i) + "] = " + std::to_string(patch_id[i]) + " but there are " +
                         std::to_string(n_patches) + " patches");
  const int terms = surface_terms(order);
  std::vector<double> out(n * terms * dim);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 2048), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      double wu[3][4], wv[3][4];
      cubic_weights(basis_u, us[i], wu);
      cubic_weights(basis_v, vs[i], wv);
      const double* P = patches + static_cast<std::size_t>(patch_id[i]) * 16 * dim;
      for (int t = 0; t < terms; ++t) {
        double* o = out.data() + (i * terms + t) * dim;
        std::fill(o, o + dim, 0.0);
        const double* a = wu[kTermU[t]];
        const double* b = wv[kTermV[t]];
        for (int ci = 0; ci < 4; ++ci) {
          if (a[ci] == 0) continue;
          for (int cj = 0; cj < 4; ++cj) {
            const double c = a[ci] * b[cj];
            const double* p = P + (ci * 4 + cj) * dim;
            for (std::size_t d = 0; d < dim; ++d) o[d] += c * p[d];
          }
        }
      }
    }
  });
  return out;
}

std::vector<double> bspline_surface_evaluate(const KnotVector& ku, const KnotVector& kv, const double* control,
                                             const double* weights, std::size_t dim, const double* u,
                                             std::size_t n_u_params, const double* v, std::size_t n_v_params, bool grid,
                                             int order) {
  check_order(order);
  validate_knots(ku, "surface u");
  validate_knots(kv, "surface v");
  const std::size_t nu = ku.n_ctrl, nv = kv.n_ctrl;
  detail::validate_values(control, nu * nv * dim, "the control points");
  if (weights) validate_weights(weights, nu * nv, "surface");
  if (!grid && n_u_params != n_v_params)
    throw InvalidInput("u and v must have the same length, got " + std::to_string(n_u_params) + " and " +
                       std::to_string(n_v_params));
  const std::vector<double> us = checked_parameters(u, n_u_params, ku.lower(), ku.upper(), "u");
  const std::vector<double> vs = checked_parameters(v, n_v_params, kv.lower(), kv.upper(), "v");
  const Basis1D bu = basis_table(ku, us, order), bv = basis_table(kv, vs, order);
  const int terms = surface_terms(order);
  const std::size_t wu = ku.degree + 1, wv = kv.degree + 1, su = (order + 1) * wu, sv = (order + 1) * wv;
  const std::size_t h = dim + 1;
  // Homogeneous control points (w x, w), or (x, 1) for a plain B-spline.
  std::vector<double> hom(nu * nv * h);
  for (std::size_t c = 0; c < nu * nv; ++c) {
    const double wt = weights ? weights[c] : 1.0;
    for (std::size_t d = 0; d < dim; ++d) hom[c * h + d] = wt * control[c * dim + d];
    hom[c * h + dim] = wt;
  }
  const std::size_t n = grid ? n_u_params * n_v_params : n_u_params;
  std::vector<double> out(n * terms * dim);
  auto finish = [&](const double* point_hom, std::size_t hw, double* o) {
    if (weights) {
      rational_terms(point_hom, dim, terms, o);
    } else {
      for (int t = 0; t < terms; ++t)
        for (std::size_t d = 0; d < dim; ++d) o[t * dim + d] = point_hom[t * hw + d];
    }
  };
  // H: the homogeneous width known at compile time (4 for 3-D points), 0 when only known at run time.
  auto run = [&](auto width) {
    constexpr std::size_t H = decltype(width)::value;
    const std::size_t hw = H ? H : h;
    if (grid) {
      // Row i: rows[k][j] = sum_a N^(k)_a(u_i) hom[first + a][j] for every control column j.
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_u_params, 4),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          std::vector<double> rows((order + 1) * nv * hw), point(terms * hw);
                          for (std::size_t i = r.begin(); i < r.end(); ++i) {
                            std::fill(rows.begin(), rows.end(), 0.0);
                            const double* du = bu.ders.data() + i * su;
                            for (int k = 0; k <= order; ++k)
                              for (std::size_t a = 0; a < wu; ++a) {
                                const double b = du[k * wu + a];
                                const double* src = hom.data() + (bu.first[i] + a) * nv * hw;
                                double* dst = rows.data() + k * nv * hw;
                                for (std::size_t x = 0; x < nv * hw; ++x) dst[x] += b * src[x];
                              }
                            for (std::size_t j = 0; j < n_v_params; ++j) {
                              const double* dv = bv.ders.data() + j * sv;
                              for (int t = 0; t < terms; ++t) {
                                double* pt = point.data() + t * hw;
                                for (std::size_t d = 0; d < hw; ++d) pt[d] = 0;
                                const double* row = rows.data() + (kTermU[t] * nv + bv.first[j]) * hw;
                                const double* bvals = dv + kTermV[t] * wv;
                                for (std::size_t c = 0; c < wv; ++c)
                                  for (std::size_t d = 0; d < hw; ++d) pt[d] += bvals[c] * row[c * hw + d];
                              }
                              finish(point.data(), hw, out.data() + (i * n_v_params + j) * terms * dim);
                            }
                          }
                        });
      return;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
      std::vector<double> point(terms * hw), partial(wv * hw);
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        const double* du = bu.ders.data() + i * su;
        const double* dv = bv.ders.data() + i * sv;
        for (int t = 0; t < terms; ++t) {
          // Contract u first (partial[y] = sum_x a_x P[x][y]), then v: O((p + 1)(q + 1) H).
          const double* a = du + kTermU[t] * wu;
          const double* b = dv + kTermV[t] * wv;
          for (std::size_t x = 0; x < wv * hw; ++x) partial[x] = 0;
          for (std::size_t x = 0; x < wu; ++x) {
            const double* row = hom.data() + ((bu.first[i] + x) * nv + bv.first[i]) * hw;
            for (std::size_t y = 0; y < wv * hw; ++y) partial[y] += a[x] * row[y];
          }
          double* pt = point.data() + t * hw;
          for (std::size_t d = 0; d < hw; ++d) pt[d] = 0;
          for (std::size_t y = 0; y < wv; ++y)
            for (std::size_t d = 0; d < hw; ++d) pt[d] += b[y] * partial[y * hw + d];
        }
        finish(point.data(), hw, out.data() + i * terms * dim);
      }
    });
  };
  if (h == 4)
    run(std::integral_constant<std::size_t, 4>{});
  else
    run(std::integral_constant<std::size_t, 0>{});
  return out;
}

}  // namespace shapekit
