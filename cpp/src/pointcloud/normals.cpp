// Normals from each point's neighbourhood: PCA's direction of least variance and the normal of
// a least-squares height polynomial (jet) in the PCA frame.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "pointcloud/detail.hpp"
#include "shapekit/error.hpp"

namespace shapekit::pointcloud {

using detail::check_k;
using detail::kGrain;
using detail::KnnGraph;

namespace {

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

namespace detail {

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

}  // namespace detail

std::vector<double> normals_pca(const KdTree& tree, std::size_t k) { return detail::pca_normals(tree, k, nullptr); }

std::vector<double> normals_jet(const KdTree& tree, std::size_t k, int degree) {
  return detail::jet_normals(tree, k, degree, nullptr);
}

}  // namespace shapekit::pointcloud
