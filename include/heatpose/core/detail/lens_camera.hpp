// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/detail/lens_camera.hpp
/// What OpenCvCamera and FisheyeCamera share: the camera interface every heatpose call that
/// takes a camera uses (project, project_normalized with its Jacobian, undistort,
/// undistort_point, in_front, validate), written once over the model's two double-precision
/// maps `Derived::distort_normalized` and `Derived::undistort_normalized`.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"

namespace heatpose {
namespace detail {

/// Residual tolerance of an undistortion, px: the undistorted ray must reproject to within
/// this of the pixel it came from.
constexpr double kUndistortTolerancePx = 1e-9;

template <typename Derived, typename Scalar>
class LensCameraBase {
 public:
  static_assert(std::is_floating_point<Scalar>::value, "camera: Scalar must be float or double");
  using scalar_type = Scalar;
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix2 = Eigen::Matrix<Scalar, 2, 2>;
  using Matrix23 = Eigen::Matrix<Scalar, 2, 3>;
  using Matrix2X = Eigen::Matrix<Scalar, 2, Eigen::Dynamic>;
  static constexpr bool is_distorted = true;

  /// The intrinsics (fx, fy, cx, cy) the model maps its distorted normalised coordinates with.
  const PinholeCamera<Scalar>& pinhole() const { return pinhole_; }

  /// The same lens with other intrinsics (a crop or a resized image: the distortion acts on
  /// normalised coordinates, so only K changes).
  Derived with_pinhole(const PinholeCamera<Scalar>& pinhole) const {
    Derived out = self();
    out.pinhole_ = pinhole;
    return out;
  }

  /// Image px of a normalised point (x, y) = (X/Z, Y/Z); with `d_px_d_xn` the 2x2 Jacobian.
  Vector2 project_normalized(const Vector2& xn, Matrix2* d_px_d_xn = nullptr) const {
    double d[2], j[4];
    self().distort_normalized(static_cast<double>(xn.x()), static_cast<double>(xn.y()), d, d_px_d_xn ? j : nullptr);
    const double fx = static_cast<double>(pinhole_.fx), fy = static_cast<double>(pinhole_.fy);
    if (d_px_d_xn) {
      (*d_px_d_xn)(0, 0) = static_cast<Scalar>(fx * j[0]);
      (*d_px_d_xn)(0, 1) = static_cast<Scalar>(fx * j[1]);
      (*d_px_d_xn)(1, 0) = static_cast<Scalar>(fy * j[2]);
      (*d_px_d_xn)(1, 1) = static_cast<Scalar>(fy * j[3]);
    }
    return Vector2(static_cast<Scalar>(fx * d[0] + static_cast<double>(pinhole_.cx)),
                   static_cast<Scalar>(fy * d[1] + static_cast<double>(pinhole_.cy)));
  }

  /// Image px of one camera-frame point (z <= 0: meaningless, check `in_front`).
  Vector2 project(const Vector3& p_cam) const {
    const Scalar iz = Scalar(1) / p_cam.z();
    return project_normalized(Vector2(p_cam.x() * iz, p_cam.y() * iz));
  }

  /// d(image px) / d(camera-frame point), 2x3, at `p_cam` (z > 0): for refinement.
  Matrix23 project_jacobian(const Vector3& p_cam) const {
    const Scalar iz = Scalar(1) / p_cam.z();
    Matrix2 a;
    (void)project_normalized(Vector2(p_cam.x() * iz, p_cam.y() * iz), &a);
    Matrix23 dn;  // d(x/z, y/z) / d p
    dn << iz, 0, -p_cam.x() * iz * iz, 0, iz, -p_cam.y() * iz * iz;
    Matrix23 out;
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 3; ++c) out(r, c) = a(r, 0) * dn(0, c) + a(r, 1) * dn(1, c);
    return out;
  }

  /// 3xN camera-frame points -> 2xN image px.
  template <typename D>
  Matrix2X project(const Eigen::MatrixBase<D>& points_cam) const {
    HEATPOSE_ASSERT(points_cam.rows() == 3, "camera::project: points must be 3xN");
    Matrix2X out(2, points_cam.cols());
    for (Eigen::Index i = 0; i < points_cam.cols(); ++i) {
      const Scalar iz = Scalar(1) / static_cast<Scalar>(points_cam(2, i));
      out.col(i) = project_normalized(
          Vector2(static_cast<Scalar>(points_cam(0, i)) * iz, static_cast<Scalar>(points_cam(1, i)) * iz));
    }
    return out;
  }

  /// Per point: true when z > 0 and finite.
  template <typename D>
  Eigen::Array<bool, 1, Eigen::Dynamic> in_front(const Eigen::MatrixBase<D>& points_cam) const {
    return pinhole_.in_front(points_cam);
  }

  /// The normalised ray (x, y) = (X/Z, Y/Z) of image pixel `px`; false when the model
  /// cannot be inverted there (beyond its monotone region, or no convergence to the
  /// residual tolerance, 1e-9 px).
  bool undistort_point(const Vector2& px, Vector2& xn) const {
    const double xd =
        (static_cast<double>(px.x()) - static_cast<double>(pinhole_.cx)) / static_cast<double>(pinhole_.fx);
    const double yd =
        (static_cast<double>(px.y()) - static_cast<double>(pinhole_.cy)) / static_cast<double>(pinhole_.fy);
    const double tol =
        kUndistortTolerancePx / std::max(static_cast<double>(pinhole_.fx), static_cast<double>(pinhole_.fy));
    double x = 0, y = 0;
    if (!std::isfinite(xd) || !std::isfinite(yd) || !self().undistort_normalized(xd, yd, tol, x, y)) return false;
    xn = Vector2(static_cast<Scalar>(x), static_cast<Scalar>(y));
    return true;
  }

  /// 2xN image px -> 2xN normalised rays (x/z, y/z); InvalidArgument naming the first point
  /// the model cannot invert.
  template <typename D>
  Expected<Matrix2X> undistort(const Eigen::MatrixBase<D>& image_points) const {
    if (image_points.rows() != 2)
      return Error{ErrorCode::InvalidArgument, "camera::undistort: image_points must be 2xN"};
    Matrix2X out(2, image_points.cols());
    for (Eigen::Index i = 0; i < image_points.cols(); ++i) {
      Vector2 xn = Vector2::Zero();
      if (!undistort_point(Vector2(static_cast<Scalar>(image_points(0, i)), static_cast<Scalar>(image_points(1, i))),
                           xn))
        return Error{
            ErrorCode::InvalidArgument,
            "camera::undistort: image point " + std::to_string(i) +
                " cannot be undistorted (not finite, or outside the region where the lens model is invertible)"};
      out.col(i) = xn;
    }
    return out;
  }

  /// The camera-frame point at pixel `px` whose z equals `depth`; false where undistort_point is.
  bool unproject(const Vector2& px, Scalar depth, Vector3& out) const {
    Vector2 xn = Vector2::Zero();
    if (!undistort_point(px, xn)) return false;
    out = Vector3(xn.x() * depth, xn.y() * depth, depth);
    return true;
  }

 protected:
  LensCameraBase() = default;
  explicit LensCameraBase(const PinholeCamera<Scalar>& pinhole) : pinhole_(pinhole) {}
  PinholeCamera<Scalar> pinhole_;

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

}  // namespace detail
}  // namespace heatpose
