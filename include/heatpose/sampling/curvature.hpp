// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file sampling/curvature.hpp
/// Per-point surface variation (Pauly, Gross, Kobbelt, "Efficient simplification of
/// point-sampled surfaces", 2002), the value PCL reports as `curvature`:
///
///     sigma(p) = lambda_0 / (lambda_0 + lambda_1 + lambda_2),  lambda_0 <= lambda_1 <= lambda_2
///
/// the eigenvalues of the covariance C = (1/k) sum_j (q_j - mean)(q_j - mean)^T of the k
/// nearest points of p (p itself included; among points tied at the k-th distance, those of
/// smaller column index). 0 on a flat patch, at most 1/3 (isotropic), and 0 (not NaN) when
/// all k neighbours coincide. The covariance is accumulated in double, shifted by p; lambda_0
/// comes from a closed-form symmetric 3x3 solver (sampling/detail/surface_variation.hpp,
/// accurate to ~eps tr(C) also for planar and linear neighbourhoods).
///
/// The neighbours come from KdTree::for_each_k_nearest (all points queried in leaf order,
/// each search seeded with a bound from the previous one), so no per-point allocation.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/expected.hpp"
#include "heatpose/sampling/detail/surface_variation.hpp"
#include "heatpose/spatial/kdtree.hpp"

namespace heatpose {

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
  const Scalar* x = index.leaf_coordinates(0);
  const Scalar* y = index.leaf_coordinates(1);
  const Scalar* z = index.leaf_coordinates(2);
  const std::vector<Eigen::Index>& order = index.leaf_order();
  index.for_each_k_nearest(knn, [&](Eigen::Index pos, const typename KdTree<Scalar>::LeafNeighbor* neighbors,
                                    std::size_t count) {
    const auto i = static_cast<std::size_t>(pos);
    const double origin[3] = {static_cast<double>(x[i]), static_cast<double>(y[i]), static_cast<double>(z[i])};
    curvature[order[i]] = static_cast<Scalar>(detail::surface_variation_of(x, y, z, neighbors, count, origin));
  });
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
