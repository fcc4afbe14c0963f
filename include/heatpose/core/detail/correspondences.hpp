// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/detail/correspondences.hpp
/// 2D-3D correspondences as every PnP-type entry point takes them (3xN object points, 2xN
/// pixels, a pinhole camera): the shared input check and the normalised image coordinates,
/// in double.
#pragma once

#include <string>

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
template <typename D3, typename D2, typename Scalar>
Status check_pnp_input(const char* who, const Eigen::MatrixBase<D3>& points,
                              const Eigen::MatrixBase<D2>& image_points,
                              const PinholeCamera<Scalar>& camera, Eigen::Index min_points) {
  const std::string name(who);
  // Shapes first: the checks below read every element.
  if (points.rows() != 3)
    return Status(ErrorCode::InvalidArgument, name + ": points must be 3xN, got " + std::to_string(points.rows()) + " rows");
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
