// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/detail/validate.hpp
/// Input checks shared by the metrics (metrics/*.hpp). Every metric reports bad data
/// (empty point sets, a wrong shape, non-finite values) as an Error naming the function,
/// instead of returning NaN.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"

namespace heatpose {
namespace detail {

/// Success when `points` is 3xN with N > 0 and every coordinate finite.
template <typename Derived>
Status validate_metric_points(const Eigen::MatrixBase<Derived>& points, const char* function) {
  if (points.rows() != 3)
    return Status(ErrorCode::InvalidArgument,
                  std::string(function) + ": points must be 3xN (got " + std::to_string(points.rows()) + " rows)");
  if (points.cols() == 0) return Status(ErrorCode::InvalidArgument, std::string(function) + ": no points");
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    for (Eigen::Index r = 0; r < 3; ++r)
      if (!std::isfinite(static_cast<double>(points(r, i))))
        return Status(ErrorCode::InvalidArgument,
                      std::string(function) + ": point " + std::to_string(i) + " is not finite");
  return Status::ok();
}

/// Success when both poses have finite entries.
template <typename Scalar>
Status validate_metric_poses(const Pose<Scalar>& estimate, const Pose<Scalar>& truth, const char* function) {
  if (!estimate.is_finite())
    return Status(ErrorCode::InvalidArgument, std::string(function) + ": the estimated pose is not finite");
  if (!truth.is_finite())
    return Status(ErrorCode::InvalidArgument, std::string(function) + ": the true pose is not finite");
  return Status::ok();
}

/// ADD-S measures in the estimate's frame (queries R_e^T (R_g X + t_g - t_e)), which equals
/// the nearest-neighbour distance in the camera frame only when R_e is orthogonal: check it
/// (||R_e^T R_e - I||_max within 100 sqrt(eps)) instead of returning a different number.
template <typename Scalar>
Status validate_adds_estimate(const Pose<Scalar>& estimate, const char* function) {
  Scalar worst = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      Scalar dot = 0;
      for (int r = 0; r < 3; ++r) dot += estimate.R(r, a) * estimate.R(r, b);
      worst = std::max(worst, std::abs(dot - (a == b ? Scalar(1) : Scalar(0))));
    }
  if (!(worst <= Scalar(100) * ScalarTraits<Scalar>::sqrt_epsilon()))
    return Status(ErrorCode::InvalidArgument, std::string(function) + ": the estimated rotation is not orthogonal (" +
                                                  "|R^T R - I|_max = " + std::to_string(static_cast<double>(worst)) +
                                                  "); normalize() it first");
  return Status::ok();
}

}  // namespace detail
}  // namespace heatpose
