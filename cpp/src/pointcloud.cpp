// Point clouds on nanoflann's k-d tree, Eigen's small dense solvers and TBB.
#include "shapekit/pointcloud.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <nanoflann.hpp>
#include <numeric>
#include <queue>
#include <unordered_map>

#include "io/detail.hpp"
#include "shapekit/error.hpp"
#include "shapekit/files.hpp"

namespace shapekit::pointcloud {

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

void check_k(std::size_t k, std::size_t n, const char* what) {
  if (k < 1) throw InvalidInput(std::string(what) + ": k must be at least 1, got " + std::to_string(k));
  if (k > n)
    throw InvalidInput(std::string(what) + ": k = " + std::to_string(k) + " is larger than the cloud (" +
                       std::to_string(n) + " points)");
}

// Mean and PCA frame of k neighbours: columns of `frame` sorted by ascending variance, so
// column 0 is the normal direction.
void neighbourhood_frame(const double* xyz, const Index* idx, std::size_t k, Eigen::Vector3d& mean,
                         Eigen::Matrix3d& frame) {
  mean.setZero();
  for (std::size_t j = 0; j < k; ++j) mean += Eigen::Map<const Eigen::Vector3d>(xyz + 3 * idx[j]);
  mean /= static_cast<double>(k);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t j = 0; j < k; ++j) {
    const Eigen::Vector3d d = Eigen::Map<const Eigen::Vector3d>(xyz + 3 * idx[j]) - mean;
    cov.noalias() += d * d.transpose();
  }
  // computeDirect is the closed-form 3x3 solver; it loses accuracy on badly scaled input, so
  // scale the covariance to unit size first.
  const double scale = cov.cwiseAbs().maxCoeff();
  if (scale > 0) cov /= scale;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(cov);
  frame = solver.eigenvectors();
}

// Each point's `width` nearest points, itself first: n x width indices and squared distances.
struct KnnGraph {
  std::size_t width = 0;
  std::vector<Index> indices;
  std::vector<double> d2;
};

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

// Calls fit(i, idx, d2, frame, scratch) for every point i (in the tree's leaf order, threaded)
// with its k nearest neighbours (pointers to k entries), their squared distances and their PCA
// frame; scratch is one make_scratch() per task. With `keep`, the search finds keep->width >= k
// neighbours and stores them there, for the orientation to reuse. O(n k log n).
template <class MakeScratch, class Fit>
void for_each_neighbourhood(const KdTree& tree, std::size_t k, MakeScratch&& make_scratch, Fit&& fit,
                            KnnGraph* keep = nullptr) {
  const double* xyz = tree.points();
  const std::size_t width = keep ? keep->width : k;
  if (keep) {
    keep->indices.resize(tree.size() * width);
    keep->d2.resize(tree.size() * width);
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tree.size(), kGrain), [&](const auto& r) {
    std::vector<Index> own_idx(keep ? 0 : k);
    std::vector<double> own_d2(keep ? 0 : k);
    Eigen::Vector3d mean;
    Eigen::Matrix3d frame;
    auto scratch = make_scratch();
    for (std::size_t p = r.begin(); p < r.end(); ++p) {
      const std::size_t i = tree.leaf_order()[p];
      Index* idx = keep ? keep->indices.data() + i * width : own_idx.data();
      double* d2 = keep ? keep->d2.data() + i * width : own_d2.data();
      tree.knn_one(xyz + 3 * i, width, idx, d2);
      neighbourhood_frame(xyz, idx, k, mean, frame);
      fit(i, static_cast<const Index*>(idx), static_cast<const double*>(d2), frame, scratch);
    }
  });
}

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

namespace {

std::vector<double> pca_normals(const KdTree& tree, std::size_t k, KnnGraph* keep) {
  const std::size_t n = tree.size();
  check_k(k, n, "PCA normals");
  if (k < 3) throw InvalidInput("PCA normals need k >= 3 neighbours, got " + std::to_string(k));
  std::vector<double> normals(3 * n);
  for_each_neighbourhood(
      tree, k, [] { return 0; },
      [&](std::size_t i, const Index*, const double*, const Eigen::Matrix3d& frame, int&) {
        Eigen::Map<Eigen::Vector3d>(normals.data() + 3 * i) = frame.col(0).normalized();
      },
      keep);
  return normals;
}

std::vector<double> jet_normals(const KdTree& tree, std::size_t k, int degree, KnnGraph* keep) {
  const std::size_t n = tree.size();
  if (degree < 1 || degree > 4) throw InvalidInput("jet degree must be 1 to 4, got " + std::to_string(degree));
  const std::size_t n_coeffs = static_cast<std::size_t>((degree + 1) * (degree + 2) / 2);
  check_k(k, n, "jet normals");
  if (k < n_coeffs)
    throw InvalidInput("jet normals of degree " + std::to_string(degree) + " need k >= " + std::to_string(n_coeffs) +
                       " neighbours, got " + std::to_string(k));
  const double* xyz = tree.points();
  std::vector<double> normals(3 * n);
  struct Fit {
    Eigen::VectorXd monomials, rhs;
    Eigen::MatrixXd normal_matrix;
  };
  auto make_fit = [&] {
    return Fit{Eigen::VectorXd(n_coeffs), Eigen::VectorXd(n_coeffs), Eigen::MatrixXd(n_coeffs, n_coeffs)};
  };
  for_each_neighbourhood(
      tree, k, make_fit,
      [&](std::size_t i, const Index* idx, const double* d2, const Eigen::Matrix3d& frame, Fit& fit) {
        auto& [monomials, rhs, normal_matrix] = fit;
        // Height field h(x, y) over the tangent plane through the point itself (frame columns 2
        // and 1 span the plane, column 0 is the height axis), in units of the neighbourhood radius
        // so that the normal equations stay well conditioned. Monomials x^a y^b ordered by total
        // degree: 1, x, y, x^2, xy, y^2, ...
        const Eigen::Vector3d origin = Eigen::Map<const Eigen::Vector3d>(xyz + 3 * i);
        const double radius = std::sqrt(*std::max_element(d2, d2 + k));
        const double inv = radius > 0 ? 1.0 / radius : 1.0;
        normal_matrix.setZero();
        rhs.setZero();
        for (std::size_t j = 0; j < k; ++j) {
          const Eigen::Vector3d local =
              frame.transpose() * (Eigen::Map<const Eigen::Vector3d>(xyz + 3 * idx[j]) - origin) * inv;
          const double x = local[2], y = local[1];
          Eigen::Index c = 0, previous_start = 0;
          monomials[c++] = 1.0;
          for (int total = 1; total <= degree; ++total) {
            // Row `total` is row `total - 1` times x, then its last entry times y.
            const Eigen::Index start = c;
            for (Eigen::Index m = previous_start; m < start; ++m) monomials[c++] = monomials[m] * x;
            monomials[c++] = monomials[start - 1] * y;
            previous_start = start;
          }
          normal_matrix.selfadjointView<Eigen::Lower>().rankUpdate(monomials);
          rhs.noalias() += local[0] * monomials;
        }
        // Coefficients 1 and 2 are dh/dx and dh/dy at the origin.
        const Eigen::VectorXd coeffs = normal_matrix.selfadjointView<Eigen::Lower>().ldlt().solve(rhs);
        // Degenerate neighbourhoods (collinear points) leave the fit undetermined: keep PCA's normal.
        const Eigen::Vector3d local_normal =
            coeffs.allFinite() ? Eigen::Vector3d(1.0, -coeffs[2], -coeffs[1]) : Eigen::Vector3d(1.0, 0.0, 0.0);
        Eigen::Map<Eigen::Vector3d>(normals.data() + 3 * i) = (frame * local_normal).normalized();
      },
      keep);
  return normals;
}

// How well the normals of v and w agree as samples of one smooth surface: the normal at v
// mirrored in the plane that bisects the edge v-w (what a circular arc through both points
// would have at w) dotted with the normal at w, n_v . n_w - 2 (n_v . e)(n_w . e) for the unit
// edge direction e. Near +1: consistent as they are; near -1: consistent once one is flipped;
// near 0: no evidence. Across a thin part the edge runs along both normals and the mirror
// turns n_v round, so the two sides come out opposite as they are; along the tangent plane it
// is n_v . n_w. Flipping either normal flips its sign.
double edge_agreement(const double* xyz, const double* normals, std::size_t v, std::size_t w, double& along) {
  const double* p = xyz + 3 * v;
  const double* q = xyz + 3 * w;
  const double* nv = normals + 3 * v;
  const double* nw = normals + 3 * w;
  const double e[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
  const double length2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
  const double dot = nv[0] * nw[0] + nv[1] * nw[1] + nv[2] * nw[2];
  if (!(length2 > 0)) {
    along = 0;
    return dot;
  }
  const double inv = 1.0 / std::sqrt(length2);
  const double ev = (nv[0] * e[0] + nv[1] * e[1] + nv[2] * e[2]) * inv;
  const double ew = (nw[0] * e[0] + nw[1] * e[1] + nw[2] * e[2]) * inv;
  along = 0.5 * (std::fabs(ev) + std::fabs(ew));
  return dot - 2.0 * ev * ew;
}

// The 26 directions towards the faces, edges and corners of a cube, unit length.
std::vector<std::array<double, 3>> cube_directions() {
  std::vector<std::array<double, 3>> out;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) {
        if (x == 0 && y == 0 && z == 0) continue;
        const double inv = 1.0 / std::sqrt(static_cast<double>(x * x + y * y + z * z));
        out.push_back({x * inv, y * inv, z * inv});
      }
  return out;
}

// The outward vote of one connected part (members, with normals already consistent): for each
// of the 26 cube directions u, the 1 + m / 1000 points farthest along u (ties by index) lie on
// the part's convex hull, where an outward normal has n . u > 0; the sum of their n . u over
// all directions. Returns the vote and the sum of |n . u|. One pass over the members per
// direction, keeping the farthest in a bounded heap.
std::pair<double, double> outward_vote(const double* xyz, const double* normals, std::vector<Index>& members) {
  static const std::vector<std::array<double, 3>> directions = cube_directions();
  std::sort(members.begin(), members.end());  // streaming through the points in memory order
  const std::size_t top = std::min(members.size(), 1 + members.size() / 1000);
  auto vote_along = [&](const std::array<double, 3>& u) {
    // The `top` smallest (-projection, index) pairs; heap.front() is the largest of them.
    std::vector<std::pair<double, Index>> heap;
    heap.reserve(top + 1);
    for (Index i : members) {
      const double* p = xyz + 3 * static_cast<std::size_t>(i);
      const std::pair<double, Index> key{-(u[0] * p[0] + u[1] * p[1] + u[2] * p[2]), i};
      if (heap.size() < top) {
        heap.push_back(key);
        std::push_heap(heap.begin(), heap.end());
      } else if (key < heap.front()) {
        std::pop_heap(heap.begin(), heap.end());
        heap.back() = key;
        std::push_heap(heap.begin(), heap.end());
      }
    }
    std::pair<double, double> sum{0.0, 0.0};
    for (const auto& [value, i] : heap) {
      const double* nv = normals + 3 * static_cast<std::size_t>(i);
      const double along = u[0] * nv[0] + u[1] * nv[1] + u[2] * nv[2];
      sum.first += along;
      sum.second += std::fabs(along);
    }
    return sum;
  };
  std::vector<std::pair<double, double>> per_direction(directions.size());
  auto one = [&](std::size_t d) { per_direction[d] = vote_along(directions[d]); };
  if (members.size() < 4096) {
    for (std::size_t d = 0; d < directions.size(); ++d) one(d);
  } else {
    tbb::parallel_for(std::size_t{0}, directions.size(), one);
  }
  std::pair<double, double> sum{0.0, 0.0};
  for (const auto& [vote, weight] : per_direction) {  // in direction order: deterministic
    sum.first += vote;
    sum.second += weight;
  }
  return sum;
}

// The enclosed-volume vote of one connected part: sum over its points of (p - c) . n x
// spacing^2 (c the part's centroid, spacing^2 standing for the area a point samples), which is
// 3 x the volume the oriented samples enclose (the divergence theorem), positive when they point
// outward; every point votes, so flipped clusters and sideways normals at tips sway it little.
// Returns the vote and the sum of the terms' magnitudes.
std::pair<double, double> volume_vote(const double* xyz, const double* normals, const double* spacing,
                                      const std::vector<Index>& members) {
  double c[3] = {0.0, 0.0, 0.0};
  for (Index i : members)
    for (int d = 0; d < 3; ++d) c[d] += xyz[3 * static_cast<std::size_t>(i) + d];
  for (double& x : c) x /= static_cast<double>(members.size());
  std::pair<double, double> sum{0.0, 0.0};
  for (Index m : members) {
    const auto i = static_cast<std::size_t>(m);
    double term = 0;
    for (int d = 0; d < 3; ++d) term += (xyz[3 * i + d] - c[d]) * normals[3 * i + d];
    term *= spacing[i] * spacing[i];
    sum.first += term;
    sum.second += std::fabs(term);
  }
  return sum;
}

// orient_normals_mst on the k-NN graph of its points (rows of k = min(k + 1, n) points, each
// itself first), which it consumes.
std::size_t orient_on_graph(const KdTree& tree, double* normals, KnnGraph&& knn) {
  const std::size_t n = tree.size();
  const std::size_t k = knn.width;
  const double* xyz = tree.points();
  std::vector<Index> graph = std::move(knn.indices);
  std::vector<double> spacing(n);
  for (std::size_t i = 0; i < n; ++i) spacing[i] = std::sqrt(knn.d2[i * k + k / 2]);  // the median neighbour's distance
  knn.d2 = {};
  // Edge weights (Hoppe et al.'s 1 - |n_v . n_w|, with the mirrored agreement above in place
  // of n_v . n_w): strong evidence first. Edges along the normals (|n . e| large) are penalised
  // by that amount: on noisy samples of a flat part they join points stacked along the normal,
  // where the mirror would flip. Edges longer than 1.5 x the shorter of the two points' median
  // neighbour distances (from a dense side across a gap or a thin part to a sparse one) come
  // after all others, joining only what the short ones leave apart. Nothing here changes when
  // v or w flips, so the tree is fixed before any flip.
  auto edge_weight = [&](std::size_t v, std::size_t w) {
    double along = 0;
    const double agreement = edge_agreement(xyz, normals, v, w, along);
    double length2 = 0;
    for (int d = 0; d < 3; ++d) length2 += (xyz[3 * w + d] - xyz[3 * v + d]) * (xyz[3 * w + d] - xyz[3 * v + d]);
    const double cap = 1.5 * std::min(spacing[v], spacing[w]);
    return 1.0 - std::fabs(agreement) + along + (length2 > cap * cap ? 3.0 : 0.0);
  };
  // Each unordered k-NN pair once (i < j, or j's list lacks i), weighed in parallel.
  struct Edge {
    double weight;
    Index a, b;
    bool operator<(const Edge& o) const {
      return weight != o.weight ? weight < o.weight : a != o.a ? a < o.a : b < o.b;
    }
  };
  auto listed = [&](std::size_t i, std::size_t j) {  // whether i is among j's neighbours
    const Index* row = graph.data() + j * k;
    return std::find(row, row + k, static_cast<Index>(i)) != row + k;
  };
  std::vector<char> kept(n * k);
  std::vector<std::size_t> first(n + 1, 0);
  // Both passes visit the points in the tree's leaf order, so that the neighbours' rows,
  // points and normals they read are mostly in cache (measured 2x faster on 300k scan points).
  parallel_rows(
      n,
      [&](std::size_t i) {
        for (std::size_t c = 0; c < k; ++c) {
          const auto j = static_cast<std::size_t>(graph[i * k + c]);
          kept[i * k + c] = j != i && (i < j || !listed(i, j));
          first[i + 1] += kept[i * k + c];
        }
      },
      tree.leaf_order());
  std::partial_sum(first.begin(), first.end(), first.begin());
  std::vector<Edge> edges(first[n]);
  parallel_rows(
      n,
      [&](std::size_t i) {
        std::size_t at = first[i];
        for (std::size_t c = 0; c < k; ++c) {
          const auto j = static_cast<std::size_t>(graph[i * k + c]);
          if (kept[i * k + c])
            edges[at++] = {edge_weight(i, j), static_cast<Index>(std::min(i, j)), static_cast<Index>(std::max(i, j))};
        }
      },
      tree.leaf_order());
  graph = {};
  kept = {};
  // Kruskal on the sorted edges with a union-find: the minimum spanning forest, O(E log E)
  // (the sort, on all cores). Ties are broken by vertex numbers, so the forest is deterministic.
  tbb::parallel_sort(edges.begin(), edges.end());
  std::vector<Index> root(n);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](Index v) {
    while (root[v] != v) v = root[v] = root[root[v]];  // path halving
    return v;
  };
  Csr tree_edges;
  tree_edges.offsets.assign(n + 1, 0);
  std::vector<std::pair<Index, Index>> forest;
  forest.reserve(n);
  for (const Edge& e : edges) {
    const Index ra = find(e.a), rb = find(e.b);
    if (ra == rb) continue;
    root[ra] = rb;
    forest.emplace_back(e.a, e.b);
    ++tree_edges.offsets[e.a + 1];
    ++tree_edges.offsets[e.b + 1];
  }
  // Every k-NN edge by its ends, for the local vote after the walk.
  Csr adjacency;
  adjacency.offsets.assign(n + 1, 0);
  for (const Edge& e : edges) {
    ++adjacency.offsets[e.a + 1];
    ++adjacency.offsets[e.b + 1];
  }
  std::partial_sum(adjacency.offsets.begin(), adjacency.offsets.end(), adjacency.offsets.begin());
  adjacency.indices.resize(2 * edges.size());
  {
    std::vector<Index> fill(adjacency.offsets.begin(), adjacency.offsets.end() - 1);
    for (const Edge& e : edges) {
      adjacency.indices[static_cast<std::size_t>(fill[e.a]++)] = e.b;
      adjacency.indices[static_cast<std::size_t>(fill[e.b]++)] = e.a;
    }
  }
  edges = {};
  std::partial_sum(tree_edges.offsets.begin(), tree_edges.offsets.end(), tree_edges.offsets.begin());
  tree_edges.indices.resize(2 * forest.size());
  {
    std::vector<Index> fill(tree_edges.offsets.begin(), tree_edges.offsets.end() - 1);
    for (const auto& [a, b] : forest) {
      tree_edges.indices[static_cast<std::size_t>(fill[a]++)] = b;
      tree_edges.indices[static_cast<std::size_t>(fill[b]++)] = a;
    }
  }
  forest = {};
  // Walk each tree from its lowest-numbered point, turning every normal to agree with its
  // parent's (the sign of the mirrored agreement), and list each tree's points.
  std::vector<char> done(n, 0);
  std::vector<char> negated(n, 0);
  auto flip = [&](std::size_t i) {
    for (int d = 0; d < 3; ++d) normals[3 * i + d] = -normals[3 * i + d];
    negated[i] ^= 1;
  };
  std::vector<Index> stack, members;
  double unused = 0;
  // Whether v's k-NN edges vote against its sign: their mirrored agreements sum below zero, by
  // more than a millionth of their magnitudes (rounding decides nothing).
  auto outvoted = [&](std::size_t v) {
    double score = 0, magnitude = 0, along = 0;
    for (Index a = adjacency.offsets[v]; a < adjacency.offsets[v + 1]; ++a) {
      const auto w = static_cast<std::size_t>(adjacency.indices[static_cast<std::size_t>(a)]);
      const double agreement = edge_agreement(xyz, normals, v, w, along);
      score += agreement;
      magnitude += std::fabs(agreement);
    }
    return score < -1e-6 * magnitude;
  };
  std::vector<Index> tree_start, grouped;  // each tree's points, one tree after another
  grouped.reserve(n);
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (done[seed]) continue;
    done[seed] = 1;
    tree_start.push_back(static_cast<Index>(grouped.size()));
    stack.assign(1, static_cast<Index>(seed));
    while (!stack.empty()) {
      const auto v = static_cast<std::size_t>(stack.back());
      stack.pop_back();
      grouped.push_back(static_cast<Index>(v));
      for (Index a = tree_edges.offsets[v]; a < tree_edges.offsets[v + 1]; ++a) {
        const auto w = static_cast<std::size_t>(tree_edges.indices[static_cast<std::size_t>(a)]);
        if (done[w]) continue;
        done[w] = 1;
        if (edge_agreement(xyz, normals, v, w, unused) < 0) flip(w);
        stack.push_back(static_cast<Index>(w));
      }
    }
  }
  tree_start.push_back(static_cast<Index>(grouped.size()));
  // The walk decides each sign by one edge, so a wrong turn (across a thin part, where normals
  // lie sideways) carries a whole branch with it: clusters of a few points turned against all
  // their surroundings. Then each point votes with its k-NN edges: it flips when the sum of its
  // mirrored agreements is negative (outvoted), and its neighbours vote again, first in, first
  // out from the points outvoted at first, in index order. The agreements are symmetric, so
  // each flip lowers the sum over all edges and the votes end; edges stay within a tree, so
  // the trees vote independently. O(E) on all cores (in the leaf order) plus O(k) a flip.
  std::vector<char> queued(n, 0);
  parallel_rows(
      n, [&](std::size_t i) { queued[i] = outvoted(i); }, tree.leaf_order());
  std::deque<Index> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (queued[i]) queue.push_back(static_cast<Index>(i));
  while (!queue.empty()) {
    const auto v = static_cast<std::size_t>(queue.front());
    queue.pop_front();
    queued[v] = 0;
    if (!outvoted(v)) continue;
    flip(v);
    for (Index a = adjacency.offsets[v]; a < adjacency.offsets[v + 1]; ++a) {
      const Index w = adjacency.indices[static_cast<std::size_t>(a)];
      if (queued[static_cast<std::size_t>(w)]) continue;
      queued[static_cast<std::size_t>(w)] = 1;
      queue.push_back(w);
    }
  }
  adjacency = {};
  for (std::size_t t = 0; t + 1 < tree_start.size(); ++t) {
    members.assign(grouped.begin() + tree_start[t], grouped.begin() + tree_start[t + 1]);
    // The global sign of the tree, by three votes in turn, each deciding where its lead is at
    // least a fifth of its weight: the enclosed volume (every point's), the extreme points'
    // (the hull's) and the mean normal up (+z; open, flat or saddle-like sheets), then the
    // extreme points' by any margin.
    const auto [vote, weight] = outward_vote(xyz, normals, members);  // sorts the members
    const auto [volume, volume_weight] = volume_vote(xyz, normals, spacing.data(), members);
    double up = 0;
    for (Index i : members) up += normals[3 * static_cast<std::size_t>(i) + 2];
    const bool inward = std::fabs(volume) > 0.2 * volume_weight     ? volume < 0
                        : std::fabs(vote) > 0.2 * weight || up == 0 ? vote < 0
                                                                    : up < 0;
    if (inward)
      for (Index i : members) flip(static_cast<std::size_t>(i));
  }
  return static_cast<std::size_t>(std::count(negated.begin(), negated.end(), 1));
}

}  // namespace

std::size_t orient_normals_mst(const KdTree& tree, double* normals, std::size_t k) {
  const std::size_t n = tree.size();
  for (std::size_t i = 0; i < 3 * n; ++i)
    if (!std::isfinite(normals[i]))
      throw InvalidInput("normal " + std::to_string(i / 3) + " has a non-finite value " +
                         io::detail::format_double(normals[i]));
  if (n == 1) {
    const bool flip = normals[2] < 0;
    if (flip)
      for (int d = 0; d < 3; ++d) normals[d] = -normals[d];
    return flip ? 1 : 0;
  }
  return orient_on_graph(tree, normals, knn_graph(tree, std::min(k + 1, n)));  // +1: each point finds itself first
}

std::vector<double> normals_pca(const KdTree& tree, std::size_t k) { return pca_normals(tree, k, nullptr); }

std::vector<double> normals_jet(const KdTree& tree, std::size_t k, int degree) {
  return jet_normals(tree, k, degree, nullptr);
}

std::vector<double> oriented_normals(const KdTree& tree, std::size_t k, int degree) {
  KnnGraph knn;
  knn.width = std::min(k + 1, tree.size());
  std::vector<double> normals = degree == 0 ? pca_normals(tree, k, &knn) : jet_normals(tree, k, degree, &knn);
  orient_on_graph(tree, normals.data(), std::move(knn));
  return normals;
}

std::size_t orient_normals_towards(const double* xyz, std::size_t n, double* normals, const double viewpoint[3]) {
  std::size_t flipped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0;
    for (int d = 0; d < 3; ++d) s += normals[3 * i + d] * (viewpoint[d] - xyz[3 * i + d]);
    if (s < 0) {
      for (int d = 0; d < 3; ++d) normals[3 * i + d] = -normals[3 * i + d];
      ++flipped;
    }
  }
  return flipped;
}

namespace {
std::vector<Index> indices_where(const std::vector<char>& keep) {
  std::vector<Index> out;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) out.push_back(static_cast<Index>(i));
  return out;
}
}  // namespace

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

XyzData read_xyz(const std::string& path) {
  using namespace io::detail;
  const std::string buf = read_file(path);
  const char* b = buf.data();
  const char* e = b + buf.size();
  LineReader lines(b, b, e, 0, detect_eol(b, e), '#', false);
  XyzData out;
  Line ln;
  int columns = 0;
  double v[6];
  while (lines.next(ln)) {
    Tokens tk(ln);
    std::string_view t;
    int c = 0;
    while (tk.next(t)) {
      if (c == 6)
        throw FormatError(path, ln.number, ln.offset_of(t.data()),
                          "more than 6 values on an XYZ line (expected x y z [nx ny nz])");
      if (!to_double(t, v[c]))
        throw FormatError(path, ln.number, ln.offset_of(t.data()), "non-numeric token " + quoted(t));
      if (c < 3 && !std::isfinite(v[c]))
        throw FormatError(
            path, ln.number, ln.offset_of(t.data()),
            "point " + std::to_string(out.points.size() / 3) + " has a non-finite coordinate " + quoted(t));
      ++c;
    }
    if (columns == 0) {
      if (c != 3 && c != 6)
        throw FormatError(path, ln.number, ln.offset,
                          "an XYZ line holds 3 (x y z) or 6 (x y z nx ny nz) values, not " + std::to_string(c));
      columns = c;
    } else if (c != columns) {
      throw FormatError(path, ln.number, ln.offset,
                        "point " + std::to_string(out.points.size() / 3) + " has " + std::to_string(c) +
                            " values but the first line has " + std::to_string(columns));
    }
    out.points.insert(out.points.end(), v, v + 3);
    if (columns == 6) out.normals.insert(out.normals.end(), v + 3, v + 6);
  }
  return out;
}

void write_xyz(const std::string& path, const double* xyz, const double* normals, std::size_t n) {
  using io::detail::format_double;
  std::string text;
  text.reserve(n * (normals ? 120 : 60));
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) (text += d ? " " : "") += format_double(xyz[3 * i + d]);
    if (normals)
      for (int d = 0; d < 3; ++d) (text += " ") += format_double(normals[3 * i + d]);
    text += '\n';
  }
  replace_file(path, text);
}

}  // namespace shapekit::pointcloud
