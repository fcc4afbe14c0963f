// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/camera.hpp
/// `PinholeCamera<Scalar>{fx, fy, cx, cy}`: the distortion-free pinhole model
///
///     u = fx * x / z + cx,    v = fy * y / z + cy
///
/// for a point (x, y, z) in camera coordinates (x right, y down, z forward). Pixel
/// coordinates follow the pixel-centre convention: integer (u, v) are pixel centres and an
/// image of width W spans [-0.5, W - 0.5] (README, "Conventions").
#pragma once

#include <cmath>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/expected.hpp"

namespace heatpose {

template <typename Scalar>
struct PinholeCamera {
  static_assert(std::is_floating_point<Scalar>::value, "PinholeCamera<Scalar>: Scalar must be float or double");
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Matrix2X = Eigen::Matrix<Scalar, 2, Eigen::Dynamic>;
  using Matrix2 = Eigen::Matrix<Scalar, 2, 2>;
  using Matrix23 = Eigen::Matrix<Scalar, 2, 3>;
  using scalar_type = Scalar;
  /// The camera interface (shared with OpenCvCamera and FisheyeCamera): no lens distortion.
  static constexpr bool is_distorted = false;

  Scalar fx = 1;  ///< focal length in pixels along u
  Scalar fy = 1;  ///< focal length in pixels along v
  Scalar cx = 0;  ///< principal point u, in pixel-centre coordinates
  Scalar cy = 0;  ///< principal point v

  /// From a 3x3 matrix K = [fx 0 cx; 0 fy cy; 0 0 1] (skew is ignored; check it yourself).
  static PinholeCamera from_K(const Matrix3& k) { return PinholeCamera{k(0, 0), k(1, 1), k(0, 2), k(1, 2)}; }

  /// The calibration matrix K.
  Matrix3 K() const {
    Matrix3 k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }

  /// Success when all four values are finite and fx, fy > 0.
  Status validate() const;
  bool is_valid() const { return static_cast<bool>(validate()); }

  /// Projects one camera-frame point. For z <= 0 the result is meaningless (not NaN-guarded
  /// here: check `in_front` when points may lie behind the camera).
  Vector2 project(const Vector3& p_cam) const {
    const Scalar inv_z = Scalar(1) / p_cam.z();
    return Vector2(fx * p_cam.x() * inv_z + cx, fy * p_cam.y() * inv_z + cy);
  }

  /// Projects 3xN camera-frame points to 2xN pixels (see the note on z <= 0 above).
  template <typename Derived>
  Matrix2X project(const Eigen::MatrixBase<Derived>& points_cam) const {
    HEATPOSE_ASSERT(points_cam.rows() == 3, "PinholeCamera::project: points must be 3xN");
    Matrix2X out(2, points_cam.cols());
    for (Eigen::Index i = 0; i < points_cam.cols(); ++i) {
      const Scalar inv_z = Scalar(1) / static_cast<Scalar>(points_cam(2, i));
      out(0, i) = fx * static_cast<Scalar>(points_cam(0, i)) * inv_z + cx;
      out(1, i) = fy * static_cast<Scalar>(points_cam(1, i)) * inv_z + cy;
    }
    return out;
  }

  /// Per point: true when z > 0 (strictly in front of the camera) and finite.
  template <typename Derived>
  Eigen::Array<bool, 1, Eigen::Dynamic> in_front(const Eigen::MatrixBase<Derived>& points_cam) const {
    HEATPOSE_ASSERT(points_cam.rows() == 3, "PinholeCamera::in_front: points must be 3xN");
    Eigen::Array<bool, 1, Eigen::Dynamic> out(points_cam.cols());
    for (Eigen::Index i = 0; i < points_cam.cols(); ++i) {
      const Scalar z = static_cast<Scalar>(points_cam(2, i));
      out(i) = std::isfinite(z) && z > 0;
    }
    return out;
  }

  /// The camera-frame point at pixel (u, v) whose z equals `depth` (not the ray length).
  Vector3 unproject(const Vector2& pixel, Scalar depth) const {
    return Vector3((pixel.x() - cx) / fx * depth, (pixel.y() - cy) / fy * depth, depth);
  }

  /// The viewing ray through a pixel, normalised to z = 1.
  Vector3 ray(const Vector2& pixel) const { return Vector3((pixel.x() - cx) / fx, (pixel.y() - cy) / fy, Scalar(1)); }

  /// The camera interface of the distorted models, trivially: the intrinsics are the camera.
  const PinholeCamera& pinhole() const { return *this; }
  PinholeCamera with_pinhole(const PinholeCamera& pinhole) const { return pinhole; }

  /// Image px of a normalised point (x, y) = (X/Z, Y/Z); with `d_px_d_xn` = diag(fx, fy).
  Vector2 project_normalized(const Vector2& xn, Matrix2* d_px_d_xn = nullptr) const {
    if (d_px_d_xn) *d_px_d_xn << fx, 0, 0, fy;
    return Vector2(fx * xn.x() + cx, fy * xn.y() + cy);
  }

  /// d(image px) / d(camera-frame point), 2x3, at `p_cam` (z > 0).
  Matrix23 project_jacobian(const Vector3& p_cam) const {
    const Scalar iz = Scalar(1) / p_cam.z();
    Matrix23 out;
    out << fx * iz, 0, -fx * p_cam.x() * iz * iz, 0, fy * iz, -fy * p_cam.y() * iz * iz;
    return out;
  }

  /// The normalised ray (x, y) of pixel `px`; false only for a non-finite pixel.
  bool undistort_point(const Vector2& px, Vector2& xn) const {
    xn = Vector2((px.x() - cx) / fx, (px.y() - cy) / fy);
    return std::isfinite(xn.x()) && std::isfinite(xn.y());
  }

  /// 2xN image px -> 2xN normalised coordinates (x/z, y/z).
  template <typename Derived>
  Expected<Matrix2X> undistort(const Eigen::MatrixBase<Derived>& image_points) const {
    if (image_points.rows() != 2)
      return Error{ErrorCode::InvalidArgument, "camera::undistort: image_points must be 2xN"};
    Matrix2X out(2, image_points.cols());
    for (Eigen::Index i = 0; i < image_points.cols(); ++i) {
      out(0, i) = (static_cast<Scalar>(image_points(0, i)) - cx) / fx;
      out(1, i) = (static_cast<Scalar>(image_points(1, i)) - cy) / fy;
    }
    return out;
  }

  /// unproject() in the form the distorted models have (they can fail): always true here.
  bool unproject(const Vector2& pixel, Scalar depth, Vector3& out) const {
    out = unproject(pixel, depth);
    return true;
  }

  template <typename NewScalar>
  PinholeCamera<NewScalar> cast() const {
    return PinholeCamera<NewScalar>{static_cast<NewScalar>(fx), static_cast<NewScalar>(fy), static_cast<NewScalar>(cx),
                                    static_cast<NewScalar>(cy)};
  }
};

template <typename Scalar>
auto PinholeCamera<Scalar>::validate() const -> Status {
  if (!(std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) && std::isfinite(cy)))
    return Status(ErrorCode::InvalidArgument, "PinholeCamera: non-finite intrinsics");
  if (!(fx > 0 && fy > 0))
    return Status(ErrorCode::InvalidArgument, "PinholeCamera: focal lengths must be positive (fx = " +
                                                  std::to_string(fx) + ", fy = " + std::to_string(fy) + ")");
  return Status::ok();
}

namespace detail {
/// Enables the overloads of the calls that take a camera for the lens models
/// (OpenCvCamera, FisheyeCamera): `detail::EnableIfDistorted<CameraT<Scalar>> = 0`.
template <typename Camera>
using EnableIfDistorted = typename std::enable_if<Camera::is_distorted, int>::type;
}  // namespace detail

using PinholeCameraF = PinholeCamera<float>;
using PinholeCameraD = PinholeCamera<double>;

/// LINEMOD's intrinsics (640x480, all sequences), for examples and tests.
template <typename Scalar = double>
inline PinholeCamera<Scalar> linemod_camera() {
  return PinholeCamera<Scalar>{Scalar(572.4114), Scalar(573.57043), Scalar(325.2611), Scalar(242.04899)};
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_CAMERA(EXTERN, S) EXTERN template Status PinholeCamera<S>::validate() const;
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_CAMERA(extern, float)
HEATPOSE_INSTANTIATE_CAMERA(extern, double)
#endif

}  // namespace heatpose
