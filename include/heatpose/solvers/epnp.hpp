// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file solvers/epnp.hpp
/// `epnp`: non-iterative PnP after Lepetit, Moreno-Noguer and Fua, "EPnP: An Accurate O(n)
/// Solution to the PnP Problem" (IJCV 2009).
///
/// Every object point is an affine combination of control points, X_i = sum_j a_ij C_j
/// (C_0 = centroid, C_1..3 along the principal axes scaled by their standard deviations).
/// The camera-frame control points c_j then satisfy two linear equations per point,
///
///     sum_j a_ij (c_jx - x_i c_jz) = 0,   sum_j a_ij (c_jy - y_i c_jz) = 0,
///
/// in normalised image coordinates (x_i, y_i); stacked as M c = 0. M^T M is accumulated in
/// O(n) from four 4x4 moment sums. Its null space: for given control-point depths z the
/// x and y parts that minimise |M c| follow linearly (P_x z, P_y z), so eliminating them (a
/// Schur complement) leaves a 4x4 generalised symmetric eigenproblem whose eigenvectors are
/// the null vectors, instead of the published 12x12 eigen-decomposition (the same answer to
/// the tests' precision, about twice as fast; the tests keep the 12x12 one as their oracle).
/// c = sum_k beta_k v_k, with the betas from the control-point distances (candidates for
/// N = 1, 2, 3, 4 null vectors, each refined by Gauss-Newton). The candidate with the lowest
/// reprojection error wins; the pose is the rigid fit of the object points to their
/// camera-frame reconstruction. Planar objects use 3 control points (9 unknowns). The sign of
/// the solution is chosen so that most points (not one) lie in front of the camera. For
/// planar objects the mirror pose of the planar ambiguity is also refined and compared
/// (EpnpOptions::resolve_planar_ambiguity).
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/refine/lm.hpp"
#include "heatpose/solvers/detail/common.hpp"
#include "heatpose/solvers/detail/epnp.hpp"

namespace heatpose {

template <typename Scalar>
struct EpnpOptions {
  /// Planar when the thinnest principal axis (std. dev.) is below planar_ratio times the
  /// widest: then 3 control points are used. Above it the 4-point model is well conditioned
  /// (barycentric coordinates are normalised per axis).
  Scalar planar_ratio = Scalar(1e-3);
  /// Gauss-Newton/LM iterations on the reprojection error after EPnP (0 = plain EPnP).
  /// A few make the result the least-squares optimum, at ~2 us per iteration for 50 points.
  int refine_iterations = 0;
  /// Planar objects (see planar_ratio) have a two-fold ambiguity: a second pose, tilted the
  /// other way about the line of sight, reprojects almost as well. With this set, both it
  /// and EPnP's pose are refined (max(refine_iterations, 5) LM iterations) and the one with
  /// the lower reprojection error is returned; planar results are then always refined.
  bool resolve_planar_ambiguity = true;
};
using EpnpOptionsF = EpnpOptions<float>;
using EpnpOptionsD = EpnpOptions<double>;

/// EPnP on raw doubles, the form RANSAC's hypotheses use (no checks, no allocation, no
/// refinement): 3xN object points and 2xN NORMALISED image points ((u - cx) / fx, (v - cy) /
/// fy), column-major, n >= 4. False when EPnP fails (too few, coincident or collinear
/// points, no solution in front of the camera); `planar_ratio` as in EpnpOptions.
HEATPOSE_COMPILE_ON_USE
bool epnp_normalized(const double* points, const double* normalized_points, int n, double planar_ratio,
                     Pose<double>& pose) {
  return detail::solver::epnp(points, normalized_points, n, planar_ratio, pose) == detail::solver::EpnpFailure::None;
}

/// Whether the n object points (3xN, column-major) lie on a plane: their thinnest principal
/// axis (standard deviation) is at most `ratio` times the widest (EpnpOptions::planar_ratio).
/// Writes their centroid and the unit plane normal (the thinnest axis).
HEATPOSE_COMPILE_ON_USE
bool points_are_planar(const double* points, int n, double ratio, Eigen::Vector3d& centroid, Eigen::Vector3d& normal) {
  return detail::solver::is_planar(points, n, ratio, centroid, normal);
}

/// The other pose of the two-fold planar ambiguity (Schweighofer and Pinz, PAMI 2006) of
/// `pose` for object points on the plane through `centroid` with unit `normal` (object
/// frame): it reprojects the plane almost as `pose` does. A starting point: refine it before
/// comparing reprojection errors (epnp and robust PnP do).
HEATPOSE_COMPILE_ON_USE
Pose<double> planar_mirror_pose(const Pose<double>& pose, const Eigen::Vector3d& normal,
                                const Eigen::Vector3d& centroid) {
  return detail::solver::planar_mirror(pose, normal, centroid);
}

/// EPnP on n >= 4 correspondences: 3xN object points, 2xN pixels, pinhole camera.
/// Fails with InvalidArgument for n < 4, non-finite values or an invalid camera, and with
/// Degenerate for coincident or collinear object points or when no candidate puts most
/// points in front of the camera.
template <typename D3, typename D2, typename Scalar>
Expected<Pose<Scalar>> epnp(const Eigen::MatrixBase<D3>& points, const Eigen::MatrixBase<D2>& image_points,
                            const PinholeCamera<Scalar>& camera, const EpnpOptions<Scalar>& options = {}) {
  if (const Status s = detail::check_pnp_input("epnp", points, image_points, camera, 4); !s) return s.error();
  const detail::Matrix3Xd_ x = points.template cast<double>();
  const detail::Matrix2Xd_ uv = detail::normalized_image_points(image_points, camera);
  Pose<double> pose;
  detail::solver::EpnpInfo info;
  const detail::solver::EpnpFailure f = detail::solver::epnp(x.data(), uv.data(), static_cast<int>(x.cols()),
                                                             static_cast<double>(options.planar_ratio), pose, &info);
  if (f != detail::solver::EpnpFailure::None)
    return Error{ErrorCode::Degenerate, std::string("epnp: ") + detail::solver::to_string(f)};
  const bool disambiguate = info.planar && options.resolve_planar_ambiguity;
  if (options.refine_iterations > 0 || disambiguate) {
    const detail::Matrix2Xd_ px = image_points.template cast<double>();
    const RefineProblem pb = RefineProblem::reprojection(x.data(), px.data(), static_cast<int>(x.cols()), camera);
    RefineOptions<double> lm;  // the defaults' tolerances, no robust loss
    lm.max_iterations = disambiguate ? std::max(options.refine_iterations, 5) : options.refine_iterations;
    const RefineResult<double> first = refine_lm(pb, pose, lm);
    pose = first.pose;
    if (disambiguate) {
      const RefineResult<double> second = refine_lm(pb, planar_mirror_pose(pose, info.normal, info.centroid), lm);
      if (second.pose.is_finite() && second.final_cost < first.final_cost) pose = second.pose;
    }
  }
  if (!pose.is_finite()) return Error{ErrorCode::Degenerate, "epnp: no finite solution"};
  const Pose<Scalar> out = pose.template cast<Scalar>();
  if (!out.is_finite()) return Error{ErrorCode::Degenerate, "epnp: the pose is not finite in the requested precision"};
  return out;
}

/// EPnP through a lens model (OpenCvCamera, FisheyeCamera) on raw image px: the points are
/// undistorted first (a point the model cannot invert is an InvalidArgument naming it).
template <typename D3, typename D2, template <typename> class CameraT, typename Scalar,
          detail::EnableIfDistorted<CameraT<Scalar>> = 0>
Expected<Pose<Scalar>> epnp(const Eigen::MatrixBase<D3>& points, const Eigen::MatrixBase<D2>& image_points,
                            const CameraT<Scalar>& camera, const EpnpOptions<Scalar>& options = {}) {
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> ideal;
  std::vector<Eigen::Matrix2d> jacobians;
  if (Status s = detail::lens::to_ideal("epnp", points, image_points, camera, 4, ideal, jacobians); !s)
    return s.error();
  return epnp(points, ideal, camera.pinhole(), options);
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_EPNP(EXTERN, S)                                                            \
  EXTERN template Expected<Pose<S>> epnp(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, \
                                         const Eigen::MatrixBase<Eigen::Matrix<S, 2, Eigen::Dynamic>>&, \
                                         const PinholeCamera<S>&, const EpnpOptions<S>&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_EPNP(extern, float)
HEATPOSE_INSTANTIATE_EPNP(extern, double)
#endif

}  // namespace heatpose
