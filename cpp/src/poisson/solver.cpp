// The solve: Jacobi-preconditioned conjugate gradients on one level's system, and the cascade
// from the coarsest level to the finest (or to where the samples' noise stops it).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "poisson/detail.hpp"

namespace shapekit::poisson::detail {

namespace {

// y = A x on the unknowns (x = 0 on the fixed nodes); returns x . y. O(unknowns + 64 sample cells).
double apply(const System& sys, const std::vector<double>& x, std::vector<double>& y, std::vector<double>& cell_terms) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sys.cells.size(), 1024), [&](const auto& r) {
    interruption_point();
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      const SampleCell& cell = sys.cells[c];
      double xs[8];
      for (int k = 0; k < 8; ++k) xs[k] = cell.unknown[k] >= 0 ? x[std::size_t(cell.unknown[k])] : 0.0;
      for (int k = 0; k < 8; ++k) {
        double sum = 0;
        for (int l = 0; l < 8; ++l) sum += double(cell.screening[packed(k, l)]) * xs[l];
        cell_terms[c * 8 + std::size_t(k)] = sum;
      }
    }
  });
  return sums(x.size(), [&](std::size_t u) {
    double sum = double(sys.degree[u]) * x[u];
    for (int d = 0; d < 6; ++d) {
      const std::int32_t v = sys.neighbour[6 * u + std::size_t(d)];
      if (v >= 0) sum -= x[std::size_t(v)];
    }
    double screen = 0;
    for (std::int32_t i = sys.incidence_offsets[u]; i < sys.incidence_offsets[u + 1]; ++i)
      screen += cell_terms[std::size_t(sys.incidence[std::size_t(i)])];
    y[u] = sum + sys.sigma * screen;
    return Sums{x[u] * y[u], 0};
  })[0];
}

// Jacobi-preconditioned conjugate gradients on A delta = residual from delta = 0, stopping at
// |r| <= tolerance |rhs| or after max_iterations. Three passes over the unknowns per iteration
// (A p with p . A p; x, r with r . z and r . r; p), z = r / diagonal never stored.
// O(iterations x apply).
std::vector<double> conjugate_gradients(const System& sys, std::size_t max_iterations, double tolerance,
                                        std::size_t& iterations) {
  const std::size_t n = sys.unknown_slot.size();
  std::vector<double> x(n, 0.0), r = sys.residual;
  interruption_point();
  std::vector<double> p(n), q(n);
  interruption_point();
  std::vector<double> cell_terms(sys.cells.size() * 8);
  Sums rz_rr = sums(n, [&](std::size_t i) {
    p[i] = r[i] / sys.diagonal[i];
    return Sums{r[i] * p[i], r[i] * r[i]};
  });
  const double stop = tolerance * sys.rhs_norm, start = std::sqrt(rz_rr[1]);
  iterations = 0;
  while (iterations < max_iterations && std::sqrt(rz_rr[1]) > stop) {
    // Progress: the residual's way down to the tolerance on a log scale, or the iterations used.
    report_progress(std::max(double(iterations) / double(max_iterations),
                             std::log(start / std::sqrt(rz_rr[1])) / std::log(start / stop)));
    interruption_point();
    const double pq = apply(sys, p, q, cell_terms);
    if (!(pq > 0)) break;
    const double alpha = rz_rr[0] / pq;
    const Sums next = sums(n, [&](std::size_t i) {
      x[i] += alpha * p[i];
      r[i] -= alpha * q[i];
      return Sums{r[i] * r[i] / sys.diagonal[i], r[i] * r[i]};
    });
    const double beta = next[0] / rz_rr[0];
    rz_rr = next;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const auto& range) {
      interruption_point();
      for (std::size_t i = range.begin(); i != range.end(); ++i) p[i] = r[i] / sys.diagonal[i] + beta * p[i];
    });
    ++iterations;
  }
  return x;
}

}  // namespace

Solution solve(const double* xyz, const double* normals, std::size_t n, const ScreenedPoissonOptions& options) {
  check_options(options);
  Solution sol;
  PhaseClock clock;
  {
    ProgressStage density(0.0, 0.05);
    sol.samples = prepare_samples(xyz, normals, n, options, sol.origin, sol.side);
  }
  clock.add(sol.density_seconds);
  const int finest = options.depth;
  const int full = std::min(finest, options.full_depth);
  // Progress: level d of the cascade is weighted 4^d (a band of cells around a surface).
  const int coarsest = std::max(0, full - 2);
  auto done_before = [&](int d) {
    return 0.05 + 0.95 * (std::pow(4.0, d - coarsest) - 1.0) / (std::pow(4.0, finest - coarsest + 1) - 1.0);
  };
  for (int d = coarsest; d <= finest; ++d) {
    ProgressStage level_stage(done_before(d), done_before(d + 1));
    sol.levels.emplace_back(d, sol.side);
    Level& level = sol.levels.back();
    if (!mark_band(level, sol.samples, options, finest)) {  // the finer levels would be empty too
      sol.levels.pop_back();
      break;
    }
    classify_nodes(sol.levels);
    const System sys = assemble(level, sol.samples, options, finest);
    clock.add(sol.system_seconds);
    std::size_t iterations = 0;
    ProgressStage solving(0.3, 1.0);  // after the set-up
    const std::vector<double> delta =
        conjugate_gradients(sys, d <= full ? std::size_t(20000) : std::size_t(options.band_iterations),
                            d == finest ? std::min(options.tolerance, 1e-10) : options.tolerance, iterations);
    tbb::parallel_for(std::size_t(0), delta.size(),
                      [&](std::size_t u) { level.value[std::size_t(sys.unknown_slot[u])] += delta[u]; });
    sol.unknowns.push_back(sys.unknown_slot.size());
    sol.iterations.push_back(iterations);
    // Noise the finer grid would fit: the samples lie farther from this level's surface than
    // noise_cells of the finer cells (their scatter, not detail the finer level could resolve).
    const bool noisy =
        d >= full && d < finest && std::isfinite(options.noise_cells) &&
        2 * median_sample_distance(level, sol.samples, finest, mean_at_samples(sol.levels, sol.samples, finest)) >
            options.noise_cells;
    clock.add(sol.solve_seconds);
    if (noisy) break;
  }
  smooth(sol.levels.back(), options.smoothing);
  sol.isovalue = mean_at_samples(sol.levels, sol.samples, finest);  // the cascade may stop early
  clock.add(sol.solve_seconds);
  return sol;
}

}  // namespace shapekit::poisson::detail
