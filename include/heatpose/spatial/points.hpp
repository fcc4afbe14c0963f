// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file spatial/points.hpp
/// Point-set helpers over 3xN matrices (one point per column, object frame, model units):
/// centroid, axis-aligned bounding box and the exact diameter.
///
/// `point_diameter` is BOP's object diameter: max_{i,j} ||p_i - p_j|| over the model's
/// vertices (bop_toolkit `misc.calc_pts_diameter`), computed exactly but without the
/// O(N^2) loop: a lower bound L from extreme points and double-normal iterations, then only
/// points with ||p - c|| + R > L (c = box centre, R = max ||p - c||) can be in a longer pair,
/// and each of them runs a branch-and-bound farthest-point query on a kd-tree of those points.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/spatial/kdtree.hpp"

namespace heatpose {

/// The mean of the columns, (1/N) sum_i p_i. Zero for N = 0; NaN if points is not 3xN.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, 3, 1> centroid(const Eigen::MatrixBase<Derived>& points) {
  using Scalar = typename Derived::Scalar;
  static_assert(Derived::RowsAtCompileTime == 3 || Derived::RowsAtCompileTime == Eigen::Dynamic,
                "centroid: points must be 3xN");
  if (points.rows() != 3) return Eigen::Matrix<Scalar, 3, 1>::Constant(std::numeric_limits<Scalar>::quiet_NaN());
  if (points.cols() == 0) return Eigen::Matrix<Scalar, 3, 1>::Zero();
  return points.rowwise().sum() / static_cast<Scalar>(points.cols());
}

/// An axis-aligned box [min, max]. For an empty point set min = +inf and max = -inf.
template <typename Scalar>
struct BoundingBox {
  Eigen::Matrix<Scalar, 3, 1> min = Eigen::Matrix<Scalar, 3, 1>::Constant(std::numeric_limits<Scalar>::infinity());
  Eigen::Matrix<Scalar, 3, 1> max = Eigen::Matrix<Scalar, 3, 1>::Constant(-std::numeric_limits<Scalar>::infinity());

  bool empty() const { return (min.array() > max.array()).any(); }
  /// Edge lengths max - min (zero for an empty box).
  Eigen::Matrix<Scalar, 3, 1> size() const {
    return empty() ? Eigen::Matrix<Scalar, 3, 1>::Zero() : Eigen::Matrix<Scalar, 3, 1>(max - min);
  }
  /// (min + max) / 2 (zero for an empty box).
  Eigen::Matrix<Scalar, 3, 1> center() const {
    return empty() ? Eigen::Matrix<Scalar, 3, 1>::Zero() : Eigen::Matrix<Scalar, 3, 1>((min + max) / Scalar(2));
  }
  /// Length of the box diagonal.
  Scalar diagonal() const { return size().norm(); }
};

/// The tightest axis-aligned box around the points (the empty box if not 3xN).
template <typename Derived>
BoundingBox<typename Derived::Scalar> bounding_box(const Eigen::MatrixBase<Derived>& points) {
  static_assert(Derived::RowsAtCompileTime == 3 || Derived::RowsAtCompileTime == Eigen::Dynamic,
                "bounding_box: points must be 3xN");
  BoundingBox<typename Derived::Scalar> box;
  if (points.cols() == 0 || points.rows() != 3) return box;  // the empty box
  box.min = points.rowwise().minCoeff();
  box.max = points.rowwise().maxCoeff();
  return box;
}

namespace detail {

/// Exact diameter by the plain O(N^2) loop (small N, and the tests' oracle).
template <typename Scalar>
Scalar brute_force_diameter(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& p) {
  Scalar best = 0;
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    for (Eigen::Index j = i + 1; j < p.cols(); ++j) {
      const Scalar dx = p(0, i) - p(0, j), dy = p(1, i) - p(1, j), dz = p(2, i) - p(2, j);
      best = std::max(best, dx * dx + (dy * dy + dz * dz));
    }
  return std::sqrt(best);
}

}  // namespace detail

namespace detail {
namespace diameter {

/// A lower bound on the squared diameter of the 3xN `p` (N > 1): extreme points along 13
/// directions, then a few double-normal steps. (Loops, not Eigen's partial reductions: each
/// of those is a template family to compile.)
template <typename Scalar>
Scalar lower_bound2(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& p) {
  const Eigen::Index n = p.cols();
  auto dist2 = [&p](Eigen::Index i, Eigen::Index j) {
    const Scalar dx = p(0, i) - p(0, j), dy = p(1, i) - p(1, j), dz = p(2, i) - p(2, j);
    return dx * dx + (dy * dy + dz * dz);  // Eigen's squaredNorm order: bit-identical to it
  };
  auto farthest_from = [&](Eigen::Index a, Scalar& d2_out) {
    Eigen::Index best = a;
    Scalar d2 = -1;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Scalar d = dist2(a, i);
      if (d > d2) d2 = d, best = i;
    }
    d2_out = d2;
    return best;
  };
  const Scalar dirs[13][3] = {{1, 0, 0}, {0, 1, 0},  {0, 0, 1}, {1, 1, 0},  {1, -1, 0}, {1, 0, 1}, {1, 0, -1},
                              {0, 1, 1}, {0, 1, -1}, {1, 1, 1}, {1, 1, -1}, {1, -1, 1}, {-1, 1, 1}};
  Scalar best2 = 0;
  for (const auto& d : dirs) {
    Eigen::Index lo = 0, hi = 0;
    Scalar lo_v = std::numeric_limits<Scalar>::infinity(), hi_v = -lo_v;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Scalar v = d[0] * p(0, i) + d[1] * p(1, i) + d[2] * p(2, i);
      if (v < lo_v) lo_v = v, lo = i;
      if (v > hi_v) hi_v = v, hi = i;
    }
    best2 = std::max(best2, dist2(lo, hi));
  }
  Scalar d2 = 0;
  Eigen::Index a = farthest_from(0, d2);
  for (int iter = 0; iter < 4; ++iter) {
    const Eigen::Index b = farthest_from(a, d2);
    if (!(d2 > best2) && iter > 0) break;
    best2 = std::max(best2, d2);
    a = b;
  }
  return best2;
}

/// The points that can end a pair longer than sqrt(best2), in decreasing distance r from the
/// box centre (a pair longer than L needs r_p + r_q > L, hence r_p > L - R), with their r
/// and the rounding slack of r.
template <typename Scalar>
std::vector<Eigen::Index> candidates(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& p, Scalar best2,
                                     std::vector<Scalar>& r, Scalar& slack) {
  const Eigen::Index n = p.cols();
  Scalar c[3];
  for (int k = 0; k < 3; ++k) {
    Scalar lo_v = p(k, 0), hi_v = p(k, 0);
    for (Eigen::Index i = 1; i < n; ++i) lo_v = std::min(lo_v, p(k, i)), hi_v = std::max(hi_v, p(k, i));
    c[k] = (lo_v + hi_v) / Scalar(2);
  }
  r.assign(static_cast<std::size_t>(n), Scalar(0));
  Scalar big_r = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Scalar dx = p(0, i) - c[0], dy = p(1, i) - c[1], dz = p(2, i) - c[2];
    r[static_cast<std::size_t>(i)] = std::sqrt(dx * dx + (dy * dy + dz * dz));
    big_r = std::max(big_r, r[static_cast<std::size_t>(i)]);
  }
  // Relative slack so rounding in r never drops a true candidate.
  slack = Scalar(8) * std::numeric_limits<Scalar>::epsilon() * (big_r + Scalar(1));
  std::vector<Eigen::Index> order;
  const Scalar lower = std::sqrt(best2);
  for (Eigen::Index i = 0; i < n; ++i)
    if (r[static_cast<std::size_t>(i)] + big_r + slack > lower) order.push_back(i);
  std::sort(order.begin(), order.end(), [&r](Eigen::Index a, Eigen::Index b) {
    return r[static_cast<std::size_t>(a)] > r[static_cast<std::size_t>(b)];
  });
  return order;
}

}  // namespace diameter
}  // namespace detail

/// The exact maximum pairwise distance max_{i,j} ||p_i - p_j|| (BOP's model diameter).
/// 0 for N <= 1; NaN if any coordinate is not finite or points is not 3xN. Typical cost
/// O(N log N) (worst case, e.g. all points on one sphere, stays far below N^2 thanks to the
/// box bounds).
template <typename Derived>
typename Derived::Scalar point_diameter(const Eigen::MatrixBase<Derived>& points) {
  using Scalar = typename Derived::Scalar;
  using Matrix3X = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;
  static_assert(Derived::RowsAtCompileTime == 3 || Derived::RowsAtCompileTime == Eigen::Dynamic,
                "point_diameter: points must be 3xN");
  if (points.rows() != 3) return std::numeric_limits<Scalar>::quiet_NaN();
  const Eigen::Index n = points.cols();
  if (n <= 1) return Scalar(0);
  const Matrix3X p = points;
  for (Eigen::Index i = 0; i < p.size(); ++i)
    if (!std::isfinite(p.data()[i])) return std::numeric_limits<Scalar>::quiet_NaN();
  if (n <= 64) return detail::brute_force_diameter(p);
  Scalar best2 = detail::diameter::lower_bound2(p);
  std::vector<Scalar> r;
  Scalar slack = 0;
  const std::vector<Eigen::Index> order = detail::diameter::candidates(p, best2, r, slack);
  Matrix3X candidates(3, static_cast<Eigen::Index>(order.size()));
  for (std::size_t i = 0; i < order.size(); ++i) candidates.col(static_cast<Eigen::Index>(i)) = p.col(order[i]);
  const KdTree<Scalar> tree(candidates);
  for (std::size_t i = 0; i < order.size(); ++i) {
    // Partners of later (smaller-r) candidates were already tried against earlier ones.
    const Scalar ri = r[static_cast<std::size_t>(order[i])];
    if (!(ri + ri + slack > std::sqrt(best2))) break;
    const Neighbor<Scalar> far = tree.farthest(candidates.col(static_cast<Eigen::Index>(i)), best2);
    if (far.index >= 0) best2 = far.squared_distance;
  }
  return std::sqrt(best2);
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_POINTS(EXTERN, S)                                                                    \
  EXTERN template Eigen::Matrix<S, 3, 1> centroid(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&); \
  EXTERN template BoundingBox<S> bounding_box(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&);     \
  EXTERN template S point_diameter(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_POINTS(extern, float)
HEATPOSE_INSTANTIATE_POINTS(extern, double)
#endif

}  // namespace heatpose
