// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/detail/so3.hpp
/// The SO(3) hat map and exponential, in one place for Pose::from_axis_angle and the
/// refinement's retraction. Element loops only: no Eigen expression templates to compile.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace heatpose {
namespace detail {

/// [w]x, the matrix of v -> w x v.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 3> so3_hat(const Eigen::Matrix<Scalar, 3, 1>& w) {
  Eigen::Matrix<Scalar, 3, 3> m;
  m(0, 0) = 0, m(0, 1) = -w(2), m(0, 2) = w(1);
  m(1, 0) = w(2), m(1, 1) = 0, m(1, 2) = -w(0);
  m(2, 0) = -w(1), m(2, 1) = w(0), m(2, 2) = 0;
  return m;
}

/// exp([w]x) = I + a [w]x + b [w]x^2 with a = sin(theta) / theta, b = (1 - cos(theta)) /
/// theta^2, theta = |w| (Rodrigues); below theta^2 = `series_below` the Taylor values
/// a = 1, b = 1/2 (exact to second order, orthonormal to round-off for tiny angles).
/// [w]x^2 = w w^T - theta^2 I.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 3> so3_exp(const Eigen::Matrix<Scalar, 3, 1>& w, Scalar series_below) {
  const Scalar theta2 = w(0) * w(0) + w(1) * w(1) + w(2) * w(2);
  Scalar a = 1, b = Scalar(0.5);
  if (!(theta2 < series_below)) {
    const Scalar theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (Scalar(1) - std::cos(theta)) / theta2;
  }
  const Eigen::Matrix<Scalar, 3, 3> k = so3_hat(w);
  Eigen::Matrix<Scalar, 3, 3> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = (i == j ? Scalar(1) - b * theta2 : Scalar(0)) + a * k(i, j) + b * w(i) * w(j);
  return r;
}

}  // namespace detail
}  // namespace heatpose
