// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/errors.hpp
/// Pose errors that need no model structure: rotation and translation error (bop_toolkit
/// `re`, `te`), the 5 cm / 5 degree criterion (Shotton et al., CVPR 2013), and the 2D
/// projection error (bop_toolkit `proj`, Brachmann et al., CVPR 2016).
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/camera_list.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/metrics/detail/validate.hpp"

namespace heatpose {

/// The angle of the relative rotation R_e R_g^T in degrees, in [0, 180] (bop_toolkit `re`:
/// arccos((tr(R_e R_g^-1) - 1) / 2)). Computed as atan2(|sin|, cos) of the same rotation,
/// which is the same angle but keeps full precision near 0 and 180 degrees, where the arccos
/// form loses half the digits (in float, arccos cannot resolve angles below ~0.03 degrees).
template <typename Scalar>
Scalar rotation_error_deg(const Eigen::Matrix<Scalar, 3, 3>& R_est, const Eigen::Matrix<Scalar, 3, 3>& R_gt) {
  const Eigen::Matrix<Scalar, 3, 3> m = R_est * R_gt.transpose();
  // For a rotation by angle a: m - m^T = 2 sin(a) [axis]x and tr(m) = 1 + 2 cos(a).
  const Eigen::Matrix<Scalar, 3, 1> two_sin_axis(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
  const Scalar sin_a = Scalar(0.5) * two_sin_axis.norm();
  const Scalar cos_a = Scalar(0.5) * (m.trace() - Scalar(1));
  return std::atan2(sin_a, cos_a) * Scalar(180.0 / 3.14159265358979323846);
}

template <typename Scalar>
Scalar rotation_error_deg(const Pose<Scalar>& estimate, const Pose<Scalar>& truth) {
  return rotation_error_deg<Scalar>(estimate.R, truth.R);
}

/// ||t_e - t_g|| in model units (bop_toolkit `te`).
template <typename Scalar>
Scalar translation_error(const Pose<Scalar>& estimate, const Pose<Scalar>& truth) {
  return (estimate.t - truth.t).norm();
}

/// Thresholds of the n cm / n degree criterion, in model units and degrees.
template <typename Scalar>
struct CmDegreeOptions {
  Scalar max_translation = Scalar(50);  ///< 5 cm in millimetres (LINEMOD / BOP units); use 0.05 for metres
  Scalar max_rotation_deg = Scalar(5);
};

/// True when translation_error < max_translation and rotation_error_deg < max_rotation_deg
/// (both strict, as in Shotton et al. and PoseCNN's evaluation). Non-finite poses are never
/// correct.
template <typename Scalar>
bool cm_degree_correct(const Pose<Scalar>& estimate, const Pose<Scalar>& truth,
                       const CmDegreeOptions<Scalar>& options = {}) {
  if (!estimate.is_finite() || !truth.is_finite()) return false;
  return translation_error(estimate, truth) < options.max_translation &&
         rotation_error_deg(estimate, truth) < options.max_rotation_deg;
}

/// The usual threshold of the 2D projection metric: correct when the mean error < 5 px.
inline constexpr double kProjectionThresholdPx = 5.0;

/// The 2D projection error (bop_toolkit `proj`): the mean pixel distance between the model
/// points projected with the estimate and with the truth,
///
///     proj(est, gt) = 1/N sum_i || pi(K, R_e x_i + t_e) - pi(K, R_g x_i + t_g) ||.
///
/// A point that the estimate puts at or behind the camera plane (z <= 0) has no projection:
/// the result is then +infinity (a wrong pose, never a NaN); bop_toolkit would project it
/// through the camera centre and return a meaningless finite number.
/// Errors (InvalidArgument): empty / non-3xN / non-finite points or poses, an invalid
/// camera, or a true pose that puts a model point at z <= 0.
template <typename Derived, typename Scalar, template <typename> class CameraT>
Expected<Scalar> projection_error_2d(const Eigen::MatrixBase<Derived>& points, const Pose<Scalar>& estimate,
                                     const Pose<Scalar>& truth, const CameraT<Scalar>& camera) {
  if (Status s = detail::validate_metric_points(points, "projection_error_2d"); !s) return s.error();
  if (Status s = detail::validate_metric_poses(estimate, truth, "projection_error_2d"); !s) return s.error();
  if (Status s = camera.validate(); !s) return Error{s.error().code, "projection_error_2d: " + s.error().message};
  double sum = 0;
  bool estimate_behind = false;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Matrix<Scalar, 3, 1> x = points.col(i).template cast<Scalar>();
    const Eigen::Matrix<Scalar, 3, 1> p_gt = truth.R * x + truth.t;
    if (!(p_gt.z() > Scalar(0)))
      return Error{ErrorCode::InvalidArgument, "projection_error_2d: the true pose puts point " + std::to_string(i) +
                                                   " at or behind the camera (z <= 0)"};
    const Eigen::Matrix<Scalar, 3, 1> p_est = estimate.R * x + estimate.t;
    if (!(p_est.z() > Scalar(0))) {
      estimate_behind = true;
      continue;
    }
    sum += static_cast<double>((camera.project(p_est) - camera.project(p_gt)).norm());
  }
  if (estimate_behind) return std::numeric_limits<Scalar>::infinity();
  return static_cast<Scalar>(sum / static_cast<double>(points.cols()));
}

/// Compiled mode: see HEATPOSE_INSTANTIATE_ERRORS; the camera overloads, per camera model.
#define HEATPOSE_INSTANTIATE_ERRORS_CAMERA(EXTERN, S, C)                                                         \
  EXTERN template Expected<S> projection_error_2d(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, \
                                                  const Pose<S>&, const Pose<S>&, const C<S>&);
/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_ERRORS(EXTERN, S)                                                        \
  EXTERN template S rotation_error_deg(const Eigen::Matrix<S, 3, 3>&, const Eigen::Matrix<S, 3, 3>&); \
  EXTERN template S rotation_error_deg(const Pose<S>&, const Pose<S>&);                               \
  EXTERN template S translation_error(const Pose<S>&, const Pose<S>&);                                \
  EXTERN template bool cm_degree_correct(const Pose<S>&, const Pose<S>&, const CmDegreeOptions<S>&);  \
  HEATPOSE_FOR_EACH_CAMERA(HEATPOSE_INSTANTIATE_ERRORS_CAMERA, EXTERN, S)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_ERRORS(extern, float)
HEATPOSE_INSTANTIATE_ERRORS(extern, double)
#endif

}  // namespace heatpose
