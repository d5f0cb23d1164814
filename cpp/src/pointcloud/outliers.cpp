// Outlier removal: by the mean distance to the k nearest other points, and by the count of
// points within a radius.
#include <cmath>
#include <numeric>
#include <string>

#include "io/detail.hpp"
#include "pointcloud/detail.hpp"
#include "shapekit/error.hpp"

namespace shapekit::pointcloud {

using detail::check_k;
using detail::indices_where;
using detail::kGrain;
using detail::parallel_rows;

std::vector<Index> statistical_inliers(const KdTree& tree, std::size_t k, double std_ratio) {
  const std::size_t n = tree.size();
  if (!std::isfinite(std_ratio))
    throw InvalidInput("std_ratio must be finite, got " + io::detail::format_double(std_ratio));
  check_k(k + 1, n, "statistical outlier removal (k other points)");
  const double* xyz = tree.points();
  std::vector<double> mean_distance(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<Index> idx(k + 1);
    std::vector<double> d2(k + 1);
    for (std::size_t p = r.begin(); p < r.end(); ++p) {
      const std::size_t i = tree.leaf_order()[p];
      tree.knn_one(xyz + 3 * i, k + 1, idx.data(), d2.data());
      double s = 0;
      for (std::size_t j = 1; j <= k; ++j) s += std::sqrt(d2[j]);
      mean_distance[i] = s / static_cast<double>(k);
    }
  });
  const double mean = std::accumulate(mean_distance.begin(), mean_distance.end(), 0.0) / static_cast<double>(n);
  double var = 0;
  for (double d : mean_distance) var += (d - mean) * (d - mean);
  const double limit = mean + std_ratio * std::sqrt(var / static_cast<double>(n));
  std::vector<char> keep(n);
  for (std::size_t i = 0; i < n; ++i) keep[i] = mean_distance[i] <= limit;
  return indices_where(keep);
}

std::vector<Index> radius_inliers(const KdTree& tree, double radius, std::size_t min_neighbors) {
  const std::size_t n = tree.size();
  if (!(radius >= 0) || !std::isfinite(radius))
    throw InvalidInput("radius must be finite and >= 0, got " + io::detail::format_double(radius));
  const double* xyz = tree.points();
  std::vector<char> keep(n);
  // min_neighbors others plus the point itself.
  parallel_rows(
      n, [&](std::size_t i) { keep[i] = tree.count_within(xyz + 3 * i, radius, min_neighbors + 1) > min_neighbors; },
      tree.leaf_order());
  return indices_where(keep);
}

namespace detail {

std::vector<Index> indices_where(const std::vector<char>& keep) {
  std::vector<Index> out;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) out.push_back(static_cast<Index>(i));
  return out;
}

}  // namespace detail

}  // namespace shapekit::pointcloud
