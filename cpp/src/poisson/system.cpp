// Assembly of one level's system: the unknowns and their neighbours, the sample cells'
// screening terms, the divergence of the splatted normals and the residual of the prolonged values.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "poisson/detail.hpp"

namespace shapekit::poisson::detail {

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

}  // namespace shapekit::poisson::detail
