// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/detail/correspondences.hpp
/// 2D-3D correspondences as every PnP-type entry point takes them (3xN object points, 2xN
/// pixels, a pinhole camera): the shared input check and the normalised image coordinates,
/// in double.
#pragma once

#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"

namespace heatpose {
namespace detail {

using Matrix3Xd_ = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using Matrix2Xd_ = Eigen::Matrix<double, 2, Eigen::Dynamic>;

/// Index of the first column with a non-finite entry, or -1.
template <typename Derived>
Eigen::Index first_nonfinite_column(const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index i = 0; i < m.cols(); ++i)
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      if (!std::isfinite(static_cast<double>(m(r, i)))) return i;
  return -1;
}

/// Checks the common inputs of the PnP functions; empty Status on success.
template <typename D3, typename D2, typename Camera>
Status check_pnp_input(const char* who, const Eigen::MatrixBase<D3>& points, const Eigen::MatrixBase<D2>& image_points,
                       const Camera& camera, Eigen::Index min_points) {
  const std::string name(who);
  // Shapes first: the checks below read every element.
  if (points.rows() != 3)
    return Status(ErrorCode::InvalidArgument,
                  name + ": points must be 3xN, got " + std::to_string(points.rows()) + " rows");
  if (image_points.rows() != 2)
    return Status(ErrorCode::InvalidArgument,
                  name + ": image_points must be 2xN, got " + std::to_string(image_points.rows()) + " rows");
  if (points.cols() != image_points.cols())
    return Status(ErrorCode::InvalidArgument, name + ": " + std::to_string(points.cols()) + " points but " +
                                                  std::to_string(image_points.cols()) + " image_points");
  if (const Status s = camera.validate(); !s) return Status(s.error().code, name + ": " + s.error().message);
  if (points.cols() < min_points)
    return Status(ErrorCode::InvalidArgument, name + ": needs at least " + std::to_string(min_points) +
                                                  " correspondences, got " + std::to_string(points.cols()));
  if (const Eigen::Index bad = first_nonfinite_column(points); bad >= 0)
    return Status(ErrorCode::InvalidArgument, name + ": object point " + std::to_string(bad) + " is not finite");
  if (const Eigen::Index bad = first_nonfinite_column(image_points); bad >= 0)
    return Status(ErrorCode::InvalidArgument, name + ": image point " + std::to_string(bad) + " is not finite");
  return Status::ok();
}

namespace lens {

/// One undistorted point x -> ideal px in column i of `ideal`, and its B (see lens::to_ideal);
/// false for a singular or non-finite B.
template <typename Camera, typename Vec2, typename M2X>
bool ideal_point(const Camera& camera, const Vec2& xn, M2X& ideal, Eigen::Index i, Eigen::Matrix2d& b) {
  using Scalar = typename Camera::scalar_type;
  const PinholeCamera<Scalar>& k = camera.pinhole();
  Eigen::Matrix<Scalar, 2, 2> a;
  (void)camera.project_normalized(xn, &a);
  ideal(0, i) = k.fx * xn.x() + k.cx;
  ideal(1, i) = k.fy * xn.y() + k.cy;
  const double ifx = 1.0 / static_cast<double>(k.fx), ify = 1.0 / static_cast<double>(k.fy);
  b(0, 0) = static_cast<double>(a(0, 0)) * ifx;
  b(0, 1) = static_cast<double>(a(0, 1)) * ify;
  b(1, 0) = static_cast<double>(a(1, 0)) * ifx;
  b(1, 1) = static_cast<double>(a(1, 1)) * ify;
  const double det = b(0, 0) * b(1, 1) - b(0, 1) * b(1, 0);
  return std::isfinite(det) && det > 0;
}

/// Image points of a distorted camera as the pinhole solvers take them: each pixel u_i is
/// undistorted (x_i = undistort(u_i)) and re-expressed in ideal px of the same intrinsics,
/// u'_i = K x_i, with B_i = d u / d u' = (d u / d x)(x_i) diag(1/fx, 1/fy), the lens's
/// local Jacobian: the reprojection error in image px is B_i (pi_K(p) - u'_i) to first order
/// (exact as the error goes to zero). Checks the inputs as check_pnp_input does, then fails
/// with InvalidArgument naming the first point the lens model cannot invert.
template <typename D3, typename D2, typename Camera>
Status to_ideal(const char* who, const Eigen::MatrixBase<D3>& points, const Eigen::MatrixBase<D2>& image_points,
                const Camera& camera, Eigen::Index min_points,
                Eigen::Matrix<typename Camera::scalar_type, 2, Eigen::Dynamic>& ideal,
                std::vector<Eigen::Matrix2d>& jacobians) {
  using Scalar = typename Camera::scalar_type;
  if (Status s = check_pnp_input(who, points, image_points, camera, min_points); !s) return s;
  const Eigen::Index n = image_points.cols();
  ideal.resize(2, n);
  jacobians.resize(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Matrix<Scalar, 2, 1> xn = Eigen::Matrix<Scalar, 2, 1>::Zero();
    if (!camera.undistort_point(Eigen::Matrix<Scalar, 2, 1>(static_cast<Scalar>(image_points(0, i)),
                                                            static_cast<Scalar>(image_points(1, i))),
                                xn))
      return Status(ErrorCode::InvalidArgument,
                    std::string(who) + ": image point " + std::to_string(i) +
                        " cannot be undistorted (outside the region where the lens model is invertible)");
    if (!lens::ideal_point(camera, xn, ideal, i, jacobians[static_cast<std::size_t>(i)]))
      return Status(ErrorCode::InvalidArgument,
                    std::string(who) + ": image point " + std::to_string(i) + " has a singular lens Jacobian");
  }
  return Status::ok();
}

}  // namespace lens

/// Normalised image coordinates x = (u - cx) / fx, y = (v - cy) / fy, in double.
template <typename D2, typename Scalar>
Matrix2Xd_ normalized_image_points(const Eigen::MatrixBase<D2>& image_points, const PinholeCamera<Scalar>& camera) {
  Matrix2Xd_ out(2, image_points.cols());
  const double fx = static_cast<double>(camera.fx), fy = static_cast<double>(camera.fy);
  const double cx = static_cast<double>(camera.cx), cy = static_cast<double>(camera.cy);
  for (Eigen::Index i = 0; i < image_points.cols(); ++i) {
    out(0, i) = (static_cast<double>(image_points(0, i)) - cx) / fx;
    out(1, i) = (static_cast<double>(image_points(1, i)) - cy) / fy;
  }
  return out;
}

}  // namespace detail
}  // namespace heatpose
