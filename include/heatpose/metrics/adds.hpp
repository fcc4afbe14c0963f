// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/adds.hpp
/// ADD-S, the average closest-point distance for objects with indistinguishable views
/// (Hinterstoisser et al., ACCV 2012; "ADI" in bop_toolkit's `pose_error.adi`):
///
///     ADD-S(est, gt) = 1/N sum_i min_j || (R_g x_i + t_g) - (R_e x_j + t_e) ||
///
/// For every model point under the TRUE pose, the distance to the nearest model point under
/// the ESTIMATED pose (the direction bop_toolkit and PoseCNN use; the metric is not
/// symmetric in est/gt). Exact: the nearest neighbour comes from a kd-tree, never an
/// approximation. Because a rigid motion preserves distances, the tree is built over the
/// points in the object frame and every query is moved into the estimate's object frame,
///
///     q_i = R_e^T (R_g x_i + t_g - t_e) = (R_e^T R_g) x_i + R_e^T (t_g - t_e),
///
/// so one tree answers any number of poses (see metrics/object_model.hpp, which keeps it).
/// `adds_error` below builds a tree per call; score many poses of one model with
/// `ObjectModel` instead.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/metrics/detail/validate.hpp"
#include "heatpose/spatial/kdtree.hpp"

namespace heatpose {

namespace detail {

/// ADD-S against a tree over the object-frame model points, whose own points are the
/// queries (ADD-S sums over the same model points), asked in the tree's leaf order: the
/// moved points keep their neighbours, so consecutive searches visit the same nodes and
/// leaves (the ordering comes with the tree; no separate sort). No input checks.
template <typename Scalar>
Scalar adds_error_with_tree(const KdTree<Scalar>& tree, const Pose<Scalar>& estimate, const Pose<Scalar>& truth) {
  const Eigen::Matrix<Scalar, 3, 3> M = estimate.R.transpose() * truth.R;
  const Eigen::Matrix<Scalar, 3, 1> c = estimate.R.transpose() * (truth.t - estimate.t);
  const Scalar* x = tree.leaf_coordinates(0);
  const Scalar* y = tree.leaf_coordinates(1);
  const Scalar* z = tree.leaf_coordinates(2);
  double sum = 0;  // float sums in double (see add_error_unchecked)
  const auto n = static_cast<std::size_t>(tree.size());
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix<Scalar, 3, 1> q = M * Eigen::Matrix<Scalar, 3, 1>(x[i], y[i], z[i]) + c;
    sum += std::sqrt(static_cast<double>(tree.nearest(q).squared_distance));
  }
  return static_cast<Scalar>(sum / static_cast<double>(n));
}

}  // namespace detail

/// ADD-S (see the file comment). `points` is 3xN in the object frame, any Eigen expression.
/// Builds a kd-tree over the points (O(N log N)) and answers N exact nearest-neighbour
/// queries. Errors (InvalidArgument): no points, not 3 rows, a non-finite point or pose.
template <typename Derived, typename Scalar>
Expected<Scalar> adds_error(const Eigen::MatrixBase<Derived>& points, const Pose<Scalar>& estimate,
                            const Pose<Scalar>& truth) {
  if (Status s = detail::validate_metric_points(points, "adds_error"); !s) return s.error();
  if (Status s = detail::validate_metric_poses(estimate, truth, "adds_error"); !s) return s.error();
  if (Status s = detail::validate_adds_estimate(estimate, "adds_error"); !s) return s.error();
  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> model = points.template cast<Scalar>();
  const KdTree<Scalar> tree(model, 32);
  return detail::adds_error_with_tree(tree, estimate, truth);
}

}  // namespace heatpose
