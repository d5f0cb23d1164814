#pragma once
// The internals shared by the point-cloud sources: the threaded row loop, the k-NN graph the
// normals hand to the orientation, and the checks more than one source uses. Not installed;
// only kdtree.cpp includes nanoflann.
//   kdtree.cpp        the k-d tree (nanoflann) and its k-NN, radius and counting queries
//   normals.cpp       PCA and jet normals from each point's neighbourhood frame
//   orientation.cpp   consistent orientation (the MST walk, flips, outward votes), viewpoint
//   outliers.cpp      statistical and radius outlier removal
//   downsampling.cpp  voxel downsampling and weighted sample elimination
//   files.cpp         .xyz reading and writing
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "shapekit/pointcloud.hpp"
#include "shapekit/types.hpp"

namespace shapekit::pointcloud::detail {

constexpr std::size_t kGrain = 1024;

// Calls fn(i) for i in [0, n) on all cores, visiting i in `order` when given. Queries visited
// in the tree's leaf order (KdTree::leaf_order) touch the same nodes one after another, which
// keeps them in cache: k-NN of 300k scan points in random order ran 2x faster so.
template <class Fn>
void parallel_rows(std::size_t n, Fn&& fn, const std::uint32_t* order = nullptr) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t p = r.begin(); p < r.end(); ++p) fn(order ? static_cast<std::size_t>(order[p]) : p);
  });
}

// Throws unless 1 <= k <= n, naming the operation `what`.
void check_k(std::size_t k, std::size_t n, const char* what);

// Each point's `width` nearest points, itself first: n x width indices and squared distances.
struct KnnGraph {
  std::size_t width = 0;
  std::vector<Index> indices;
  std::vector<double> d2;
};

KnnGraph knn_graph(const KdTree& tree, std::size_t width);

// Unit normals (3 per point, sign arbitrary) from each point's k nearest neighbours: PCA's
// direction of least variance, or the normal of a height polynomial of `degree` (1 to 4). With
// `keep`, the k-NN search finds keep->width >= k neighbours and stores them there.
std::vector<double> pca_normals(const KdTree& tree, std::size_t k, KnnGraph* keep);
std::vector<double> jet_normals(const KdTree& tree, std::size_t k, int degree, KnnGraph* keep);

// The indices i with keep[i] set, ascending.
std::vector<Index> indices_where(const std::vector<char>& keep);

}  // namespace shapekit::pointcloud::detail
