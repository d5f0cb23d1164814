#pragma once
// The internals shared by the screened Poisson sources: the sparse grid of one level (BrickMap,
// Level), the samples, the sparse system, the deterministic sums, and the stages of the
// pipeline in the order they run. Not installed.
//   samples.cpp         option checks; positions, normals, densities and area weights
//   grid.cpp            trilinear stencils, evaluation across levels, what is read off a solved level
//   band.cpp            the band of cells each level is solved on, its nodes and their kinds
//   system.cpp          assembly of one level's system (Laplacian, screening, divergence)
//   solver.cpp          conjugate gradients and the cascade over the levels
//   reconstruction.cpp  marching cubes of the finest level; the dense implicit function
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "shapekit/interrupt.hpp"
#include "shapekit/poisson_reconstruction.hpp"

namespace shapekit::poisson::detail {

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

Stencil stencil_at(const double g[3], std::int64_t cells);

// The function at g (level-l cell units): trilinear on the finest level whose cell holding g
// has all its corners; the coarsest level has every node. O(levels) lookups at worst.
double evaluate(const std::vector<Level>& levels, std::size_t l, double gx, double gy, double gz);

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

// The stages, in the order solve() runs them; each is described at its definition.
void check_options(const ScreenedPoissonOptions& o);
Samples prepare_samples(const double* xyz, const double* normals, std::size_t n, const ScreenedPoissonOptions& o,
                        std::array<double, 3>& origin, double& side);
bool mark_band(Level& level, const Samples& samples, const ScreenedPoissonOptions& options, int finest);
void classify_nodes(std::vector<Level>& levels);
System assemble(const Level& level, const Samples& samples, const ScreenedPoissonOptions& options, int finest);
double mean_at_samples(const std::vector<Level>& levels, const Samples& s, int finest);
double median_sample_distance(const Level& level, const Samples& s, int finest, double isovalue);
void smooth(Level& level, int passes);
// The cascade from the coarsest level to options.depth (or where it stops), the finest level
// smoothed, and the isovalue.
Solution solve(const double* xyz, const double* normals, std::size_t n, const ScreenedPoissonOptions& options);

}  // namespace shapekit::poisson::detail
