// Screened Poisson surface reconstruction: sample weights, nested band grids, cascadic
// conjugate gradients, marching cubes of the finest level. Past 800 lines for a reason: one
// pipeline whose stages (band marking, assembly, the cascadic solver, extraction) are functions
// over the Level and System types defined at its top, in the order they run.
#include "shapekit/poisson_reconstruction.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "io/detail.hpp"
#include "morton.hpp"
#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"

namespace shapekit::poisson {
namespace {

using Site = std::array<std::int64_t, 3>;

// Sites (i, j, k) of [0, n)^3 stored in bricks of 8^3 allocated on demand: a site's slot is
// brick * 512 + its offset in the brick, so neighbouring sites share cache lines. The brick
// table is dense ((n / 8)^3 entries), the storage grows with the allocated bricks only.
class BrickMap {
 public:
  static constexpr std::int64_t kSide = 8, kSize = 512;
  explicit BrickMap(std::int64_t n) : n_(n), nb_((n + kSide - 1) / kSide), table_(std::size_t(nb_ * nb_ * nb_), -1) {}

  std::int64_t bricks_per_axis() const { return nb_; }
  std::int64_t slots() const { return std::int64_t(coords_.size()) * kSize; }
  bool in_range(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < n_ && j < n_ && k < n_;
  }
  // Not thread safe.
  void allocate_brick(std::int64_t bi, std::int64_t bj, std::int64_t bk) {
    if (bi < 0 || bj < 0 || bk < 0 || bi >= nb_ || bj >= nb_ || bk >= nb_) return;
    std::int32_t& b = table_[std::size_t((bi * nb_ + bj) * nb_ + bk)];
    if (b < 0) {
      b = std::int32_t(coords_.size());
      coords_.push_back({bi, bj, bk});
    }
  }
  std::int64_t slot(std::int64_t i, std::int64_t j, std::int64_t k) const {
    if (!in_range(i, j, k)) return -1;
    const std::int32_t b = table_[std::size_t(((i >> 3) * nb_ + (j >> 3)) * nb_ + (k >> 3))];
    if (b < 0) return -1;
    return std::int64_t(b) * kSize + ((i & 7) << 6 | (j & 7) << 3 | (k & 7));
  }
  // The slot of site + (di, dj, dk) (each -1, 0 or 1) given the site's slot: an offset within the
  // brick, a table lookup across its faces; -1 if absent or outside.
  std::int64_t neighbour(std::int64_t slot, const Site& site, int di, int dj, int dk) const {
    const std::int64_t l = slot & 511;
    const std::int64_t li = (l >> 6) + di, lj = (l >> 3 & 7) + dj, lk = (l & 7) + dk;
    if ((li | lj | lk) >= 0 && (li | lj | lk) < 8)
      return in_range(site[0] + di, site[1] + dj, site[2] + dk) ? slot + di * 64 + dj * 8 + dk : -1;
    return this->slot(site[0] + di, site[1] + dj, site[2] + dk);
  }
  // The site of a slot (possibly outside [0, n)^3 in a brick straddling the end).
  Site site(std::int64_t slot) const {
    const Site& c = coords_[std::size_t(slot >> 9)];
    const std::int64_t l = slot & 511;
    return {c[0] * kSide + (l >> 6), c[1] * kSide + (l >> 3 & 7), c[2] * kSide + (l & 7)};
  }
  const std::vector<Site>& brick_coords() const { return coords_; }

 private:
  std::int64_t n_, nb_;
  std::vector<std::int32_t> table_;
  std::vector<Site> coords_;
};

enum NodeKind : std::uint8_t { kAbsent = 0, kFixed = 1, kUnknown = 2 };

// One level of the cascade: 2^depth cells per axis, the band of cells it is solved on, the nodes
// of those cells (unknown when all their cells are in the band, else fixed at the coarser
// level's values) and the function's value at each node.
struct Level {
  int depth;
  std::int64_t cells;
  double h;
  BrickMap cell_map, node_map;
  std::vector<std::uint8_t> band;  // per cell slot
  std::vector<std::uint8_t> kind;  // per node slot
  std::vector<double> value;       // per node slot
  Level(int d, double side)
      : depth(d),
        cells(std::int64_t(1) << d),
        h(side / double(std::int64_t(1) << d)),
        cell_map(cells),
        node_map(cells + 1) {}
};

struct Samples {
  std::vector<double> g;       // positions in finest-level cell units, 3 per sample
  std::vector<double> normal;  // unit, 3 per sample
  std::vector<double> area;    // a_s, world units^2
  std::vector<double> count;   // samples per cube of the density level, around the sample
  // Morton code of each sample's finest cell, ascending (the samples are sorted by it), so the
  // samples of any coarser cell are a contiguous run: code >> 3 (finest - depth).
  std::vector<std::uint64_t> morton;
  int density_depth = 0;
  std::size_t size() const { return area.size(); }
};

// Trilinear weights of the 8 corners (corner c at offset (c & 1, c >> 1 & 1, c >> 2 & 1)) of the
// cell holding g (clamped into [0, cells)).
struct Stencil {
  std::int64_t cell[3];
  double weight[8];
};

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

// The function at g (level-l cell units): trilinear on the finest level whose cell holding g
// has all its corners; the coarsest level has every node. O(levels) lookups at worst.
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

// A cell holding samples: its corners and the samples' screening matrix sum_s a_s phi phi^T
// (packed upper triangle) and the normals splatted to its corners, sum_s a_s n_s phi_c(p_s).
struct SampleCell {
  std::int64_t slot[8];
  std::int32_t unknown[8];
  float screening[36];
  double splat[8][3];
};

constexpr int packed(int k, int l) { return k <= l ? k * 8 - k * (k - 1) / 2 + (l - k) : packed(l, k); }

// The sparse system of one level on its unknowns: A = L + sigma S, 7-point Laplacian with the
// Neumann condition (a node's degree counts its neighbours inside the cube), rows over the
// unknowns, the fixed nodes' values moved to the right-hand side.
struct System {
  std::vector<std::int64_t> unknown_slot;
  std::vector<std::int32_t> neighbour;  // 6 per unknown, -1 for fixed or outside the cube
  std::vector<std::uint8_t> degree;
  std::vector<double> diagonal;
  std::vector<double> residual;  // of the prolonged values
  std::vector<SampleCell> cells;
  std::vector<std::int32_t> incidence_offsets, incidence;  // per unknown: its (cell * 8 + corner)
  double sigma = 0;
  double rhs_norm = 0;
};

// Sums of f(i) over [0, n) in a fixed partition (the same result on any number of threads).
// Like every loop over cells, nodes or samples here, it polls for Ctrl-C once per chunk: the
// calling thread sees the signal only at its own interruption points, within ~1 ms of work.
// The arrays per node slot reach hundreds of megabytes (a tenth of a second of page faults
// each): there is a poll between their allocations too.
using Sums = std::array<double, 2>;
template <class F>
Sums sums(std::size_t n, F&& f) {
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, n, 4096), Sums{0, 0},
      [&](const tbb::blocked_range<std::size_t>& r, Sums acc) {
        interruption_point();
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const Sums v = f(i);
          acc[0] += v[0], acc[1] += v[1];
        }
        return acc;
      },
      [](Sums a, const Sums& b) {
        return Sums{a[0] + b[0], a[1] + b[1]};
      });
}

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

// The unknowns, their neighbours, the sample cells and the residual of the current values.
// O(node slots + samples + 27 unknowns).
System assemble(const Level& level, const Samples& samples, const ScreenedPoissonOptions& options, int finest) {
  System sys;
  const BrickMap& nodes = level.node_map;
  const std::size_t n_slots = std::size_t(nodes.slots());
  std::vector<std::int32_t> unknown_of(n_slots, -1);
  for (std::size_t s = 0; s < n_slots; ++s) {
    if (s % 65536 == 0) interruption_point();
    if (level.kind[s] == kUnknown) {
      unknown_of[s] = std::int32_t(sys.unknown_slot.size());
      sys.unknown_slot.push_back(std::int64_t(s));
    }
  }
  const std::size_t n = sys.unknown_slot.size();
  sys.sigma = options.screening / (level.h * level.h);

  // Samples grouped by their cell of this level (runs of equal Morton prefixes), kept when that
  // cell is in the band. O(samples).
  const double to_level = std::ldexp(1.0, level.depth - finest);
  const int shift = 3 * (finest - level.depth);
  std::vector<std::size_t> starts, ends;
  for (std::size_t s = 0; s < samples.size();) {
    std::size_t e = s + 1;
    while (e < samples.size() && samples.morton[e] >> shift == samples.morton[s] >> shift) ++e;
    std::int64_t c[3];
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp<std::int64_t>(std::int64_t(std::floor(samples.g[3 * s + a] * to_level)), 0, level.cells - 1);
    const std::int64_t slot = level.cell_map.slot(c[0], c[1], c[2]);
    if (slot >= 0 && level.band[std::size_t(slot)]) {
      starts.push_back(s);
      ends.push_back(e);
    }
    s = e;
  }
  sys.cells.resize(starts.size());
  tbb::parallel_for(std::size_t(0), sys.cells.size(), [&](std::size_t c) {
    interruption_point();
    SampleCell& cell = sys.cells[c];
    double screening[36] = {};
    std::fill(&cell.splat[0][0], &cell.splat[0][0] + 24, 0.0);
    Stencil st{};
    for (std::size_t s = starts[c]; s < ends[c]; ++s) {
      const double g[3] = {samples.g[3 * s] * to_level, samples.g[3 * s + 1] * to_level,
                           samples.g[3 * s + 2] * to_level};
      st = stencil_at(g, level.cells);
      const double a = samples.area[s];
      const double* nrm = &samples.normal[3 * s];
      for (int k = 0; k < 8; ++k) {
        for (int d = 0; d < 3; ++d) cell.splat[k][d] += a * st.weight[k] * nrm[d];
        for (int l = k; l < 8; ++l) screening[packed(k, l)] += a * st.weight[k] * st.weight[l];
      }
    }
    for (int p = 0; p < 36; ++p) cell.screening[p] = float(screening[p]);
    for (int k = 0; k < 8; ++k) {
      const std::int64_t slot = nodes.slot(st.cell[0] + (k & 1), st.cell[1] + (k >> 1 & 1), st.cell[2] + (k >> 2 & 1));
      cell.slot[k] = slot;
      cell.unknown[k] = unknown_of[std::size_t(slot)];
    }
  });

  // Per unknown: the (cell, corner) pairs it is a corner of.
  sys.incidence_offsets.assign(n + 1, 0);
  for (std::size_t c = 0; c < sys.cells.size(); ++c) {
    if (c % 65536 == 0) interruption_point();
    for (int k = 0; k < 8; ++k)
      if (sys.cells[c].unknown[k] >= 0) ++sys.incidence_offsets[std::size_t(sys.cells[c].unknown[k]) + 1];
  }
  for (std::size_t u = 0; u < n; ++u) sys.incidence_offsets[u + 1] += sys.incidence_offsets[u];
  sys.incidence.resize(std::size_t(sys.incidence_offsets[n]));
  {
    std::vector<std::int32_t> fill(sys.incidence_offsets.begin(), sys.incidence_offsets.end() - 1);
    for (std::size_t c = 0; c < sys.cells.size(); ++c)
      for (int k = 0; k < 8; ++k)
        if (sys.cells[c].unknown[k] >= 0)
          sys.incidence[std::size_t(fill[std::size_t(sys.cells[c].unknown[k])]++)] =
              std::int32_t(c * 8 + std::size_t(k));
  }

  // Screening of the current values, per (cell, corner).
  std::vector<double> screened(sys.cells.size() * 8);
  tbb::parallel_for(std::size_t(0), sys.cells.size(), [&](std::size_t c) {
    if (c % 1024 == 0) interruption_point();
    const SampleCell& cell = sys.cells[c];
    for (int k = 0; k < 8; ++k) {
      double sum = 0;
      for (int l = 0; l < 8; ++l) sum += double(cell.screening[packed(k, l)]) * level.value[std::size_t(cell.slot[l])];
      screened[c * 8 + std::size_t(k)] = sum;
    }
  });

  // V = sum_j V_j phi_j with V_j the splatted normals / h^3; b_i = integral grad phi_i . V is then
  // sum_j V_j . G(j - i) over the 27 nodes around i, G_x(d) = D(d_x) m(d_y) m(d_z) h^2 with the
  // 1-d integrals D(-1, 0, 1) = (1/2, 0, -1/2) of phi_i' phi_j and m = (1/6, 2/3, 1/6) h of phi_i
  // phi_j: a trilinear V, one cell wider than the samples' own gradients.
  // Stored in float (sums of at most 8 cells' splats): the largest array per node slot.
  interruption_point();
  std::vector<std::array<float, 3>> field(n_slots, {0.0f, 0.0f, 0.0f});
  for (std::size_t c = 0; c < sys.cells.size(); ++c) {  // O(cells), sequential: scattered adds
    if (c % 65536 == 0) interruption_point();
    for (int k = 0; k < 8; ++k)
      for (int d = 0; d < 3; ++d) field[std::size_t(sys.cells[c].slot[k])][d] += float(sys.cells[c].splat[k][d]);
  }
  constexpr double kDerivative[3] = {0.5, 0.0, -0.5}, kMass[3] = {1.0 / 6, 2.0 / 3, 1.0 / 6};

  interruption_point();
  sys.neighbour.assign(6 * n, -1);
  interruption_point();
  sys.degree.assign(n, 0);
  sys.diagonal.assign(n, 0.0);
  interruption_point();
  sys.residual.assign(n, 0.0);
  const double inv_h2 = 1.0 / (level.h * level.h);  // b / h, G in units of h^2
  const double rhs_norm2 = sums(n, [&](std::size_t u) {
    const std::int64_t self = sys.unknown_slot[u];
    const Site p = nodes.site(self);
    const double f = level.value[std::size_t(self)];
    double laplacian = 0;
    int degree = 0;
    for (int d = 0; d < 6; ++d) {
      int step[3] = {0, 0, 0};
      step[d / 2] = d % 2 ? 1 : -1;
      if (!nodes.in_range(p[0] + step[0], p[1] + step[1], p[2] + step[2])) continue;
      const std::int64_t slot = nodes.neighbour(self, p, step[0], step[1], step[2]);
      ++degree;
      laplacian += f - level.value[std::size_t(slot)];
      sys.neighbour[6 * u + std::size_t(d)] = unknown_of[std::size_t(slot)];
    }
    sys.degree[u] = std::uint8_t(degree);
    double rhs = 0, screen = 0, diagonal = degree;
    for (std::int32_t i = sys.incidence_offsets[u]; i < sys.incidence_offsets[u + 1]; ++i) {
      const std::size_t c = std::size_t(sys.incidence[std::size_t(i)]) / 8;
      const int k = int(sys.incidence[std::size_t(i)] % 8);
      screen += screened[std::size_t(sys.incidence[std::size_t(i)])];
      diagonal += sys.sigma * double(sys.cells[c].screening[packed(k, k)]);
    }
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::int64_t slot = nodes.neighbour(self, p, dx, dy, dz);
          if (slot < 0) continue;
          const auto& v = field[std::size_t(slot)];
          rhs += v[0] * kDerivative[dx + 1] * kMass[dy + 1] * kMass[dz + 1] +
                 v[1] * kMass[dx + 1] * kDerivative[dy + 1] * kMass[dz + 1] +
                 v[2] * kMass[dx + 1] * kMass[dy + 1] * kDerivative[dz + 1];
        }
    rhs *= inv_h2;
    sys.diagonal[u] = diagonal;
    sys.residual[u] = rhs - laplacian - sys.sigma * screen;
    return Sums{rhs * rhs, 0};
  })[0];
  sys.rhs_norm = std::sqrt(rhs_norm2);
  if (sys.sigma == 0 && level.depth <= options.full_depth) {
    // Plain Poisson with the Neumann condition: A is singular (constants), and only a residual
    // summing to 0 (as the exact divergence does) is in its range; remove the rounding.
    double mean = 0;
    for (double r : sys.residual) mean += r;
    mean /= double(std::max<std::size_t>(n, 1));
    for (double& r : sys.residual) r -= mean;
  }
  return sys;
}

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
      code |= detail::spread_bits_by_3(c) << (2 - a);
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

class PhaseClock {
 public:
  void start() { last_ = std::chrono::steady_clock::now(); }
  void add(double& phase) {
    const auto t = std::chrono::steady_clock::now();
    phase += std::chrono::duration<double>(t - last_).count();
    last_ = t;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

struct Solution {
  Samples samples;
  std::vector<Level> levels;
  std::array<double, 3> origin{};
  double side = 0;
  double isovalue = 0;
  std::vector<std::size_t> unknowns, iterations;
  double density_seconds = 0, system_seconds = 0, solve_seconds = 0;
};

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

}  // namespace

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
