// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/fisheye_camera.hpp
/// `FisheyeCamera<Scalar>(pinhole, k)`: the fisheye (equidistant, Kannala-Brandt) model of
/// cv::fisheye with coefficients k1..k4, exactly as cv::fisheye::projectPoints applies them
/// (skew alpha = 0); ROS calls it `equidistant`:
///
///     heatpose::FisheyeCameraD camera(heatpose::PinholeCameraD{fx, fy, cx, cy},
///                                     std::array<double, 4>{k1, k2, k3, k4});
///
/// For a normalised point (x, y) = (X/Z, Y/Z) in the camera frame (Z > 0):
///     r = |(x, y)|, theta = atan(r),
///     theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
///     u = fx (theta_d / r) x + cx,   v = fy (theta_d / r) y + cy
/// `undistort` solves theta_d(theta) = |((u - cx)/fx, (v - cy)/fy)| on the monotone branch
/// theta in [0, min(pi/2, first zero of d theta_d / d theta)) (`max_theta()`) to a residual
/// below 1e-9 px, and fails beyond it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/detail/lens.hpp"
#include "heatpose/core/detail/lens_camera.hpp"

namespace heatpose {

template <typename Scalar>
class FisheyeCamera : public detail::LensCameraBase<FisheyeCamera<Scalar>, Scalar> {
  using Base = detail::LensCameraBase<FisheyeCamera<Scalar>, Scalar>;

 public:
  /// The equidistant model (k = 0) on a unit pinhole.
  FisheyeCamera() { set(static_cast<const Scalar*>(nullptr), 4); }

  /// `k`: any contiguous sequence with size() and data() of exactly 4 values (k1..k4).
  template <typename Sequence, typename = decltype(std::declval<const Sequence&>().data())>
  FisheyeCamera(const PinholeCamera<Scalar>& pinhole, const Sequence& k) : Base(pinhole) {
    set(k.data(), static_cast<std::ptrdiff_t>(k.size()));
  }
  FisheyeCamera(const PinholeCamera<Scalar>& pinhole, std::initializer_list<Scalar> k) : Base(pinhole) {
    set(k.begin(), static_cast<std::ptrdiff_t>(k.size()));
  }
  template <typename T>
  FisheyeCamera(const PinholeCamera<Scalar>& pinhole, const T* k, std::ptrdiff_t count) : Base(pinhole) {
    set(k, count);
  }

  /// k1..k4.
  const Scalar* coefficients() const { return k_; }
  int num_coefficients() const { return count_; }

  /// The largest incidence angle (rad) the model inverts: pi/2, or less where theta_d stops
  /// increasing.
  double max_theta() const { return max_theta_; }

  /// Success for valid intrinsics and four finite coefficients whose model is one-to-one
  /// near the image centre.
  Status validate() const;
  bool is_valid() const { return static_cast<bool>(validate()); }

  template <typename NewScalar>
  FisheyeCamera<NewScalar> cast() const {
    return FisheyeCamera<NewScalar>(this->pinhole_.template cast<NewScalar>(), k_, static_cast<std::ptrdiff_t>(count_));
  }

  /// Normalised (x, y) -> distorted normalised, with the row-major 2x2 Jacobian in `jac`.
  void distort_normalized(double x, double y, double* out, double* jac) const {
    detail::lens::fisheye_distort(kd_, x, y, out, jac);
  }

  /// The inverse of distort_normalized to `tolerance` (normalised units); false where there
  /// is none.
  bool undistort_normalized(double xd, double yd, double tolerance, double& x, double& y) const;

 private:
  // Newton on theta_d(theta) = td; true when it converged inside [0, max_theta).
  bool newton_theta(double td, double& theta) const {
    for (int it = 0; it < 12; ++it) {
      double f = 0, df = 0;
      detail::lens::fisheye_theta(kd_, theta, f, df);
      if (!(df > 0)) return false;
      const double step = (f - td) / df;
      theta -= step;
      if (!(theta >= 0 && theta < max_theta_)) return false;
      if (std::abs(step) <= 1e-15 * (1 + theta)) return true;
    }
    return false;
  }

  template <typename>
  friend class FisheyeCamera;

  struct Theta {  // theta_d(theta) and its derivative, for the monotone limit
    const double* k;
    bool operator()(double theta, double& td, double& dtd) const {
      detail::lens::fisheye_theta(k, theta, td, dtd);
      return true;
    }
  };

  template <typename T>
  void set(const T* values, std::ptrdiff_t count) {
    count_ = count < 0 ? -1 : static_cast<int>(std::min<std::ptrdiff_t>(count, 1 << 30));
    bool finite = true;
    for (int i = 0; i < 4; ++i) {
      k_[i] = values && count == 4 ? static_cast<Scalar>(values[i]) : Scalar(0);
      kd_[i] = static_cast<double>(k_[i]);
      finite = finite && std::isfinite(kd_[i]);
    }
    const double half_pi = 1.5707963267948966;
    max_theta_ = finite ? std::min(half_pi * (1 - 1e-12), detail::lens::monotone_limit(Theta{kd_}, half_pi)) : 0.0;
  }

  Scalar k_[4] = {};
  double kd_[4] = {};
  int count_ = 4;
  double max_theta_ = 0;
};

template <typename Scalar>
auto FisheyeCamera<Scalar>::undistort_normalized(double xd, double yd, double tolerance, double& x, double& y) const
    -> bool {
  const double td = std::sqrt(xd * xd + yd * yd);
  if (td < 1e-8) {  // the identity there, as in the forward map
    x = xd, y = yd;
    return true;
  }
  // Newton from theta = theta_d (cv::fisheye's start); where it leaves the monotone branch
  // or stalls, a bisection bracket first.
  double theta = std::min(td, 0.5 * max_theta_);
  if (!newton_theta(td, theta)) {
    if (!detail::lens::invert_radial(Theta{kd_}, td, max_theta_, theta, 1e-9)) return false;
    (void)newton_theta(td, theta);
  }
  if (!(theta >= 0 && theta < max_theta_)) return false;
  const double scale = std::tan(theta) / td;
  x = xd * scale, y = yd * scale;
  double back[2];
  distort_normalized(x, y, back, nullptr);
  const double res = std::hypot(back[0] - xd, back[1] - yd);
  return std::isfinite(x) && std::isfinite(y) && res <= tolerance;
}

template <typename Scalar>
auto FisheyeCamera<Scalar>::validate() const -> Status {
  if (Status s = this->pinhole_.validate(); !s)
    return Status(ErrorCode::InvalidArgument, "FisheyeCamera: " + s.error().message);
  if (count_ != 4)
    return Status(ErrorCode::InvalidArgument,
                  "FisheyeCamera: the fisheye model takes 4 coefficients (k1 k2 k3 k4), got " + std::to_string(count_));
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(static_cast<double>(k_[i])))
      return Status(ErrorCode::InvalidArgument,
                    "FisheyeCamera: coefficient k" + std::to_string(i + 1) + " is not finite");
  if (!(max_theta_ > 1e-3))
    return Status(ErrorCode::InvalidArgument,
                  "FisheyeCamera: theta_d(theta) decreases at the image centre: not a lens model");
  return Status::ok();
}

using FisheyeCameraF = FisheyeCamera<float>;
using FisheyeCameraD = FisheyeCamera<double>;

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_FISHEYE_CAMERA(EXTERN, S)       \
  EXTERN template Status FisheyeCamera<S>::validate() const; \
  EXTERN template bool FisheyeCamera<S>::undistort_normalized(double, double, double, double&, double&) const;
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_FISHEYE_CAMERA(extern, float)
HEATPOSE_INSTANTIATE_FISHEYE_CAMERA(extern, double)
#endif

}  // namespace heatpose
