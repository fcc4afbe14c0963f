// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/pose.hpp
/// `Pose<Scalar>`: a rigid transform that maps object coordinates to camera coordinates,
///
///     p_cam = R * p_obj + t          (README, "Conventions": cam_T_obj)
///
/// R is a rotation matrix (orthonormal, det +1) and t is in the model's units (LINEMOD: mm).
/// Composition follows the frame names: cam_T_world * world_T_obj = cam_T_obj.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "heatpose/config.hpp"
#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/detail/so3.hpp"
#include "heatpose/core/expected.hpp"

namespace heatpose {

template <typename Scalar>
struct Pose {
  static_assert(std::is_floating_point<Scalar>::value, "Pose<Scalar>: Scalar must be float or double");
  using scalar_type = Scalar;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix4 = Eigen::Matrix<Scalar, 4, 4>;

  Matrix3 R = Matrix3::Identity();  ///< rotation, object -> camera
  Vector3 t = Vector3::Zero();      ///< translation: the object origin in camera coordinates

  Pose() = default;
  Pose(const Matrix3& rotation, const Vector3& translation) : R(rotation), t(translation) {}

  static Pose identity() { return Pose(); }

  /// From an axis-angle (Rodrigues) vector: direction = axis, norm = angle in radians.
  /// Exact at zero angle (first-order series), so a zero vector gives the identity.
  static Pose from_axis_angle(const Vector3& axis_angle, const Vector3& translation = Vector3::Zero()) {
    // Rodrigues, with the second-order series below angle = sqrt(eps).
    const Matrix3 rotation = detail::so3_exp(axis_angle, std::numeric_limits<Scalar>::epsilon());
    return Pose(rotation, translation);
  }

  /// From a quaternion (w, x, y, z in Eigen's order); normalised here, so any non-zero
  /// quaternion is accepted. A zero or non-finite quaternion is a precondition violation.
  static Pose from_quaternion(const Eigen::Quaternion<Scalar>& q, const Vector3& translation = Vector3::Zero()) {
    const Scalar n = q.norm();
    HEATPOSE_ASSERT(std::isfinite(n) && n > Scalar(0), "Pose::from_quaternion: zero or non-finite quaternion");
    return Pose(Eigen::Quaternion<Scalar>(q.coeffs() / n).toRotationMatrix(), translation);
  }

  /// From a 4x4 homogeneous matrix [R t; 0 0 0 1]. Fails (no pose) when the matrix has
  /// non-finite entries, a last row other than (0 0 0 1), or a block that is not a rotation
  /// within `tolerance` (||R^T R - I||_max, and det > 0).
  static Expected<Pose> from_matrix(const Matrix4& m,
                                    Scalar tolerance = Scalar(100) * ScalarTraits<Scalar>::sqrt_epsilon());

  /// The 4x4 homogeneous matrix [R t; 0 0 0 1].
  Matrix4 matrix() const {
    Matrix4 m = Matrix4::Identity();
    m.template topLeftCorner<3, 3>() = R;
    m.template topRightCorner<3, 1>() = t;
    return m;
  }

  /// The inverse transform: if this is cam_T_obj, the result is obj_T_cam.
  Pose inverse() const {
    const Matrix3 rt = R.transpose();
    return Pose(rt, -(rt * t));
  }

  /// Composition: (a * b)(p) = a(b(p)).
  Pose operator*(const Pose& other) const { return Pose(R * other.R, R * other.t + t); }

  /// Applies the pose to one point.
  Vector3 operator*(const Vector3& p) const { return R * p + t; }

  /// Applies the pose to 3xN points (any Eigen expression), returning 3xN.
  template <typename Derived>
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> apply(const Eigen::MatrixBase<Derived>& points) const {
    static_assert(Derived::RowsAtCompileTime == 3 || Derived::RowsAtCompileTime == Eigen::Dynamic,
                  "Pose::apply expects 3xN points");
    HEATPOSE_ASSERT(points.rows() == 3, "Pose::apply: points must be 3xN");
    return (R * points.template cast<Scalar>()).colwise() + t;
  }

  /// Re-orthonormalises R (nearest rotation via SVD), e.g. after many compositions in float.
  /// A non-finite R is left as it is.
  void normalize() {
    Matrix3 nearest;
    if (detail::linalg::nearest_rotation(R, nearest)) R = nearest;
  }

  /// True when every entry is finite.
  bool is_finite() const { return detail::linalg::all_finite(R) && detail::linalg::all_finite(t); }

  /// The rotation as an axis-angle vector (radians).
  Vector3 axis_angle() const {
    const Eigen::AngleAxis<Scalar> aa(R);
    return aa.axis() * aa.angle();
  }

  Eigen::Quaternion<Scalar> quaternion() const { return Eigen::Quaternion<Scalar>(R); }

  template <typename NewScalar>
  Pose<NewScalar> cast() const {
    return Pose<NewScalar>(R.template cast<NewScalar>(), t.template cast<NewScalar>());
  }
};

template <typename Scalar>
auto Pose<Scalar>::from_matrix(const Matrix4& m, Scalar tolerance) -> Expected<Pose> {
  if (!m.allFinite()) return Error{ErrorCode::InvalidArgument, "Pose::from_matrix: non-finite entries"};
  if (m(3, 0) != 0 || m(3, 1) != 0 || m(3, 2) != 0 || m(3, 3) != 1)
    return Error{ErrorCode::InvalidArgument, "Pose::from_matrix: last row is not (0 0 0 1)"};
  const Matrix3 r = m.template topLeftCorner<3, 3>();
  if ((r.transpose() * r - Matrix3::Identity()).cwiseAbs().maxCoeff() > tolerance || r.determinant() <= 0)
    return Error{ErrorCode::InvalidArgument, "Pose::from_matrix: top-left 3x3 block is not a rotation"};
  return Pose(r, m.template topRightCorner<3, 1>());
}

using PoseF = Pose<float>;
using PoseD = Pose<double>;

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_POSE(EXTERN, S) \
  EXTERN template Expected<Pose<S>> Pose<S>::from_matrix(const Eigen::Matrix<S, 4, 4>&, S);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_POSE(extern, float)
HEATPOSE_INSTANTIATE_POSE(extern, double)
#endif

}  // namespace heatpose
