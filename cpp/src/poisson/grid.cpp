// Reading the levels' functions: trilinear stencils, evaluation across levels, the isovalue,
// the samples' distance to a level's surface, and the smoothing of the finest level.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "poisson/detail.hpp"

namespace shapekit::poisson::detail {

Stencil stencil_at(const double g[3], std::int64_t cells) {
  Stencil s;
  double t[3];
  for (int a = 0; a < 3; ++a) {
    s.cell[a] = std::clamp<std::int64_t>(std::int64_t(std::floor(g[a])), 0, cells - 1);
    t[a] = g[a] - double(s.cell[a]);
  }
  for (int c = 0; c < 8; ++c) {
    double f[3];
    for (int a = 0; a < 3; ++a) f[a] = (c >> a & 1) ? t[a] : 1 - t[a];
    s.weight[c] = f[0] * f[1] * f[2];
  }
  return s;
}

double evaluate(const std::vector<Level>& levels, std::size_t l, double gx, double gy, double gz) {
  for (;; --l) {
    const Level& level = levels[l];
    const double g[3] = {gx, gy, gz};
    const Stencil s = stencil_at(g, level.cells);
    double sum = 0;
    bool complete = true;
    for (int c = 0; c < 8 && complete; ++c) {
      const std::int64_t slot =
          level.node_map.slot(s.cell[0] + (c & 1), s.cell[1] + (c >> 1 & 1), s.cell[2] + (c >> 2 & 1));
      complete = slot >= 0 && level.kind[std::size_t(slot)] != kAbsent;
      if (complete) sum += s.weight[c] * level.value[std::size_t(slot)];
    }
    if (complete || l == 0) return sum;
    gx *= 0.5, gy *= 0.5, gz *= 0.5;
  }
}

// The a-weighted mean of the last level's function over the samples (the isovalue).
// O(samples x levels) lookups at worst.
double mean_at_samples(const std::vector<Level>& levels, const Samples& s, int finest) {
  const double to_top = std::ldexp(1.0, levels.back().depth - finest);
  const Sums weighted = sums(s.size(), [&](std::size_t i) {
    return Sums{s.area[i] * evaluate(levels, levels.size() - 1, s.g[3 * i] * to_top, s.g[3 * i + 1] * to_top,
                                     s.g[3 * i + 2] * to_top),
                s.area[i]};
  });
  return weighted[0] / weighted[1];
}

// The median distance of the samples to the last level's surface f = isovalue, to first order
// |f(p_s) - isovalue| / |grad f(p_s)|, in that level's cells; over the samples whose cell has all
// 8 corners on that level (+inf if none). O(samples).
double median_sample_distance(const Level& level, const Samples& s, int finest, double isovalue) {
  const double to_level = std::ldexp(1.0, level.depth - finest);
  std::vector<double> distance(s.size());
  tbb::parallel_for(std::size_t(0), s.size(), [&](std::size_t i) {
    if (i % 1024 == 0) interruption_point();
    const double g[3] = {s.g[3 * i] * to_level, s.g[3 * i + 1] * to_level, s.g[3 * i + 2] * to_level};
    const Stencil st = stencil_at(g, level.cells);
    double t[3], corner[8];
    for (int a = 0; a < 3; ++a) t[a] = g[a] - double(st.cell[a]);
    distance[i] = std::numeric_limits<double>::infinity();
    for (int c = 0; c < 8; ++c) {
      const std::int64_t slot =
          level.node_map.slot(st.cell[0] + (c & 1), st.cell[1] + (c >> 1 & 1), st.cell[2] + (c >> 2 & 1));
      if (slot < 0 || level.kind[std::size_t(slot)] == kAbsent) return;
      corner[c] = level.value[std::size_t(slot)];
    }
    double f = 0, gradient[3] = {0, 0, 0};
    for (int c = 0; c < 8; ++c) {
      f += st.weight[c] * corner[c];
      for (int a = 0; a < 3; ++a) {
        double w = (c >> a & 1) ? 1.0 : -1.0;  // d/dt_a of the corner's weight
        for (int b = 0; b < 3; ++b)
          if (b != a) w *= (c >> b & 1) ? t[b] : 1 - t[b];
        gradient[a] += w * corner[c];
      }
    }
    const double norm = std::sqrt(gradient[0] * gradient[0] + gradient[1] * gradient[1] + gradient[2] * gradient[2]);
    if (norm > 0) distance[i] = std::abs(f - isovalue) / norm;
  });
  std::nth_element(distance.begin(), distance.begin() + std::ptrdiff_t(s.size() / 2), distance.end());
  return distance[s.size() / 2];
}

// `passes` times per axis, f_i <- f_i / 2 + (f_(i-1) + f_(i+1)) / 4 at the level's unknown nodes
// whose two neighbours along that axis are on the level (the fixed nodes and the cube's faces
// keep their values): a low-pass filter against the noise the solve fitted. O(passes x slots).
void smooth(Level& level, int passes) {
  const BrickMap& nodes = level.node_map;
  std::vector<double> next;
  for (int pass = 0; pass < 3 * passes; ++pass) {
    const int axis = pass % 3;
    next = level.value;
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, nodes.slots(), 4096), [&](const auto& range) {
      interruption_point();
      for (std::int64_t slot = range.begin(); slot != range.end(); ++slot) {
        if (level.kind[std::size_t(slot)] != kUnknown) continue;
        const Site p = nodes.site(slot);
        int step[3] = {0, 0, 0};
        step[axis] = 1;
        const std::int64_t up = nodes.neighbour(slot, p, step[0], step[1], step[2]);
        const std::int64_t down = nodes.neighbour(slot, p, -step[0], -step[1], -step[2]);
        if (up < 0 || down < 0 || level.kind[std::size_t(up)] == kAbsent || level.kind[std::size_t(down)] == kAbsent)
          continue;
        next[std::size_t(slot)] = 0.5 * level.value[std::size_t(slot)] +
                                  0.25 * (level.value[std::size_t(up)] + level.value[std::size_t(down)]);
      }
    });
    level.value.swap(next);
  }
}

}  // namespace shapekit::poisson::detail
