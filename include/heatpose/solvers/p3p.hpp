// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file solvers/p3p.hpp
/// Minimal absolute pose from three 2D-3D correspondences. Two solvers of the same equations:
///   - p3p_ding (the default of p3p(), p3p_bearings(), RANSAC's minimal samples and EPnP's
///     small-n path): Ding, Yang, Larsson, Sattler and Kukelova, "Revisiting the P3P
///     Problem", CVPR 2023;
///   - p3p_lambda_twist: Persson and Nordberg, "Lambda Twist: An Accurate Fast Robust
///     Perspective Three Point (P3P) Solver", ECCV 2018.
///
/// With unit bearing vectors y_i (camera frame) and object points X_i, the depths
/// lambda_i > 0 of the points along their rays satisfy, for every pair (i, j),
///
///     lambda_i^2 + lambda_j^2 - 2 (y_i . y_j) lambda_i lambda_j = ||X_i - X_j||^2.
///
/// Two homogeneous combinations of these quadrics span a pencil; a real root of the cubic
/// det(pencil) = 0 makes the conic degenerate, i.e. a pair of planes through the origin.
/// Lambda Twist finds the planes from the member's eigen-decomposition; Ding et al. divide
/// by the longest side (so the pencil's entries stay bounded), take one real root in closed
/// form and split the member with its adjugate (no eigen-decomposition). Intersecting each
/// plane with a quadric gives a quadratic, hence at most 4 solutions; each is polished by
/// Newton steps on the three equations, and the pose follows from the two triangles. Both
/// find the same solutions (tests: against a brute-force scan of the depth equations).
/// The pose maps object to camera: p_cam = R p_obj + t.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/camera_list.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/solvers/detail/p3p.hpp"

namespace heatpose {

/// Up to four poses from a P3P problem (no heap). `count == 0` when the three object points
/// are collinear or coincident, the rays are degenerate or no real solution exists.
template <typename Scalar>
struct P3pSolutions {
  std::array<Pose<Scalar>, 4> poses{};
  int count = 0;

  int size() const { return count; }
  bool empty() const { return count == 0; }
  const Pose<Scalar>& operator[](int i) const {
    HEATPOSE_ASSERT(i >= 0 && i < count, "P3pSolutions: index out of range");
    return poses[static_cast<std::size_t>(i)];
  }
  const Pose<Scalar>* begin() const { return poses.data(); }
  const Pose<Scalar>* end() const { return poses.data() + count; }
};
using P3pSolutionsF = P3pSolutions<float>;
using P3pSolutionsD = P3pSolutions<double>;

/// Ding et al.'s P3P on raw doubles, the form RANSAC's hypotheses use (no checks, no
/// allocation): three object points and three UNIT bearing vectors (camera frame). Writes up
/// to 4 poses p_cam = R p_obj + t into `poses` and returns their count (0: degenerate, no
/// solution).
HEATPOSE_COMPILE_ON_USE
int p3p_ding(const Eigen::Vector3d points[3], const Eigen::Vector3d bearings[3], Pose<double> poses[4]) {
  return detail::solver::p3p_ding(points, bearings, poses);
}

/// Lambda Twist, with p3p_ding's contract (the same solutions, ~1.7x its time here).
HEATPOSE_COMPILE_ON_USE
int p3p_lambda_twist(const Eigen::Vector3d points[3], const Eigen::Vector3d bearings[3], Pose<double> poses[4]) {
  return detail::solver::p3p_lambda_twist(points, bearings, poses);
}

/// P3P from three object points (3x3, one per column, object frame) and three unit bearing
/// vectors (3x3, camera frame; normalised here). Up to 4 poses p_cam = R p_obj + t.
template <typename Scalar, typename D1, typename D2>
P3pSolutions<Scalar> p3p_bearings(const Eigen::MatrixBase<D1>& points, const Eigen::MatrixBase<D2>& bearings) {
  P3pSolutions<Scalar> result;
  if (points.rows() != 3 || points.cols() != 3 || bearings.rows() != 3 || bearings.cols() != 3) return result;
  Eigen::Vector3d x[3], y[3];
  for (int i = 0; i < 3; ++i) {
    x[i] = points.col(i).template cast<double>();
    y[i] = bearings.col(i).template cast<double>();
    const double norm = y[i].norm();
    if (!x[i].allFinite() || !(norm > 0) || !std::isfinite(norm)) return result;
    y[i] /= norm;
  }
  Pose<double> poses[4];
  result.count = detail::solver::p3p_ding(x, y, poses);
  const int count = result.count;
  result.count = 0;
  for (int k = 0; k < count; ++k) {  // only poses finite in Scalar (a double pose can overflow float)
    const Pose<Scalar> pose = poses[k].template cast<Scalar>();
    if (pose.is_finite()) result.poses[static_cast<std::size_t>(result.count++)] = pose;
  }
  return result;
}

/// P3P from three object points (3x3) and their pixels (2x3) under a pinhole camera.
/// Up to 4 poses; none for collinear points, non-finite input, an invalid camera or inputs
/// that are not 3x3 and 2x3.
template <typename D1, typename D2, typename Scalar>
P3pSolutions<Scalar> p3p(const Eigen::MatrixBase<D1>& points, const Eigen::MatrixBase<D2>& image_points,
                         const PinholeCamera<Scalar>& camera) {
  if (image_points.rows() != 2 || image_points.cols() != 3 || !camera.is_valid()) return P3pSolutions<Scalar>{};
  Eigen::Matrix3d bearings;
  for (int i = 0; i < 3; ++i)
    bearings.col(i) = camera.template cast<double>().ray(image_points.col(i).template cast<double>());
  return p3p_bearings<Scalar>(points, bearings);
}

/// P3P through a lens model (OpenCvCamera, FisheyeCamera) on raw image px: the three pixels
/// are undistorted to their rays first; none when one cannot be.
template <typename D1, typename D2, template <typename> class CameraT, typename Scalar,
          detail::EnableIfDistorted<CameraT<Scalar>> = 0>
P3pSolutions<Scalar> p3p(const Eigen::MatrixBase<D1>& points, const Eigen::MatrixBase<D2>& image_points,
                         const CameraT<Scalar>& camera) {
  if (image_points.rows() != 2 || image_points.cols() != 3 || !camera.is_valid()) return P3pSolutions<Scalar>{};
  Eigen::Matrix3d bearings;
  for (int i = 0; i < 3; ++i) {
    Eigen::Matrix<Scalar, 2, 1> xn = Eigen::Matrix<Scalar, 2, 1>::Zero();
    if (!camera.undistort_point(image_points.col(i).template cast<Scalar>(), xn)) return P3pSolutions<Scalar>{};
    bearings.col(i) = Eigen::Vector3d(static_cast<double>(xn.x()), static_cast<double>(xn.y()), 1.0);
  }
  return p3p_bearings<Scalar>(points, bearings);
}

/// Compiled mode: see HEATPOSE_INSTANTIATE_P3P; the camera overloads, per camera model.
#define HEATPOSE_INSTANTIATE_P3P_CAMERA(EXTERN, S, C)                                   \
  EXTERN template P3pSolutions<S> p3p(const Eigen::MatrixBase<Eigen::Matrix<S, 3, 3>>&, \
                                      const Eigen::MatrixBase<Eigen::Matrix<S, 2, 3>>&, const C<S>&);
/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double and the three points as 3x3 / 2x3 matrices, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_P3P(EXTERN, S)                                                       \
  EXTERN template P3pSolutions<S> p3p_bearings(const Eigen::MatrixBase<Eigen::Matrix<S, 3, 3>>&,  \
                                               const Eigen::MatrixBase<Eigen::Matrix<S, 3, 3>>&); \
  HEATPOSE_FOR_EACH_CAMERA(HEATPOSE_INSTANTIATE_P3P_CAMERA, EXTERN, S)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_P3P(extern, float)
HEATPOSE_INSTANTIATE_P3P(extern, double)
#endif

}  // namespace heatpose
