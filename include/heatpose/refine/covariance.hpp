// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file refine/covariance.hpp
/// `pose_covariance`: the 6x6 covariance of a refined pose cam_T_obj = (R, t), first order,
/// from the normal equations of the weighted least-squares problem refine_pose solves.
///
/// Parameterisation (the frame and the units of the result): the true pose is
///     R_true = exp([w]x) R,   t_true = t + dt,   xi = (w, dt),
/// w the rotation tangent in the CAMERA frame (rad), dt the translation in model units
/// (e.g. mm); covariance(xi) is returned with rows/columns (w_x, w_y, w_z, dt_x, dt_y, dt_z).
/// The Jacobian of a camera-frame point p = R X + t is dp/dxi = [-[R X]x, I].
///
/// Noise model. Reprojection residual r_i = pi(p_i) - u_i (px) has covariance Lambda_i^-1
/// (terms.information, the decoder's covariances inverted), or s^2 I when no information is
/// given, s^2 estimated from the residuals: sum_i ||r_i||^2 / (2 n - 6) over the active points.
/// Weights w_i (terms.weights: scores, 0 = not used) enter as refine_pose uses them, so the
/// estimate is the sandwich
///     Sigma = H^-1 M H^-1,  H = sum w_i J_i^T Lambda_i J_i,  M = sum w_i^2 J_i^T Lambda_i J_i,
/// which is exact to first order for any weights (with all w_i = 1 it is H^-1). Depth terms
/// (terms.depth_points with weight wd_i = 1 / sigma_d^2) are range measurements: only the
/// component along the viewing ray of p_i counts, J_d = (p_i / |p_i|)^T dp/dxi, with
/// information wd_i (the lateral part of a lifted point repeats the pixel's information).
/// Robust losses are not modelled: call it on the inliers (weight 0 for the others).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/camera_list.hpp"
#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/refine/refine_pose.hpp"

namespace heatpose {

template <typename Scalar>
using PoseCovariance = Eigen::Matrix<Scalar, 6, 6>;

/// Per-axis standard deviations of a pose covariance in readable units.
template <typename Scalar>
struct PoseStdDev {
  Eigen::Matrix<Scalar, 3, 1> rotation_deg = Eigen::Matrix<Scalar, 3, 1>::Zero();  ///< about camera x, y, z, degrees
  Eigen::Matrix<Scalar, 3, 1> translation = Eigen::Matrix<Scalar, 3, 1>::Zero();  ///< along camera x, y, z, model units
};

/// sqrt of the diagonal: rotation in degrees, translation in model units.
template <typename Scalar>
PoseStdDev<Scalar> pose_std_dev(const PoseCovariance<Scalar>& covariance) {
  PoseStdDev<Scalar> s;
  const double to_deg = 180.0 / 3.14159265358979323846;
  for (int a = 0; a < 3; ++a) {
    s.rotation_deg(a) = static_cast<Scalar>(std::sqrt(std::max(0.0, static_cast<double>(covariance(a, a)))) * to_deg);
    s.translation(a) = static_cast<Scalar>(std::sqrt(std::max(0.0, static_cast<double>(covariance(a + 3, a + 3)))));
  }
  return s;
}

namespace detail {
namespace covariance {

/// The sandwich estimator's sums: upper triangles (row by row) of H = sum w J^T L J and
/// M = sum w^2 J^T L J (depth terms: weight = information, so both get wd j j^T), the image
/// residuals' squared sum and how many image terms count.
struct Sums {
  double h[21] = {}, m[21] = {};
  double sum_sq = 0;
  int active = 0;
};

/// One point's image term: p = R X + t (camera frame, z > 0), dp = dp/dxi, weight w > 0,
/// information L (null: identity), lens Jacobian B (null: none; residual and Jacobian are
/// then B r and B J), and the observed pixel (u, v).
HEATPOSE_COMPILE_ON_USE
void add_image_term(const double (&p)[3], const double (&dp)[3][6], double w, const Eigen::Matrix2d* information,
                    const Eigen::Matrix2d* lens, const PinholeCamera<double>& camera, double u, double v, Sums& s) {
  const double fx = camera.fx, fy = camera.fy;
  const double iz = 1.0 / p[2];
  double du[2][3] = {{fx * iz, 0, -fx * p[0] * iz * iz}, {0, fy * iz, -fy * p[1] * iz * iz}};
  if (lens) refine::through_lens(*lens, du);
  double j[2][6];
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 6; ++c) j[r][c] = du[r][0] * dp[0][c] + du[r][1] * dp[1][c] + du[r][2] * dp[2][c];
  double l00 = 1, l01 = 0, l11 = 1;
  if (information) l00 = (*information)(0, 0), l01 = (*information)(0, 1), l11 = (*information)(1, 1);
  double lj0[6], lj1[6];  // Lambda J
  for (int c = 0; c < 6; ++c) lj0[c] = l00 * j[0][c] + l01 * j[1][c], lj1[c] = l01 * j[0][c] + l11 * j[1][c];
  for (int a = 0, k = 0; a < 6; ++a)
    for (int b = a; b < 6; ++b, ++k) {
      const double value = j[0][a] * lj0[b] + j[1][a] * lj1[b];
      s.h[k] += w * value;
      s.m[k] += w * w * value;
    }
  double ru = fx * p[0] * iz + camera.cx - u;
  double rv = fy * p[1] * iz + camera.cy - v;
  if (lens) {
    const Eigen::Matrix2d& b = *lens;
    const double r0 = ru, r1 = rv;
    ru = b(0, 0) * r0 + b(0, 1) * r1;
    rv = b(1, 0) * r0 + b(1, 1) * r1;
  }
  s.sum_sq += ru * ru + rv * rv;
  ++s.active;
}

/// One point's range term (weight wd > 0): the distance |p| and its Jacobian.
HEATPOSE_COMPILE_ON_USE
void add_depth_term(const double (&p)[3], const double (&dp)[3][6], double wd, Sums& s) {
  const double len = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
  double j[6];
  for (int c = 0; c < 6; ++c) j[c] = (p[0] * dp[0][c] + p[1] * dp[1][c] + p[2] * dp[2][c]) / len;
  for (int a = 0, k = 0; a < 6; ++a)
    for (int b = a; b < 6; ++b, ++k) s.h[k] += wd * j[a] * j[b], s.m[k] += wd * j[a] * j[b];
}

/// Sigma = H^-1 M H^-1 (times the residual variance without information matrices), through
/// the Cholesky factor of H.
template <typename Scalar>
Expected<PoseCovariance<Scalar>> sandwich(const Sums& s, bool have_information) {
  Eigen::Matrix<double, 6, 6> h, m;
  for (int a = 0, k = 0; a < 6; ++a)
    for (int b = a; b < 6; ++b, ++k) h(a, b) = h(b, a) = s.h[k], m(a, b) = m(b, a) = s.m[k];
  if (s.active < 3)
    return Error{ErrorCode::NoConsensus, "pose_covariance: " + std::to_string(s.active) +
                                             " points with a positive weight in front of the camera (need 3)"};
  Eigen::Matrix<double, 6, 6> l = h;
  if (!linalg::cholesky(l))
    return Error{ErrorCode::NoConsensus, "pose_covariance: the points do not constrain all six degrees of freedom"};
  Eigen::Matrix<double, 6, 6> x = m;
  linalg::cholesky_solve(l, x);  // H^-1 M
  Eigen::Matrix<double, 6, 6> xt;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) xt(r, c) = x(c, r);
  linalg::cholesky_solve(l, xt);  // H^-1 (H^-1 M)^T = H^-1 M H^-1 (M, H symmetric)
  double scale = 1.0;
  if (!have_information) {
    const int dof = 2 * s.active - 6;
    if (dof <= 0)
      return Error{ErrorCode::NoConsensus,
                   "pose_covariance: without information matrices the noise is estimated "
                   "from the residuals, which needs more than 3 points"};
    scale = s.sum_sq / dof;
  }
  PoseCovariance<Scalar> out;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) out(r, c) = static_cast<Scalar>(scale * 0.5 * (xt(r, c) + xt(c, r)));
  if (!linalg::all_finite(out))
    return Error{ErrorCode::NoConsensus, "pose_covariance: the covariance is not finite (in this Scalar type)"};
  return out;
}

}  // namespace covariance

/// pose_covariance's body; `distortion`: per-point lens Jacobians B when `image_points` are
/// ideal px of a distorted camera (the residual and its Jacobian are then B r and B J).
template <typename D3, typename D2, typename Scalar>
Expected<PoseCovariance<Scalar>> pose_covariance_solve(const Eigen::MatrixBase<D3>& points,
                                                       const Eigen::MatrixBase<D2>& image_points,
                                                       const PinholeCamera<Scalar>& camera,
                                                       const Pose<Scalar>& cam_T_obj, const PointTerms<Scalar>& terms,
                                                       const Eigen::Matrix2d* distortion) {
  if (const Status s = detail::check_pnp_input("pose_covariance", points, image_points, camera, 1); !s)
    return s.error();
  if (!cam_T_obj.is_finite()) return Error{ErrorCode::InvalidArgument, "pose_covariance: cam_T_obj is not finite"};
  detail::refine::RefineBuffers buf;
  RefineProblem checked;
  const Eigen::Index n = points.cols();
  if (const Status s = detail::refine::fill_terms("pose_covariance", n, terms, buf, checked); !s) return s.error();
  const PinholeCamera<double> cam{static_cast<double>(camera.fx), static_cast<double>(camera.fy),
                                  static_cast<double>(camera.cx), static_cast<double>(camera.cy)};
  const Pose<double> pose = cam_T_obj.template cast<double>();
  covariance::Sums sums;
  for (Eigen::Index i = 0; i < n; ++i) {
    double rx[3], p[3];
    for (int r = 0; r < 3; ++r) {
      rx[r] = pose.R(r, 0) * static_cast<double>(points(0, i)) + pose.R(r, 1) * static_cast<double>(points(1, i)) +
              pose.R(r, 2) * static_cast<double>(points(2, i));
      p[r] = rx[r] + pose.t(r);
    }
    if (!(p[2] > 0)) continue;
    // dp/dxi = [-[R X]x, I]: column a of -[q]x is e_a x q.
    const double dp[3][6] = {{0, rx[2], -rx[1], 1, 0, 0}, {-rx[2], 0, rx[0], 0, 1, 0}, {rx[1], -rx[0], 0, 0, 0, 1}};
    const double w = checked.weights ? checked.weights[i] : 1.0;
    if (w > 0)
      covariance::add_image_term(p, dp, w, checked.information ? &checked.information[i] : nullptr,
                                 distortion ? &distortion[i] : nullptr, cam, static_cast<double>(image_points(0, i)),
                                 static_cast<double>(image_points(1, i)), sums);
    const double wd = checked.depth_weights ? checked.depth_weights[i] : 0.0;
    if (wd > 0) covariance::add_depth_term(p, dp, wd, sums);
  }
  return covariance::sandwich<Scalar>(sums, checked.information != nullptr);
}
}  // namespace detail

/// The covariance of `cam_T_obj` (see the file comment) for 3xN object points, 2xN image
/// points (px), the camera and the per-point terms. Fails (InvalidArgument) on mismatched or
/// non-finite input, or (NoConsensus) when the active points do not constrain all six degrees
/// of freedom (fewer than 3 active points, or a singular information matrix).
template <typename D3, typename D2, typename Scalar>
Expected<PoseCovariance<Scalar>> pose_covariance(const Eigen::MatrixBase<D3>& points,
                                                 const Eigen::MatrixBase<D2>& image_points,
                                                 const PinholeCamera<Scalar>& camera, const Pose<Scalar>& cam_T_obj,
                                                 const PointTerms<Scalar>& terms = {}) {
  return detail::pose_covariance_solve(points, image_points, camera, cam_T_obj, terms, nullptr);
}

/// pose_covariance through a lens model (OpenCvCamera, FisheyeCamera), on raw image px: the
/// residuals and their Jacobians are in image px through each point's lens Jacobian, and
/// `terms.information` is in image px.
template <typename D3, typename D2, template <typename> class CameraT, typename Scalar,
          detail::EnableIfDistorted<CameraT<Scalar>> = 0>
Expected<PoseCovariance<Scalar>> pose_covariance(const Eigen::MatrixBase<D3>& points,
                                                 const Eigen::MatrixBase<D2>& image_points,
                                                 const CameraT<Scalar>& camera, const Pose<Scalar>& cam_T_obj,
                                                 const PointTerms<Scalar>& terms = {}) {
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> ideal;
  std::vector<Eigen::Matrix2d> jacobians;
  if (Status s = detail::lens::to_ideal("pose_covariance", points, image_points, camera, 1, ideal, jacobians); !s)
    return s.error();
  return detail::pose_covariance_solve(points, ideal, camera.pinhole(), cam_T_obj, terms, jacobians.data());
}

/// Compiled mode: see HEATPOSE_INSTANTIATE_COVARIANCE; the camera overloads, per camera model.
#define HEATPOSE_INSTANTIATE_COVARIANCE_CAMERA(EXTERN, S, C)                                      \
  EXTERN template Expected<PoseCovariance<S>> pose_covariance(                                    \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&,                              \
      const Eigen::MatrixBase<Eigen::Matrix<S, 2, Eigen::Dynamic>>&, const C<S>&, const Pose<S>&, \
      const PointTerms<S>&);
/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_COVARIANCE(EXTERN, S)                      \
  EXTERN template PoseStdDev<S> pose_std_dev(const PoseCovariance<S>&); \
  HEATPOSE_FOR_EACH_CAMERA(HEATPOSE_INSTANTIATE_COVARIANCE_CAMERA, EXTERN, S)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_COVARIANCE(extern, float)
HEATPOSE_INSTANTIATE_COVARIANCE(extern, double)
#endif

}  // namespace heatpose
