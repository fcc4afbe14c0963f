// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/adds.hpp
/// ADD-S, the average closest-point distance for objects with indistinguishable views
/// (Hinterstoisser et al., ACCV 2012; "ADI" in bop_toolkit's `pose_error.adi`):
///
///     ADD-S(est, gt) = 1/N sum_i min_j || (R_g x_i + t_g) - (R_e x_j + t_e) ||
///
/// For every model point under the TRUE pose, the distance to the nearest model point under
/// the ESTIMATED pose (the direction bop_toolkit and PoseCNN use; the metric is not
/// symmetric in est/gt). Exact: every nearest neighbour is proven, never approximated.
/// Because a rigid motion preserves distances, the model is indexed once in the object frame
/// and every query is moved into the estimate's object frame,
///
///     q_i = R_e^T (R_g x_i + t_g - t_e) = (R_e^T R_g) x_i + R_e^T (t_g - t_e),
///
/// so one index answers any number of poses (see metrics/object_model.hpp, which keeps it).
/// The index is a UniformGrid (a block of cells around each query, proven by the distance to
/// the block's faces; 2-3x faster than a kd-tree here), with a KdTree for queries far from
/// every model point. `adds_error` below builds the grid per call; score many poses of one
/// model with `ObjectModel` instead.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Core>

#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/metrics/detail/validate.hpp"
#include "heatpose/spatial/kdtree.hpp"
#include "heatpose/spatial/uniform_grid.hpp"

namespace heatpose {

namespace detail {

/// ADD-S with the model's own points as queries (ADD-S sums over the model points), each
/// moved into the estimate's frame, q = M x + c. `grid` indexes the model (object frame);
/// the queries are its points in cell order, so consecutive ones stay close. Each is
/// answered by the grid's block search (UniformGrid::nearest_in_block, the block sized from
/// the previous answer and widened up to 12 cells), else by `tree`, or by
/// a kd-tree over `model` built on the first such query (a far-off estimate). After a miss
/// the next 32 queries go to the tree directly. No input checks.
template <typename Scalar, typename Derived>
Scalar adds_error_with_grid(const UniformGrid<Scalar>& grid, const Eigen::MatrixBase<Derived>& model,
                            const KdTree<Scalar>* tree, const Pose<Scalar>& estimate, const Pose<Scalar>& truth) {
  // Up to 12 cells: on 40k-point shells with estimates ~9 mm off, even such blocks cost less
  // than a tree search (and far less than building a tree).
  constexpr int kMaxBlockRadius = 12;
  const Eigen::Matrix<Scalar, 3, 3> M = estimate.R.transpose() * truth.R;
  const Eigen::Matrix<Scalar, 3, 1> c = estimate.R.transpose() * (truth.t - estimate.t);
  const Scalar* x = grid.coordinates(0);
  const Scalar* y = grid.coordinates(1);
  const Scalar* z = grid.coordinates(2);
  const double h = static_cast<double>(grid.cell_size());
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> own_points;
  std::optional<KdTree<Scalar>> own_tree;
  int radius = 1, skip = 0;
  double sum = 0;  // float sums in double (see add_error_unchecked)
  const auto n = static_cast<std::size_t>(grid.size());
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix<Scalar, 3, 1> q = M * Eigen::Matrix<Scalar, 3, 1>(x[i], y[i], z[i]) + c;
    Scalar d = 0;
    bool found = false;
    if (skip > 0) {
      --skip;
    } else {
      for (int r = radius; !found && r <= kMaxBlockRadius; ++r) found = grid.nearest_in_block(q, r, d);
      if (!found) skip = 32;
    }
    if (!found) {
      if (tree == nullptr) {
        own_points = model.template cast<Scalar>();
        own_tree.emplace(own_points, 32);
        tree = &*own_tree;
      }
      d = tree->nearest(q).squared_distance;
    }
    const double root = std::sqrt(static_cast<double>(d));
    sum += root;
    // The next block: wide enough that this distance would fit inside it.
    radius = h > 0 ? static_cast<int>(std::min<double>(kMaxBlockRadius, std::max(1.0, std::ceil(root / h)))) : 1;
  }
  return static_cast<Scalar>(sum / static_cast<double>(n));
}

/// ADD-S against a kd-tree over the object-frame model points, whose own points are the
/// queries, asked in the tree's leaf order (the fallback when the points cannot be gridded:
/// their squared distances overflow). No input checks.
template <typename Scalar>
Scalar adds_error_with_tree(const KdTree<Scalar>& tree, const Pose<Scalar>& estimate, const Pose<Scalar>& truth) {
  const Eigen::Matrix<Scalar, 3, 3> M = estimate.R.transpose() * truth.R;
  const Eigen::Matrix<Scalar, 3, 1> c = estimate.R.transpose() * (truth.t - estimate.t);
  const Scalar* x = tree.leaf_coordinates(0);
  const Scalar* y = tree.leaf_coordinates(1);
  const Scalar* z = tree.leaf_coordinates(2);
  double sum = 0;
  const auto n = static_cast<std::size_t>(tree.size());
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix<Scalar, 3, 1> q = M * Eigen::Matrix<Scalar, 3, 1>(x[i], y[i], z[i]) + c;
    sum += std::sqrt(static_cast<double>(tree.nearest(q).squared_distance));
  }
  return static_cast<Scalar>(sum / static_cast<double>(n));
}

}  // namespace detail

/// ADD-S (see the file comment). `points` is 3xN in the object frame, any Eigen expression.
/// Buckets the points in a uniform grid (O(N), no copy of the input besides the grid's own)
/// and answers N exact nearest-neighbour queries from it, with a kd-tree for queries far
/// from every point. Errors (InvalidArgument): no points, not 3 rows, a non-finite point or
/// pose.
template <typename Derived, typename Scalar>
Expected<Scalar> adds_error(const Eigen::MatrixBase<Derived>& points, const Pose<Scalar>& estimate,
                            const Pose<Scalar>& truth) {
  if (Status s = detail::validate_metric_points(points, "adds_error"); !s) return s.error();
  if (Status s = detail::validate_metric_poses(estimate, truth, "adds_error"); !s) return s.error();
  if (Status s = detail::validate_adds_estimate(estimate, "adds_error"); !s) return s.error();
  // The grid checks usable() itself: points it rejects (an overflowing range) leave it empty.
  const UniformGrid<Scalar> grid(points, 1);
  if (grid.size() > 0) return detail::adds_error_with_grid<Scalar>(grid, points, nullptr, estimate, truth);
  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> model = points.template cast<Scalar>();
  const KdTree<Scalar> tree(model, 32);
  return detail::adds_error_with_tree(tree, estimate, truth);
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_ADDS(EXTERN, S)                                                            \
  EXTERN template Expected<S> adds_error(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, \
                                         const Pose<S>&, const Pose<S>&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_ADDS(extern, float)
HEATPOSE_INSTANTIATE_ADDS(extern, double)
#endif

}  // namespace heatpose
