// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/opencv_camera.hpp
/// `OpenCvCamera<Scalar>(pinhole, coefficients)`: OpenCV's standard lens model, exactly as
/// cv::projectPoints applies its `distCoeffs`, for 4, 5, 8, 12 or 14 coefficients in
/// OpenCV's order (k1, k2, p1, p2[, k3[, k4, k5, k6[, s1, s2, s3, s4[, taux, tauy]]]]):
/// radial with the rational terms, tangential, thin prism and the tilted sensor. A camera
/// calibrated with cv::calibrateCamera or ROS's camera_calibration (plumb_bob with 5
/// values, rational_polynomial with 8) is used as it is:
///
///     heatpose::OpenCvCameraD camera(heatpose::PinholeCameraD{fx, fy, cx, cy},
///                                    std::vector<double>{k1, k2, p1, p2, k3});
///
/// For a normalised point (x, y) = (X/Z, Y/Z) in the camera frame (x right, y down, z
/// forward), with r2 = x^2 + y^2:
///     g  = (1 + k1 r2 + k2 r2^2 + k3 r2^3) / (1 + k4 r2 + k5 r2^2 + k6 r2^3)
///     x' = x g + 2 p1 x y + p2 (r2 + 2 x^2) + s1 r2 + s2 r2^2
///     y' = y g + p1 (r2 + 2 y^2) + 2 p2 x y + s3 r2 + s4 r2^2
///     (x'', y'', w) = T(taux, tauy) (x', y', 1)
///     u = fx x'' / w + cx,   v = fy y'' / w + cy      (pixel-centre convention)
/// T is OpenCV's tilt projection (core/detail/lens.hpp). `undistort` inverts the map by
/// Newton's method to a residual below 1e-9 px (cv::undistortPoints stops after 5 fixed-point
/// iterations by default) and fails where the model folds over (beyond the first radius
/// where d(r g)/dr <= 0, `max_radius()`): there two rays reach the same pixel.
///
/// Every heatpose call that takes a camera takes this one: the pipeline undistorts the
/// keypoints and carries their covariances through the undistortion's Jacobian.
#pragma once

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <utility>
#include <cstddef>
#include <string>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/detail/lens.hpp"
#include "heatpose/core/detail/lens_camera.hpp"

namespace heatpose {

template <typename Scalar>
class OpenCvCamera : public detail::LensCameraBase<OpenCvCamera<Scalar>, Scalar> {
  using Base = detail::LensCameraBase<OpenCvCamera<Scalar>, Scalar>;

 public:
  /// The identity model (4 zero coefficients) on a unit pinhole.
  OpenCvCamera() { set(nullptr, 4); }

  /// `coefficients`: any contiguous sequence with size() and data() (std::vector,
  /// std::array, an Eigen vector) of 4, 5, 8, 12 or 14 values in OpenCV's order. Another
  /// count, or a non-finite value, makes validate() fail (every call checks it).
  template <typename Sequence, typename = decltype(std::declval<const Sequence&>().data())>
  OpenCvCamera(const PinholeCamera<Scalar>& pinhole, const Sequence& coefficients) : Base(pinhole) {
    set(coefficients.data(), static_cast<std::ptrdiff_t>(coefficients.size()));
  }
  OpenCvCamera(const PinholeCamera<Scalar>& pinhole, std::initializer_list<Scalar> coefficients) : Base(pinhole) {
    set(coefficients.begin(), static_cast<std::ptrdiff_t>(coefficients.size()));
  }
  /// From `count` values at `coefficients`.
  template <typename T>
  OpenCvCamera(const PinholeCamera<Scalar>& pinhole, const T* coefficients, std::ptrdiff_t count) : Base(pinhole) {
    set(coefficients, count);
  }

  /// The coefficients as given (num_coefficients() of them), then zeros up to 14.
  const Scalar* coefficients() const { return coefficients_; }
  int num_coefficients() const { return count_; }

  /// The normalised radius r = |(x, y)| where the radial part stops being one-to-one
  /// (+inf when it never does): points beyond it cannot be undistorted.
  double max_radius() const { return max_radius_; }

  /// Success for valid intrinsics and 4, 5, 8, 12 or 14 finite coefficients whose model is
  /// one-to-one near the image centre.
  Status validate() const;
  bool is_valid() const { return static_cast<bool>(validate()); }

  template <typename NewScalar>
  OpenCvCamera<NewScalar> cast() const {
    return OpenCvCamera<NewScalar>(this->pinhole_.template cast<NewScalar>(), coefficients_,
                                   static_cast<std::ptrdiff_t>(count_));
  }

  /// Normalised (x, y) -> distorted normalised ((u - cx)/fx, (v - cy)/fy), with the 2x2
  /// Jacobian (row-major) when `jac` is non-null.
  void distort_normalized(double x, double y, double* out, double* jac) const {
    detail::lens::opencv_distort(lens_, x, y, out, jac);
  }

  /// The inverse of distort_normalized to `tolerance` (normalised units); false where there
  /// is none.
  bool undistort_normalized(double xd, double yd, double tolerance, double& x, double& y) const;

 private:
  template <typename>
  friend class OpenCvCamera;

  struct Radial {  // rho(r) = r g(r^2) and its derivative, for the monotone limit
    const detail::lens::LensOpenCv* lens;
    bool operator()(double r, double& rho, double& drho) const {
      double g = 0, dg = 0;
      if (!detail::lens::opencv_radial(*lens, r * r, g, dg)) return false;
      rho = r * g;
      drho = g + 2 * r * r * dg;
      return true;
    }
  };

  // x = (x0 - delta(x)) / g(r2), three times from x = x0 (the untilted distorted point).
  bool fixed_point_start(double x0, double y0, double& x, double& y) const {
    x = x0, y = y0;
    for (int it = 0; it < 3; ++it) {
      const double r2 = x * x + y * y;
      double g = 0, dg = 0;
      if (!detail::lens::opencv_radial(lens_, r2, g, dg) || !(g > 0)) return false;
      double dx = 0, dy = 0;
      detail::lens::opencv_offset(lens_.k, x, y, r2, dx, dy);
      x = (x0 - dx) / g;
      y = (y0 - dy) / g;
    }
    return std::isfinite(x) && std::isfinite(y) && x * x + y * y <= max_radius_ * max_radius_;
  }

  template <typename T>
  void set(const T* values, std::ptrdiff_t count) {
    const std::ptrdiff_t used = count >= 0 && count <= 14 ? count : 0;
    for (std::ptrdiff_t i = 0; i < 14; ++i) {
      coefficients_[i] = values && i < used ? static_cast<Scalar>(values[i]) : Scalar(0);
      lens_.k[i] = static_cast<double>(coefficients_[i]);
    }
    count_ = count < 0 ? -1 : static_cast<int>(std::min<std::ptrdiff_t>(count, 1 << 30));  // kept for validate()
    lens_.tilted = lens_.k[12] != 0 || lens_.k[13] != 0;
    if (lens_.tilted) {
      detail::lens::tilt_matrix(lens_.k[12], lens_.k[13], lens_.tilt);
      lens_.tilt_invertible = detail::lens::invert3(lens_.tilt, lens_.tilt_inverse);
    }
    bool finite = true;
    for (double v : lens_.k) finite = finite && std::isfinite(v);
    max_radius_ = finite ? detail::lens::monotone_limit(Radial{&lens_}, 100.0) : 0.0;
  }

  Scalar coefficients_[14] = {};
  int count_ = 4;
  detail::lens::LensOpenCv lens_;
  double max_radius_ = 0;
};

template <typename Scalar>
auto OpenCvCamera<Scalar>::undistort_normalized(double xd, double yd, double tolerance, double& x, double& y) const
    -> bool {
  // Untilt exactly (T is a homography), find a start, polish on the whole model by Newton.
  double ux = xd, uy = yd;
  if (lens_.tilted) {
    if (!lens_.tilt_invertible) return false;
    const double* inv = lens_.tilt_inverse;
    const double w = inv[6] * xd + inv[7] * yd + inv[8];
    if (!(std::abs(w) > 1e-300)) return false;
    ux = (inv[0] * xd + inv[1] * yd + inv[2]) / w;
    uy = (inv[3] * xd + inv[4] * yd + inv[5]) / w;
  }
  const double target[2] = {xd, yd};
  const auto distort = [this](double a, double b, double* o, double* j) { distort_normalized(a, b, o, j); };
  const auto accept = [&](double res, double det) {
    return std::isfinite(x) && std::isfinite(y) && res <= tolerance && det > 0 &&
           x * x + y * y <= max_radius_ * max_radius_;
  };
  double det = 0;
  // A cheap start first: three of cv::undistortPoints' fixed-point steps, then Newton.
  if (fixed_point_start(ux, uy, x, y)) {
    const double res = detail::lens::newton(distort, target, 1e-3 * tolerance, x, y, det);
    if (accept(res, det)) return true;
  }
  // The safe start: bisection on the radial part inside the monotone region.
  const double rd = std::sqrt(ux * ux + uy * uy);
  double r = 0;
  if (rd > 0 && !detail::lens::invert_radial(Radial{&lens_}, rd, max_radius_, r, 1e-9)) return false;
  x = rd > 0 ? ux * r / rd : 0.0;
  y = rd > 0 ? uy * r / rd : 0.0;
  const double res = detail::lens::newton(distort, target, 1e-3 * tolerance, x, y, det);
  return accept(res, det);
}

template <typename Scalar>
auto OpenCvCamera<Scalar>::validate() const -> Status {
  if (Status s = this->pinhole_.validate(); !s)
    return Status(ErrorCode::InvalidArgument, "OpenCvCamera: " + s.error().message);
  if (count_ != 4 && count_ != 5 && count_ != 8 && count_ != 12 && count_ != 14)
    return Status(ErrorCode::InvalidArgument,
                  "OpenCvCamera: distortion coefficients must number 4, 5, 8, 12 or 14 (OpenCV's order k1 k2 p1 p2 "
                  "[k3 [k4 k5 k6 [s1 s2 s3 s4 [taux tauy]]]]), got " +
                      std::to_string(count_));
  for (int i = 0; i < count_; ++i)
    if (!std::isfinite(static_cast<double>(coefficients_[i])))
      return Status(ErrorCode::InvalidArgument,
                    "OpenCvCamera: distortion coefficient " + std::to_string(i) + " is not finite");
  if (!(max_radius_ > 1e-3))
    return Status(ErrorCode::InvalidArgument,
                  "OpenCvCamera: the radial distortion folds over at the image centre (r = " +
                      std::to_string(max_radius_) + "): not a lens model");
  return Status::ok();
}

using OpenCvCameraF = OpenCvCamera<float>;
using OpenCvCameraD = OpenCvCamera<double>;

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_OPENCV_CAMERA(EXTERN, S)       \
  EXTERN template Status OpenCvCamera<S>::validate() const; \
  EXTERN template bool OpenCvCamera<S>::undistort_normalized(double, double, double, double&, double&) const;
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_OPENCV_CAMERA(extern, float)
HEATPOSE_INSTANTIATE_OPENCV_CAMERA(extern, double)
#endif

}  // namespace heatpose
