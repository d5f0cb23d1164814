// Downsampling: one centroid per occupied voxel, and Yuksel's weighted sample elimination to a
// Poisson-disk subset.
#include <algorithm>
#include <cmath>
#include <queue>
#include <string>
#include <unordered_map>

#include "io/detail.hpp"
#include "pointcloud/detail.hpp"
#include "shapekit/error.hpp"

namespace shapekit::pointcloud {

using detail::indices_where;
using detail::parallel_rows;

VoxelGrid voxel_downsample(const double* xyz, std::size_t n, double voxel_size) {
  validate_cloud(xyz, n, "cloud");
  if (!(voxel_size > 0) || !std::isfinite(voxel_size))
    throw InvalidInput("voxel_size must be finite and > 0, got " + io::detail::format_double(voxel_size));
  double lo[3] = {xyz[0], xyz[1], xyz[2]};
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], xyz[3 * i + d]);
  // Cell keys packed into 64 bits, 21 bits per axis.
  constexpr double kMaxCells = 2097151.0;
  std::vector<std::uint64_t> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t key = 0;
    for (int d = 0; d < 3; ++d) {
      const double c = std::floor((xyz[3 * i + d] - lo[d]) / voxel_size);
      if (c > kMaxCells)
        throw InvalidInput("voxel_size " + io::detail::format_double(voxel_size) +
                           " gives more than 2^21 cells along an axis; use a larger voxel");
      key = (key << 21) | static_cast<std::uint64_t>(c);
    }
    keys[i] = key;
  }
  VoxelGrid out;
  out.cell_of_point.resize(n);
  std::unordered_map<std::uint64_t, Index> cell_of_key;
  cell_of_key.reserve(n / 4 + 16);
  for (std::size_t i = 0; i < n; ++i) {
    const auto [it, inserted] = cell_of_key.try_emplace(keys[i], static_cast<Index>(out.counts.size()));
    if (inserted) {
      out.counts.push_back(0);
      out.centroids.insert(out.centroids.end(), 3, 0.0);
    }
    const auto c = static_cast<std::size_t>(it->second);
    out.cell_of_point[i] = it->second;
    ++out.counts[c];
    for (int d = 0; d < 3; ++d) out.centroids[3 * c + d] += xyz[3 * i + d];
  }
  for (std::size_t c = 0; c < out.counts.size(); ++c)
    for (int d = 0; d < 3; ++d) out.centroids[3 * c + d] /= out.counts[c];
  return out;
}

std::vector<Index> sample_elimination(const double* xyz, std::size_t n, std::size_t target, double area) {
  if (target == 0) throw InvalidInput("sample elimination needs a target of at least 1 point");
  if (target > n)
    throw InvalidInput("sample elimination: target " + std::to_string(target) + " is more than the " +
                       std::to_string(n) + " candidates");
  if (!(area > 0) || !std::isfinite(area))
    throw InvalidInput("area must be finite and > 0, got " + io::detail::format_double(area));
  const KdTree tree(xyz, n);
  const double r_max = std::sqrt(area / (2.0 * std::sqrt(3.0) * static_cast<double>(target)));
  const double reach = 2.0 * r_max;
  const RadiusResult near = tree.radius(xyz, n, reach);
  auto weight = [&](double d) { return std::pow(1.0 - std::min(d, reach) / reach, 8.0); };
  std::vector<double> w(n, 0.0);
  parallel_rows(n, [&](std::size_t i) {
    for (Index a = near.neighbors.offsets[i]; a < near.neighbors.offsets[i + 1]; ++a)
      if (static_cast<std::size_t>(near.neighbors.indices[static_cast<std::size_t>(a)]) != i)
        w[i] += weight(near.distances[static_cast<std::size_t>(a)]);
  });
  // Max-heap with lazy deletion: stale entries (weight changed since pushed) are skipped.
  // O(n m log n) for m neighbours within 2 r_max.
  std::priority_queue<std::pair<double, Index>> heap;
  for (std::size_t i = 0; i < n; ++i) heap.push({w[i], static_cast<Index>(i)});
  std::vector<char> removed(n, 0);
  std::size_t remaining = n;
  while (remaining > target) {
    const auto [wi, top] = heap.top();
    heap.pop();
    const auto i = static_cast<std::size_t>(top);
    if (removed[i] || wi != w[i]) continue;
    removed[i] = 1;
    --remaining;
    for (Index a = near.neighbors.offsets[i]; a < near.neighbors.offsets[i + 1]; ++a) {
      const auto j = static_cast<std::size_t>(near.neighbors.indices[static_cast<std::size_t>(a)]);
      if (j == i || removed[j]) continue;
      w[j] -= weight(near.distances[static_cast<std::size_t>(a)]);
      heap.push({w[j], static_cast<Index>(j)});
    }
  }
  std::vector<char> keep(n);
  for (std::size_t i = 0; i < n; ++i) keep[i] = !removed[i];
  return indices_where(keep);
}

}  // namespace shapekit::pointcloud
