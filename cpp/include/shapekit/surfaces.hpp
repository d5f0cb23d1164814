#pragma once
// Parametric surfaces evaluated over whole arrays of parameters: sets of bicubic patches
// S(u, v) = U·Mu·P·Mvᵀ·Vᵀ from any two 4x4 basis matrices (Bezier patches: the Utah teapot), and
// tensor-product B-spline / NURBS surfaces (Bezier surfaces of any degree are clamped B-splines).
// Results are row-major (n_points, n_terms, dim) with terms S, then Su, Sv for order >= 1, then
// Suu, Suv, Svv for order 2.
#include <cstddef>
#include <vector>

#include "shapekit/curves.hpp"

namespace shapekit {

inline int surface_terms(int order) { return order <= 0 ? 1 : order == 1 ? 3 : 6; }

// patches (n_patches, 4, 4, dim): P[i][j] multiplies the u-basis i and the v-basis j; point k is on
// patch patch_id[k] at (u[k], v[k]) in [0, 1]^2.
std::vector<double> basis_patches_evaluate(const double* basis_u, const double* basis_v, const double* patches,
                                           std::size_t n_patches, std::size_t dim, const int* patch_id, const double* u,
                                           const double* v, std::size_t n, int order);

// control (n_u, n_v, dim), weights (n_u, n_v) or nullptr. With grid = false point k is (u[k], v[k])
// and n_u_params == n_v_params; with grid = true the points are every (u[i], v[j]), i-major, and
// the u-basis is contracted once per u row (O(p·n_v + q) per point instead of O(p·q)).
std::vector<double> bspline_surface_evaluate(const KnotVector& ku, const KnotVector& kv, const double* control,
                                             const double* weights, std::size_t dim, const double* u,
                                             std::size_t n_u_params, const double* v, std::size_t n_v_params, bool grid,
                                             int order);

}  // namespace shapekit
