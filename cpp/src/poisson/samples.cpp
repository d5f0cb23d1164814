// The samples of the screened Poisson solve: option checks, positions in finest cell units
// sorted by Morton code, unit normals, densities and area weights.
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "io/detail.hpp"
#include "morton.hpp"
#include "poisson/detail.hpp"
#include "shapekit/error.hpp"

namespace shapekit::poisson::detail {

void check_options(const ScreenedPoissonOptions& o) {
  if (o.depth < 1 || o.depth > 10)
    throw InvalidInput("screened Poisson: depth must be 1 to 10, got " + std::to_string(o.depth));
  if (!std::isfinite(o.screening) || o.screening < 0)
    throw InvalidInput("screened Poisson: screening must be finite and >= 0, got " +
                       io::detail::format_double(o.screening));
  if (!std::isfinite(o.scale) || o.scale < 1)
    throw InvalidInput("screened Poisson: scale must be finite and >= 1, got " + io::detail::format_double(o.scale));
  if (!std::isfinite(o.samples_per_node) || o.samples_per_node < 0)
    throw InvalidInput("screened Poisson: samples_per_node must be finite and >= 0, got " +
                       io::detail::format_double(o.samples_per_node));
  if (o.smoothing < 0 || o.smoothing > 16)
    throw InvalidInput("screened Poisson: smoothing must be 0 to 16 passes, got " + std::to_string(o.smoothing));
  if (std::isnan(o.noise_cells) || o.noise_cells < 0)
    throw InvalidInput("screened Poisson: noise_cells must be >= 0 (inf: never stop for noise), got " +
                       io::detail::format_double(o.noise_cells));
  if (o.full_depth < 0 || o.band_cells < 1 || o.band_cells > 16 || o.band_iterations < 0 || !(o.tolerance > 0))
    throw InvalidInput(
        "screened Poisson: full_depth >= 0, band_cells 1 to 16, band_iterations >= 0 and "
        "tolerance > 0 are required");
}

// Positions in finest cell units, unit normals, the density of each sample (tent-splatted counts
// on a coarser grid of cubes of side H) and area weights a_s = (2/3) H^2 / count (2/3 H^2: the
// expected tent-weighted area of a plane per node).
Samples prepare_samples(const double* xyz, const double* normals, std::size_t n, const ScreenedPoissonOptions& o,
                        std::array<double, 3>& origin, double& side) {
  if (n < 4) throw InvalidInput("screened Poisson needs at least 4 points, got " + std::to_string(n));
  std::array<double, 3> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  Samples samples;
  samples.normal.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    double length2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double x = xyz[3 * i + a], v = normals[3 * i + a];
      if (!std::isfinite(x))
        throw InvalidInput("screened Poisson: point " + std::to_string(i) + " has a non-finite coordinate " +
                           io::detail::format_double(x));
      if (!std::isfinite(v)) throw InvalidInput("screened Poisson: normal " + std::to_string(i) + " is not finite");
      lo[a] = std::min(lo[a], x);
      hi[a] = std::max(hi[a], x);
      length2 += v * v;
    }
    if (!(length2 > 0)) throw InvalidInput("screened Poisson: normal " + std::to_string(i) + " is zero");
    const double inv = 1 / std::sqrt(length2);
    for (int a = 0; a < 3; ++a) samples.normal[3 * i + a] = normals[3 * i + a] * inv;
  }
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  if (!(extent > 0)) throw InvalidInput("screened Poisson: all points are equal");
  side = o.scale * extent;
  for (int a = 0; a < 3; ++a) origin[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * side;
  const std::int64_t cells = std::int64_t(1) << o.depth;
  const double h = side / double(cells);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    std::uint64_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const auto c = std::uint64_t(
          std::clamp<std::int64_t>(std::int64_t(std::floor((xyz[3 * i + a] - origin[a]) / h)), 0, cells - 1));
      code |= shapekit::detail::spread_bits_by_3(c) << (2 - a);
    }
    order[i] = {code, std::uint32_t(i)};
  });
  tbb::parallel_sort(order.begin(), order.end());  // O(n log n)
  samples.g.resize(3 * n);
  samples.morton.resize(n);
  std::vector<double> unsorted_normals = std::move(samples.normal);
  samples.normal.resize(3 * n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t s) {
    const std::size_t i = order[s].second;
    samples.morton[s] = order[s].first;
    for (int a = 0; a < 3; ++a) {
      samples.g[3 * s + a] = (xyz[3 * i + a] - origin[a]) / h;
      samples.normal[3 * s + a] = unsorted_normals[3 * i + a];
    }
  });

  // Tent-splatted counts at one depth, read back at the samples. O(n + (2^depth + 1)^3).
  auto density = [&](int depth) {
    const std::int64_t dcells = std::int64_t(1) << depth, dnodes = dcells + 1;
    const double to_density = std::ldexp(1.0, depth - o.depth);
    std::vector<double> splat(std::size_t(dnodes * dnodes * dnodes), 0.0);
    auto node = [&](const Stencil& st, int c) {
      return std::size_t(((st.cell[0] + (c & 1)) * dnodes + st.cell[1] + (c >> 1 & 1)) * dnodes + st.cell[2] +
                         (c >> 2 & 1));
    };
    auto density_stencil = [&](std::size_t s) {
      const double g[3] = {samples.g[3 * s] * to_density, samples.g[3 * s + 1] * to_density,
                           samples.g[3 * s + 2] * to_density};
      return stencil_at(g, dcells);
    };
    for (std::size_t s = 0; s < n; ++s) {  // O(n), sequential: scattered adds
      const Stencil st = density_stencil(s);
      for (int c = 0; c < 8; ++c) splat[node(st, c)] += st.weight[c];
    }
    std::vector<double> count(n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t s) {
      const Stencil st = density_stencil(s);
      for (int c = 0; c < 8; ++c) count[s] += st.weight[c] * splat[node(st, c)];
    });
    return count;
  };
  // Two levels coarser than the finest (the kernel depth of Kazhdan's code), coarser still until
  // the median sample sees kDensityCount others: weights from fewer are mostly noise.
  constexpr double kDensityCount = 8;
  for (samples.density_depth = std::max(0, o.depth - 2);; --samples.density_depth) {
    samples.count = density(samples.density_depth);
    std::vector<double> sorted = samples.count;
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(n / 2), sorted.end());
    if (samples.density_depth == 0 || sorted[n / 2] >= kDensityCount) break;
  }
  samples.area.resize(n);
  const double big_h = side / double(std::int64_t(1) << samples.density_depth);
  for (std::size_t s = 0; s < n; ++s) samples.area[s] = (2.0 / 3.0) * big_h * big_h / samples.count[s];
  if (!o.density_weights) {
    double total = 0;
    for (double a : samples.area) total += a;
    std::fill(samples.area.begin(), samples.area.end(), total / double(n));
  }
  return samples;
}

}  // namespace shapekit::poisson::detail
