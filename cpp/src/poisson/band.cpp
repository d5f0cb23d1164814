// The band of cells each level of the cascade is solved on, the nodes of those cells, their
// kinds (unknown or fixed) and their values prolonged from the coarser level.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "poisson/detail.hpp"

namespace shapekit::poisson::detail {

// Which cells of level d are solved: all of them up to full_depth, else the cells holding a sample
// dense enough at this level, dilated by band_cells; false if none. O(active cells x (2 band_cells
// + 1)^3).
bool mark_band(Level& level, const Samples& samples, const ScreenedPoissonOptions& options, int finest) {
  const std::int64_t cells = level.cells;
  BrickMap& map = level.cell_map;
  if (level.depth <= options.full_depth) {
    for (std::int64_t bi = 0; bi < map.bricks_per_axis(); ++bi)
      for (std::int64_t bj = 0; bj < map.bricks_per_axis(); ++bj)
        for (std::int64_t bk = 0; bk < map.bricks_per_axis(); ++bk) map.allocate_brick(bi, bj, bk);
    level.band.assign(std::size_t(map.slots()), 0);
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, map.slots(), 4096), [&](const auto& range) {
      interruption_point();
      for (std::int64_t s = range.begin(); s != range.end(); ++s) {
        const Site c = map.site(s);
        level.band[std::size_t(s)] = map.in_range(c[0], c[1], c[2]);
      }
    });
    return true;
  }
  const double to_level = std::ldexp(1.0, level.depth - finest);
  const double density_scale = std::ldexp(1.0, 2 * (samples.density_depth - level.depth));
  // The distinct cells of the dense samples: runs of equal Morton prefixes. O(samples).
  const int shift = 3 * (finest - level.depth);
  std::vector<Site> active;
  std::uint64_t last = std::numeric_limits<std::uint64_t>::max();
  std::size_t dense = 0;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    if (samples.count[s] * density_scale < options.samples_per_node) continue;
    ++dense;
    if (samples.morton[s] >> shift == last) continue;
    last = samples.morton[s] >> shift;
    Site c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp<std::int64_t>(std::int64_t(std::floor(samples.g[3 * s + a] * to_level)), 0, cells - 1);
    active.push_back(c);
  }
  // Refined patches among unrefined ones leave seams where the finer solution meets the coarser
  // one; a level is refined only if most samples are dense enough (so the even sampling of a
  // mesh stops at one depth, the sparse parts of an uneven scan stay coarser).
  if (2 * dense < samples.size()) active.clear();
  const std::int64_t r = options.band_cells;
  for (const Site& c : active)  // every brick the dilated cell overlaps (2^3 for r < 4)
    for (std::int64_t bi = (c[0] - r) >> 3; bi <= (c[0] + r) >> 3; ++bi)
      for (std::int64_t bj = (c[1] - r) >> 3; bj <= (c[1] + r) >> 3; ++bj)
        for (std::int64_t bk = (c[2] - r) >> 3; bk <= (c[2] + r) >> 3; ++bk) map.allocate_brick(bi, bj, bk);
  level.band.assign(std::size_t(map.slots()), 0);
  tbb::parallel_for(std::size_t(0), active.size(), [&](std::size_t a) {
    interruption_point();
    const Site& c = active[a];
    const std::int64_t k0 = std::max<std::int64_t>(c[2] - r, 0), k1 = std::min(c[2] + r, cells - 1);
    for (std::int64_t i = c[0] - r; i <= c[0] + r; ++i)
      for (std::int64_t j = c[1] - r; j <= c[1] + r; ++j)
        for (std::int64_t k = k0; k <= k1;) {  // runs of k within one brick: one lookup each
          const std::int64_t s = map.slot(i, j, k);
          const std::int64_t run = std::min(k1 + 1, (k | 7) + 1) - k;
          if (s >= 0)
            for (std::int64_t t = 0; t < run; ++t)
              __atomic_store_n(&level.band[std::size_t(s + t)], std::uint8_t(1), __ATOMIC_RELAXED);
          k += run;
        }
  });
  return !active.empty();
}

namespace {

bool is_band(const Level& level, std::int64_t i, std::int64_t j, std::int64_t k) {
  const std::int64_t s = level.cell_map.slot(i, j, k);
  return s >= 0 && level.band[std::size_t(s)];
}

// The coarser level's function at node n of the finest level: the mean of the 1, 2, 4 or 8
// coarser nodes around n / 2 (by its coordinates' parities), else through evaluate.
double prolong(const std::vector<Level>& levels, const Site& n) {
  const Level& coarse = levels[levels.size() - 2];
  double sum = 0;
  int count = 0;
  for (int c = 0; c < 8; ++c) {
    if (((c & 1) && !(n[0] & 1)) || ((c & 2) && !(n[1] & 1)) || ((c & 4) && !(n[2] & 1))) continue;
    const std::int64_t slot =
        coarse.node_map.slot((n[0] >> 1) + (c & 1), (n[1] >> 1) + (c >> 1 & 1), (n[2] >> 1) + (c >> 2 & 1));
    if (slot < 0 || coarse.kind[std::size_t(slot)] == kAbsent)
      return evaluate(levels, levels.size() - 2, 0.5 * double(n[0]), 0.5 * double(n[1]), 0.5 * double(n[2]));
    sum += coarse.value[std::size_t(slot)];
    ++count;
  }
  return sum / count;
}

}  // namespace

// Nodes of the band cells, their kinds and their values prolonged from the coarser level.
void classify_nodes(std::vector<Level>& levels) {
  Level& level = levels.back();
  BrickMap& nodes = level.node_map;
  // Node brick b holds the corners of cell bricks b - (0/1, 0/1, 0/1).
  for (const Site& b : level.cell_map.brick_coords())
    for (int corner = 0; corner < 8; ++corner)
      nodes.allocate_brick(b[0] + (corner & 1), b[1] + (corner >> 1 & 1), b[2] + (corner >> 2 & 1));
  level.kind.assign(std::size_t(nodes.slots()), kAbsent);
  interruption_point();
  level.value.assign(std::size_t(nodes.slots()), 0.0);
  interruption_point();
  const bool coarsest = levels.size() == 1;
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, nodes.slots(), 512), [&](const auto& range) {
    interruption_point();
    for (std::int64_t s = range.begin(); s != range.end(); ++s) {
      const Site n = nodes.site(s);
      if (!nodes.in_range(n[0], n[1], n[2])) continue;
      int in_cube = 0, in_band = 0;
      const std::int64_t cell = level.cell_map.slot(n[0], n[1], n[2]);
      if (cell >= 0 && (n[0] & 7) && (n[1] & 7) && (n[2] & 7)) {
        // The 8 cells around an inner node of a brick lie in the cell brick of the same index.
        in_cube = 8;
        for (int c = 0; c < 8; ++c)
          in_band += level.band[std::size_t(cell - (c & 1) * 64 - (c >> 1 & 1) * 8 - (c >> 2 & 1))];
      } else {
        for (int c = 0; c < 8; ++c) {
          const std::int64_t i = n[0] - (c & 1), j = n[1] - (c >> 1 & 1), k = n[2] - (c >> 2 & 1);
          if (!level.cell_map.in_range(i, j, k)) continue;
          ++in_cube;
          in_band += is_band(level, i, j, k);
        }
      }
      if (in_band == 0) continue;
      level.kind[std::size_t(s)] = in_band == in_cube ? kUnknown : kFixed;
      if (!coarsest) level.value[std::size_t(s)] = prolong(levels, n);
    }
  });
}

}  // namespace shapekit::poisson::detail
