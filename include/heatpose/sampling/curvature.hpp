// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file sampling/curvature.hpp
/// Per-point surface variation (Pauly, Gross, Kobbelt, "Efficient simplification of
/// point-sampled surfaces", 2002), the value PCL reports as `curvature`:
///
///     sigma(p) = lambda_0 / (lambda_0 + lambda_1 + lambda_2),  lambda_0 <= lambda_1 <= lambda_2
///
/// the eigenvalues of the covariance C = (1/k) sum_j (q_j - mean)(q_j - mean)^T of the k
/// nearest points of p (p itself included). 0 on a flat patch, at most 1/3 (isotropic), and
/// 0 (not NaN) when all k neighbours coincide. The covariance is accumulated in double, the
/// eigenvalues come from the closed-form symmetric 3x3 solver.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/spatial/kdtree.hpp"

namespace heatpose {

namespace detail {

/// Surface variation of the points `neighbors` (columns of `p`), in double.
template <typename Scalar>
double surface_variation(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& p,
                         const std::vector<Neighbor<Scalar>>& neighbors) {
  // Shift by the first neighbour so the sums do not cancel catastrophically far from 0.
  const Eigen::Vector3d origin = p.col(neighbors.front().index).template cast<double>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  for (const auto& n : neighbors) {
    const Eigen::Vector3d q = p.col(n.index).template cast<double>() - origin;
    sum += q;
    outer.template selfadjointView<Eigen::Lower>().rankUpdate(q);
  }
  const double inv = 1.0 / static_cast<double>(neighbors.size());
  const Eigen::Vector3d mean = sum * inv;
  Eigen::Matrix3d cov = outer.template selfadjointView<Eigen::Lower>();
  cov = cov * inv - mean * mean.transpose();
  const double trace = cov.trace();
  if (!(trace > 0)) return 0.0;
  Eigen::Vector3d values;
  Eigen::Matrix3d vectors;
  if (!linalg_symmetric_eigen(cov, values, vectors)) return 0.0;
  const double lambda0 = std::max(0.0, values(0));
  return std::min(lambda0 / trace, 1.0 / 3.0);
}

}  // namespace detail

/// Surface variation of every point using its `knn` nearest points (clamped to N; knn >= 3
/// needed for a meaningful value, smaller is an error). Reuses `tree` if given (it must index
/// `points`). Errors (InvalidArgument): no points, knn < 3, non-finite points.
template <typename Scalar>
Expected<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> point_curvature(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& points,
                                                                   int knn = 30, const KdTree<Scalar>* tree = nullptr) {
  if (points.cols() == 0) return Error{ErrorCode::InvalidArgument, "point_curvature: no points"};
  if (knn < 3) return Error{ErrorCode::InvalidArgument, "point_curvature: knn must be >= 3"};
  if (!points.allFinite()) return Error{ErrorCode::InvalidArgument, "point_curvature: non-finite point"};
  if (tree != nullptr && &tree->points() != &points)
    return Error{ErrorCode::InvalidArgument, "point_curvature: tree must index these points (the same matrix object)"};
  std::optional<KdTree<Scalar>> own;
  if (!tree) own.emplace(points);
  const KdTree<Scalar>& index = tree ? *tree : *own;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> curvature(points.cols());
  std::vector<Neighbor<Scalar>> neighbors;
  neighbors.reserve(static_cast<std::size_t>(knn));
  // Queries in the tree's leaf order: consecutive queries touch the same nodes.
  for (const Eigen::Index i : index.leaf_order()) {
    index.k_nearest(points.col(i), knn, neighbors);
    curvature[i] = static_cast<Scalar>(detail::surface_variation(points, neighbors));
  }
  return curvature;
}

/// Overload for any Eigen expression (evaluated into a 3xN matrix first).
template <typename Derived>
Expected<Eigen::Matrix<typename Derived::Scalar, Eigen::Dynamic, 1>> point_curvature(
    const Eigen::MatrixBase<Derived>& points, int knn = 30) {
  if (points.rows() != 3) return Error{ErrorCode::InvalidArgument, "point_curvature: points must be 3xN"};
  const Eigen::Matrix<typename Derived::Scalar, 3, Eigen::Dynamic> evaluated = points;
  return point_curvature<typename Derived::Scalar>(evaluated, knn, nullptr);
}

}  // namespace heatpose
