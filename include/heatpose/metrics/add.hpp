// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/add.hpp
/// ADD, the average distance of model points (Hinterstoisser et al., ACCV 2012), as
/// bop_toolkit's `pose_error.add`:
///
///     ADD(est, gt) = 1/N sum_i || (R_e x_i + t_e) - (R_g x_i + t_g) ||
///
/// over the model points x_i (object frame, model units), i.e. in the camera frame. A pose
/// counts as correct when ADD < fraction * diameter (LINEMOD: 0.1, see metrics/recall.hpp).
///
/// Which points: the standard (BOP, PoseCNN, PVNet) is all model vertices. The HeatNet
/// authors' code averaged over the 50 FPS keypoints instead. Both give exactly |t_e - t_g|
/// for a pure translation error, but for a rotation error each point contributes in
/// proportion to its distance from the rotation axis, and FPS keypoints sit at the
/// extremities of the model, so ADD over keypoints is usually larger than over vertices
/// (a stricter test) and is computed from far fewer samples. Pass the keypoints as `points`
/// to reproduce the authors' numbers; keep the threshold relative to the model's diameter.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/metrics/detail/validate.hpp"

namespace heatpose {

namespace detail {

/// ADD without input checks. (R_e - R_g) x + (t_e - t_g) is the same difference as
/// bop_toolkit's pts_est - pts_gt with one matrix product per point instead of two.
template <typename Derived, typename Scalar>
Scalar add_error_unchecked(const Eigen::MatrixBase<Derived>& points, const Pose<Scalar>& estimate,
                           const Pose<Scalar>& truth) {
  Scalar dr[3][3], dt[3];  // element loops: no Eigen expression family per call site
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) dr[r][c] = estimate.R(r, c) - truth.R(r, c);
    dt[r] = estimate.t(r) - truth.t(r);
  }
  double sum = 0;  // float sums in double: a 40k-term float running sum loses ~15 bits
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Scalar x[3] = {static_cast<Scalar>(points(0, i)), static_cast<Scalar>(points(1, i)),
                         static_cast<Scalar>(points(2, i))};
    Scalar e[3];
    for (int r = 0; r < 3; ++r) e[r] = dr[r][0] * x[0] + dr[r][1] * x[1] + dr[r][2] * x[2] + dt[r];
    sum += static_cast<double>(std::sqrt(e[0] * e[0] + (e[1] * e[1] + e[2] * e[2])));
  }
  return static_cast<Scalar>(sum / static_cast<double>(points.cols()));
}

}  // namespace detail

/// ADD (see the file comment). `points` is 3xN in the object frame, any Eigen expression.
/// Errors (InvalidArgument): no points, not 3 rows, a non-finite point or pose.
template <typename Derived, typename Scalar>
Expected<Scalar> add_error(const Eigen::MatrixBase<Derived>& points, const Pose<Scalar>& estimate,
                           const Pose<Scalar>& truth) {
  if (Status s = detail::validate_metric_points(points, "add_error"); !s) return s.error();
  if (Status s = detail::validate_metric_poses(estimate, truth, "add_error"); !s) return s.error();
  return detail::add_error_unchecked(points, estimate, truth);
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_ADD(EXTERN, S)                                                                            \
  EXTERN template Expected<S> add_error(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const Pose<S>&, \
                                        const Pose<S>&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_ADD(extern, float)
HEATPOSE_INSTANTIATE_ADD(extern, double)
#endif

}  // namespace heatpose
