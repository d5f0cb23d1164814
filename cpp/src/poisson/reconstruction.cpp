// Screened Poisson surface reconstruction (see shapekit/poisson_reconstruction.hpp): the solve,
// then marching cubes of the finest level solved; and the dense implicit function.
#include <algorithm>
#include <cmath>
#include <string>

#include "poisson/detail.hpp"
#include "shapekit/error.hpp"

namespace shapekit::poisson {

using namespace detail;

ScreenedPoissonResult screened_poisson(const double* xyz, const double* normals, std::size_t n,
                                       const ScreenedPoissonOptions& options) {
  Solution sol = [&] {
    ProgressStage solving(0.0, 0.8);  // then the contouring
    return solve(xyz, normals, n, options);
  }();
  PhaseClock clock;
  // Marching cubes over the cells of the finest level solved anywhere (sparse samples refine
  // less deep) and one layer outside the cube, where the function is taken as far above the
  // isovalue: every surface is closed, capped at the cube if it reaches it.
  const std::vector<Level>& levels = sol.levels;
  const std::size_t top = levels.size() - 1;
  const Level& finest = levels[top];
  const std::int64_t cells = finest.cells;
  const std::int64_t blocks = (cells + 2 + kContourBlock - 1) / kContourBlock;
  const double to_top = std::ldexp(1.0, finest.depth - options.depth);
  const double iso = sol.isovalue;
  auto sample = [&](const std::array<std::int64_t, 3>& b, float* values) {
    constexpr int kCorners = kContourBlock + 1;
    for (int i = 0; i < kCorners; ++i)
      for (int j = 0; j < kCorners; ++j)
        for (int k = 0; k < kCorners; ++k) {
          const std::int64_t g[3] = {b[0] * kContourBlock - 1 + i, b[1] * kContourBlock - 1 + j,
                                     b[2] * kContourBlock - 1 + k};
          float v = 1e30f;
          if (finest.node_map.in_range(g[0], g[1], g[2])) {
            const std::int64_t slot = finest.node_map.slot(g[0], g[1], g[2]);
            const double f = slot >= 0 && finest.kind[std::size_t(slot)] != kAbsent
                                 ? finest.value[std::size_t(slot)]
                                 : evaluate(levels, top, double(g[0]), double(g[1]), double(g[2]));
            v = float(f - iso);
          }
          values[(i * kCorners + j) * kCorners + k] = v;
        }
  };
  std::vector<std::array<std::int64_t, 3>> seeds(sol.samples.size());
  for (std::size_t s = 0; s < seeds.size(); ++s)
    for (int a = 0; a < 3; ++a)
      seeds[s][a] =
          (std::clamp<std::int64_t>(std::int64_t(std::floor(sol.samples.g[3 * s + a] * to_top)), 0, cells - 1) + 1) /
          kContourBlock;
  ScreenedPoissonResult result;
  const double h = sol.side / double(cells);
  result.surface =
      contour_blocks(sample, std::move(seeds), {blocks, blocks, blocks}, {-1, -1, -1}, 0.0f, h, sol.origin);
  double contouring = 0;
  clock.add(contouring);
  if (result.surface.triangles.empty())
    throw InvalidInput(
        "screened Poisson: the implicit function has no level set near the points "
        "(check that the normals are oriented consistently)");
  result.seconds = {{"density", sol.density_seconds},
                    {"system", sol.system_seconds},
                    {"solve", sol.solve_seconds},
                    {"contouring", contouring}};
  result.isovalue = iso;
  result.unknowns = std::move(sol.unknowns);
  result.iterations = std::move(sol.iterations);
  return result;
}

DenseImplicit screened_poisson_dense(const double* xyz, const double* normals, std::size_t n,
                                     const ScreenedPoissonOptions& options) {
  if (options.depth > options.full_depth || options.depth > 7)
    throw InvalidInput("screened_poisson_dense: depth " + std::to_string(options.depth) +
                       " must be at most full_depth and 7");
  Solution sol = solve(xyz, normals, n, options);
  const Level& level = sol.levels.back();
  DenseImplicit out;
  out.nodes = level.cells + 1;
  out.origin = sol.origin;
  out.cell = level.h;
  out.isovalue = sol.isovalue;
  out.iterations = sol.iterations.back();
  out.values.resize(std::size_t(out.nodes * out.nodes * out.nodes));
  for (std::int64_t i = 0; i < out.nodes; ++i)
    for (std::int64_t j = 0; j < out.nodes; ++j)
      for (std::int64_t k = 0; k < out.nodes; ++k)
        out.values[std::size_t((i * out.nodes + j) * out.nodes + k)] =
            level.value[std::size_t(level.node_map.slot(i, j, k))];
  return out;
}

}  // namespace shapekit::poisson
