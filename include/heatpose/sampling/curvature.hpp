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
/// The neighbours come from UniformGrid::for_each_k_nearest (the queries of a cell share its
/// 3x3x3 block of cells, ~2x faster than a tree on surface and volume samples), or from
/// KdTree::for_each_k_nearest when a tree is given or the grid would suit the points badly
/// (UniformGrid::k_nearest_cost: heavy clusters, many duplicates). Both are exact with the
/// same tie rule, so the neighbour sets are the same; the covariance sums them in another
/// order, so the two paths agree to rounding (~1e-16 on sigma), not bit for bit.
#pragma once

#include <algorithm>
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/expected.hpp"
#include "heatpose/sampling/detail/surface_variation.hpp"
#include "heatpose/spatial/kdtree.hpp"
#include "heatpose/spatial/uniform_grid.hpp"

namespace heatpose {

/// Surface variation of every point using its `knn` nearest points (clamped to N; knn >= 3
/// needed for a meaningful value, smaller is an error). Searches `tree` if given (it must
/// index `points`), else a UniformGrid (or a KdTree it builds, see the file comment). Errors (InvalidArgument): no points, knn < 3, non-finite points.
template <typename Scalar>
Expected<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> point_curvature(
    const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& points, int knn = 30, const KdTree<Scalar>* tree = nullptr) {
  if (points.cols() == 0) return Error{ErrorCode::InvalidArgument, "point_curvature: no points"};
  if (knn < 3) return Error{ErrorCode::InvalidArgument, "point_curvature: knn must be >= 3"};
  if (!points.allFinite()) return Error{ErrorCode::InvalidArgument, "point_curvature: non-finite point"};
  if (tree != nullptr && &tree->points() != &points)
    return Error{ErrorCode::InvalidArgument, "point_curvature: tree must index these points (the same matrix object)"};
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> curvature(points.cols());
  const auto accumulate = [&curvature](const Scalar* x, const Scalar* y, const Scalar* z, const Eigen::Index* order) {
    return [&curvature, x, y, z, order](Eigen::Index pos, const auto* neighbors, std::size_t count) {
      const auto i = static_cast<std::size_t>(pos);
      const double origin[3] = {static_cast<double>(x[i]), static_cast<double>(y[i]), static_cast<double>(z[i])};
      curvature[order[i]] = static_cast<Scalar>(detail::surface_variation_of(x, y, z, neighbors, count, origin));
    };
  };
  if (!tree) {
    // ~k/2 points per cell (measured best at k = 30 on surface samples): the 3x3x3 block then
    // holds ~4-5 k, and few queries need a wider one. Points the grid rejects (an overflowing
    // range) leave it empty.
    const UniformGrid<Scalar> grid(points, std::max(1, knn / 2));
    // A kd-tree query evaluates ~4-5 k points; keep the grid unless its blocks are far fuller.
    if (grid.size() > 0 && grid.k_nearest_cost() <= 16.0 * knn + 64.0) {
      grid.for_each_k_nearest(knn,
                              accumulate(grid.coordinates(0), grid.coordinates(1), grid.coordinates(2), grid.order()));
      return curvature;
    }
  }
  std::optional<KdTree<Scalar>> own;
  if (!tree) own.emplace(points);
  const KdTree<Scalar>& index = tree ? *tree : *own;
  index.for_each_k_nearest(knn, accumulate(index.leaf_coordinates(0), index.leaf_coordinates(1),
                                           index.leaf_coordinates(2), index.leaf_order().data()));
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

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_CURVATURE(EXTERN, S)                                   \
  EXTERN template Expected<Eigen::Matrix<S, Eigen::Dynamic, 1>> point_curvature<S>( \
      const Eigen::Matrix<S, 3, Eigen::Dynamic>&, int, const KdTree<S>*);           \
  EXTERN template Expected<Eigen::Matrix<S, Eigen::Dynamic, 1>> point_curvature(    \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, int);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_CURVATURE(extern, float)
HEATPOSE_INSTANTIATE_CURVATURE(extern, double)
#endif

}  // namespace heatpose
