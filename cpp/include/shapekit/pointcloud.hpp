#pragma once
// Point clouds: k-d tree neighbour queries (nanoflann), normal estimation by PCA and by jet
// fitting, orientation by a minimum spanning tree (Hoppe et al. 1992) or towards a viewpoint,
// outlier removal, voxel-grid simplification, Poisson-disk sample elimination (Yuksel 2015) and
// XYZ files. Points are borrowed n x 3 float64 arrays; every function checks them (finite, n > 0)
// and throws InvalidInput naming the first bad point. Queries run on all cores (TBB).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit::pointcloud {

// Throws InvalidInput if n == 0 or a coordinate is not finite ("<name> point 7 has a
// non-finite coordinate nan").
void validate_cloud(const double* xyz, std::size_t n, const char* name = "cloud");

// k nearest neighbours of each query, ascending distance: n_queries x k indices and Euclidean
// distances (a query that is itself a cloud point finds itself first, at distance 0).
struct KnnResult {
  std::vector<Index> indices;
  std::vector<double> distances;
};

// Neighbours within a radius, each row ascending by distance (CSR).
struct RadiusResult {
  Csr neighbors;
  std::vector<double> distances;
};

// A static 3-d tree over borrowed points (kept alive by the caller). Build O(n log n); a k-NN
// query O(k log n) expected.
class KdTree {
 public:
  KdTree(const double* xyz, std::size_t n);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;
  std::size_t size() const;
  const double* points() const;
  // The points in the tree's leaf order (a permutation of 0..n-1): queries visited in this
  // order are spatially coherent.
  const std::uint32_t* leaf_order() const;
  // leaf_order() when queries are the tree's own points, else null (their own order).
  const std::uint32_t* self_order(const double* queries, std::size_t n_queries) const;
  // Throws InvalidInput if k < 1 or k > size().
  KnnResult knn(const double* queries, std::size_t n_queries, std::size_t k) const;
  RadiusResult radius(const double* queries, std::size_t n_queries, double radius) const;
  // One query, single-threaded, into caller-owned buffers of k entries; squared distances.
  void knn_one(const double* query, std::size_t k, Index* indices, double* squared) const;
  // How many points lie within radius of query, counting stops at stop_at.
  std::size_t count_within(const double* query, double radius, std::size_t stop_at) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Unit normals (n x 3) as the least-variance axis of each point's k neighbours (itself
// included), sign arbitrary until oriented. O(n k log n).
std::vector<double> normals_pca(const KdTree& tree, std::size_t k);

// Unit normals (n x 3) of a least-squares height polynomial of `degree` (1..4) fitted over each
// point's k neighbours in its PCA frame (Cazals & Pouget's osculating jets); k must be at least
// the number of coefficients, (degree + 1)(degree + 2) / 2.
std::vector<double> normals_jet(const KdTree& tree, std::size_t k, int degree);

// Flips normals so that they agree along a minimum spanning tree of the k-NN graph (Hoppe et
// al.) weighted by 1 - |n_i . n_j - 2 (n_i . e)(n_j . e)| (n_i mirrored as on an arc through
// both points, e the unit edge) plus the edge's mean |n . e|, edges longer than 1.5 x the
// points' median neighbour distance last; then turns each connected component outward by the
// first decided of three votes: the volume its points enclose (sum of (p - centroid) . n x
// spacing^2), its points farthest along the 26 cube directions, its mean normal up (+z), so
// closed scans come out pointing outward. Returns how many normals were flipped. O(n k log n).
std::size_t orient_normals_mst(const KdTree& tree, double* normals, std::size_t k);

// normals_pca (degree 0) or normals_jet (degree 1..4) oriented by orient_normals_mst with the
// same k, from one k-NN search (k + 1 neighbours: the first k fit the normals, all of them are
// the orientation's graph); the same normals as the two calls.
std::vector<double> oriented_normals(const KdTree& tree, std::size_t k, int degree);

// Flips normals to face the viewpoint: n . (viewpoint - p) >= 0. Returns how many flipped.
std::size_t orient_normals_towards(const double* xyz, std::size_t n, double* normals, const double viewpoint[3]);

// Indices (ascending) of the points kept by statistical outlier removal: a point goes when its
// mean distance to its k nearest other points exceeds mean + std_ratio * std over the cloud.
std::vector<Index> statistical_inliers(const KdTree& tree, std::size_t k, double std_ratio);

// Indices (ascending) of the points with at least min_neighbors other points within radius.
std::vector<Index> radius_inliers(const KdTree& tree, double radius, std::size_t min_neighbors);

// Voxel-grid simplification: cells of side voxel_size from the cloud's minimum corner; each
// occupied cell becomes the centroid of its points. cell_of_point[i] is point i's cell, cells
// numbered in order of first appearance. O(n log n).
struct VoxelGrid {
  std::vector<double> centroids;     // n_cells x 3
  std::vector<Index> cell_of_point;  // n
  std::vector<Index> counts;         // n_cells
};
VoxelGrid voxel_downsample(const double* xyz, std::size_t n, double voxel_size);

// Yuksel's weighted sample elimination: keeps `target` of the candidate points, removing the
// one with the largest weight sum_j (1 - d_ij / (2 r_max))^8 over neighbours closer than
// 2 r_max until `target` remain. `area` is the surface area the candidates cover (r_max =
// sqrt(area / (2 sqrt(3) target)), the densest packing radius). Returns kept indices ascending.
std::vector<Index> sample_elimination(const double* xyz, std::size_t n, std::size_t target, double area);

// XYZ text: one point per line, "x y z" or "x y z nx ny nz" (the first data line decides;
// '#' starts a comment). Errors throw FormatError with the line and byte.
struct XyzData {
  std::vector<double> points;
  std::vector<double> normals;  // empty when the file has none
};
XyzData read_xyz(const std::string& path);
void write_xyz(const std::string& path, const double* xyz, const double* normals, std::size_t n);

}  // namespace shapekit::pointcloud
