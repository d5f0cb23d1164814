#pragma once
// Screened Poisson surface reconstruction (Kazhdan & Hoppe 2013) on nested regular grids.
//
// Oriented samples p_s (normals n_s pointing out, area weights a_s = 1 / local density, scaled
// to the surface area) define the gradient of an indicator: their normals splatted trilinearly to
// the grid nodes, V = sum_j V_j phi_j with V_j = sum_s a_s n_s phi_j(p_s) / h^3. The implicit
// function f, trilinear on a grid of 2^depth cubes of side h over the points' bounding cube
// (enlarged by `scale`), minimises
//     integral |grad f - V|^2  +  (alpha / h) sum_s a_s f(p_s)^2
// (the screening term pulls f to 0 at the samples). With the 7-point finite-difference Laplacian
// L (zero Neumann condition on the cube's faces) each level solves
//     L f + alpha / h^2 S f = b / h,   b_i = integral grad phi_i . V,   S_ij = sum_s a_s phi_i(p_s) phi_j(p_s),
// f increasing outward (negative inside after subtracting the isovalue, the a-weighted mean of
// f over the samples). Cascadic multigrid: the levels up to `full_depth` are solved on the whole
// grid by Jacobi-preconditioned conjugate gradients; each finer level, if most samples are dense
// enough there (`samples_per_node`), only in a band of cells around those samples, starting
// from the coarser level's values prolonged trilinearly, the nodes outside kept fixed. The
// cascade also stops at a level (from full_depth on) whose surface the samples scatter around by
// more than noise (median distance |f(p_s) - isovalue| / |grad f(p_s)| above `noise_cells` finer
// cells): a finer level would fit that scatter (bumps, spurious handles), not resolve detail.
// Optionally (`smoothing` passes) the finest level's function is then filtered along each axis,
// f_i <- f_i / 2 + (f_(i-1) + f_(i+1)) / 4 at its unknown nodes with both neighbours on the level:
// smoother surfaces from noisy samples, rounded detail on clean ones.
// The zero set is contoured by marching cubes on the grid of the finest level solved, only in
// the blocks it passes, capped at the cube: the surface is closed.
#include <array>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "shapekit/marching_cubes.hpp"

namespace shapekit::poisson {

struct ScreenedPoissonOptions {
  int depth = 8;         // finest grid: 2^depth cubes per axis (1 to 10)
  double screening = 4;  // alpha >= 0 (0: plain Poisson; 8 fits clean samples closer, noise too)
  double scale = 1.1;    // cube side / the points' largest extent (>= 1)
  double samples_per_node =
      0.15;  // a finer level is refined around the samples with that many per cube nearby, if most have
  double noise_cells = 0.35;  // no finer level once the median sample lies farther than that many finer cells from the
                              // surface (inf: never)
  int smoothing = 0;          // passes of a [1/4, 1/2, 1/4] filter per axis over the finest level's function (0 to 16)
  bool density_weights = true;  // a_s ~ 1 / local density (false: equal weights)
  int full_depth = 5;           // levels solved on the whole grid
  int band_cells = 3;           // dilation of the refined cells around the dense samples
  int band_iterations = 10;     // conjugate-gradient iterations per refined level (at most)
  double tolerance = 1e-7;      // relative residual at which a level stops (the finest, if full: 1e-10)
};

struct ScreenedPoissonResult {
  IsoSurface surface;
  // Wall-clock seconds per phase, in order: "density", "system", "solve", "contouring".
  std::vector<std::pair<std::string, double>> seconds;
  double isovalue = 0;
  std::vector<std::size_t> unknowns;    // per level, coarsest first
  std::vector<std::size_t> iterations;  // conjugate-gradient iterations per level
};

// Throws InvalidInput for fewer than 4 points, a non-finite point or normal, a zero normal, a
// degenerate cloud (all points equal) or options out of range. O(n log n) for the samples plus
// O(iterations x unknowns) per level (unknowns ~ the surface area / h^2 on the refined levels).
ScreenedPoissonResult screened_poisson(const double* xyz, const double* normals, std::size_t n,
                                       const ScreenedPoissonOptions& options);

// The implicit function on the whole grid of the finest level, which must be solved densely
// (depth <= full_depth): (2^depth + 1)^3 node values x-major, node (i, j, k) at
// origin + cell * (i, j, k). For comparing with the plain-numpy reference.
struct DenseImplicit {
  std::vector<double> values;
  std::int64_t nodes = 0;  // per axis
  std::array<double, 3> origin{};
  double cell = 0;
  double isovalue = 0;
  std::size_t iterations = 0;
};
DenseImplicit screened_poisson_dense(const double* xyz, const double* normals, std::size_t n,
                                     const ScreenedPoissonOptions& options);

}  // namespace shapekit::poisson
