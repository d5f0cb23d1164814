// The k-d tree of a cloud (nanoflann) and its k-NN, radius and counting queries.
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <string>

#include "io/detail.hpp"
#include "pointcloud/detail.hpp"
#include "shapekit/error.hpp"

namespace shapekit::pointcloud {

using detail::check_k;
using detail::parallel_rows;

void validate_cloud(const double* xyz, std::size_t n, const char* name) {
  if (n == 0) throw InvalidInput(std::string(name) + " is empty (0 points)");
  for (std::size_t i = 0; i < 3 * n; ++i)
    if (!std::isfinite(xyz[i]))
      throw InvalidInput(std::string(name) + " point " + std::to_string(i / 3) + " has a non-finite coordinate " +
                         io::detail::format_double(xyz[i]) + " (axis " + "xyz"[i % 3] + ")");
}

namespace {

struct Cloud {
  const double* xyz;
  std::size_t n;
  std::size_t kdtree_get_point_count() const { return n; }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return xyz[3 * i + d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, std::uint32_t>;

}  // namespace

struct KdTree::Impl {
  Cloud cloud;
  Tree tree;
  Impl(const double* xyz, std::size_t n)
      : cloud{xyz, n}, tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    tree.buildIndex();
  }
};

KdTree::KdTree(const double* xyz, std::size_t n) {
  validate_cloud(xyz, n, "cloud");
  if (n > static_cast<std::size_t>(std::numeric_limits<Index>::max()))
    throw InvalidInput("cloud has more than 2^31 - 1 points");
  impl_ = std::make_unique<Impl>(xyz, n);
}
KdTree::~KdTree() = default;
std::size_t KdTree::size() const { return impl_->cloud.n; }
const double* KdTree::points() const { return impl_->cloud.xyz; }
const std::uint32_t* KdTree::leaf_order() const { return impl_->tree.vAcc.data(); }

void KdTree::knn_one(const double* query, std::size_t k, Index* indices, double* squared) const {
  nanoflann::KNNResultSet<double, std::uint32_t> result(k);
  result.init(reinterpret_cast<std::uint32_t*>(indices), squared);
  impl_->tree.findNeighbors(result, query, nanoflann::SearchParams());
}

const std::uint32_t* KdTree::self_order(const double* queries, std::size_t n_queries) const {
  return queries == points() && n_queries == size() ? leaf_order() : nullptr;
}

KnnResult KdTree::knn(const double* queries, std::size_t n_queries, std::size_t k) const {
  check_k(k, size(), "k nearest neighbours");
  validate_cloud(queries, n_queries, "queries");
  KnnResult out;
  out.indices.resize(n_queries * k);
  out.distances.resize(n_queries * k);
  parallel_rows(
      n_queries,
      [&](std::size_t q) {
        knn_one(queries + 3 * q, k, out.indices.data() + q * k, out.distances.data() + q * k);
        for (std::size_t j = 0; j < k; ++j) out.distances[q * k + j] = std::sqrt(out.distances[q * k + j]);
      },
      self_order(queries, n_queries));
  return out;
}

RadiusResult KdTree::radius(const double* queries, std::size_t n_queries, double radius) const {
  if (!(radius >= 0) || !std::isfinite(radius))
    throw InvalidInput("radius must be finite and >= 0, got " + io::detail::format_double(radius));
  validate_cloud(queries, n_queries, "queries");
  std::vector<std::vector<std::pair<std::uint32_t, double>>> rows(n_queries);
  parallel_rows(
      n_queries,
      [&](std::size_t q) {
        impl_->tree.radiusSearch(queries + 3 * q, radius * radius, rows[q], nanoflann::SearchParams(32, 0, true));
      },
      self_order(queries, n_queries));
  RadiusResult out;
  out.neighbors.offsets.resize(n_queries + 1);
  std::size_t total = 0;
  for (std::size_t q = 0; q < n_queries; ++q) {
    total += rows[q].size();
    if (total > static_cast<std::size_t>(std::numeric_limits<Index>::max()))
      throw InvalidInput("radius query found more than 2^31 - 1 neighbours; use a smaller radius");
    out.neighbors.offsets[q + 1] = static_cast<Index>(total);
  }
  out.neighbors.indices.resize(total);
  out.distances.resize(total);
  parallel_rows(n_queries, [&](std::size_t q) {
    std::size_t at = static_cast<std::size_t>(out.neighbors.offsets[q]);
    for (const auto& [i, d2] : rows[q]) {
      out.neighbors.indices[at] = static_cast<Index>(i);
      out.distances[at++] = std::sqrt(d2);
    }
  });
  return out;
}

std::size_t KdTree::count_within(const double* query, double radius, std::size_t stop_at) const {
  // A result set that only counts, and stops the search once stop_at points are found.
  struct Counter {
    double r2;
    std::size_t stop_at, count = 0;
    std::size_t size() const { return count; }
    bool full() const { return true; }
    bool addPoint(double d2, std::uint32_t) {
      if (d2 <= r2) ++count;
      return count < stop_at;
    }
    double worstDist() const { return r2; }
  } counter{radius * radius, stop_at};
  impl_->tree.findNeighbors(counter, query, nanoflann::SearchParams());
  return counter.count;
}

namespace detail {

void check_k(std::size_t k, std::size_t n, const char* what) {
  if (k < 1) throw InvalidInput(std::string(what) + ": k must be at least 1, got " + std::to_string(k));
  if (k > n)
    throw InvalidInput(std::string(what) + ": k = " + std::to_string(k) + " is larger than the cloud (" +
                       std::to_string(n) + " points)");
}

KnnGraph knn_graph(const KdTree& tree, std::size_t width) {
  KnnGraph g;
  g.width = width;
  g.indices.resize(tree.size() * width);
  g.d2.resize(tree.size() * width);
  parallel_rows(
      tree.size(),
      [&](std::size_t i) {
        tree.knn_one(tree.points() + 3 * i, width, g.indices.data() + i * width, g.d2.data() + i * width);
      },
      tree.leaf_order());
  return g;
}

}  // namespace detail

}  // namespace shapekit::pointcloud
