// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file robust/pnp_ransac.hpp
/// `solve_pnp_ransac`: robust PnP from 2D-3D correspondences with wrong ones among them.
///
/// Hypotheses come from P3P (Ding et al., default) or EPnP on 4-5 points; each is scored
/// by MSAC on the reprojection error in pixels over all points; a new best model is locally
/// optimised (LM on its inliers); the winner gets the engine's final LM refinement on the
/// points within ransac.final_threshold_scale x the threshold, weighted by the optional
/// per-point scores and 2x2 information matrices; for planar objects the mirror pose of the
/// planar ambiguity is refined too and kept if it scores better. The inlier flags returned
/// are recomputed for the pose actually returned (not the hypothesis's).
/// Per-point scores (heatmap peak values) also order PROSAC sampling: confident keypoints
/// are tried first. The engine is robust/ransac.hpp, the estimator
/// robust/estimators/absolute_pose.hpp; this entry point only checks, normalises, runs them
/// and reports.
#pragma once

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/camera_list.hpp"
#include "heatpose/core/detail/correspondences.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/refine/refine_pose.hpp"
#include "heatpose/robust/estimators/absolute_pose.hpp"
#include "heatpose/robust/ransac.hpp"

namespace heatpose {

/// Which minimal solver makes RANSAC's hypotheses.
enum class MinimalSolver {
  P3P,   ///< Ding et al.'s P3P on 3 points (up to 4 hypotheses per sample): fewest samples needed
  EPnP,  ///< EPnP on `epnp_sample_size` (4 or 5) points: one hypothesis per sample
};

/// Robust PnP's options: the engine's (shared by every estimator), the final refinement's,
/// the minimal solver and the inlier threshold in px (PoseLib's AbsolutePoseOptions pattern).
template <typename Scalar>
struct PnpRansacOptions {
  /// Samples, sampling, local optimisation, final refinement; final_threshold_scale is 2 here:
  /// the final refit uses the points within 2 x threshold_px (5 sigma at the default, as
  /// generous as OpenCV's 8 px), because a hypothesis slightly off in rotation pushes the true
  /// inliers farthest from the centre past the threshold, and a refit without them cannot
  /// correct it (measured: 17% higher median rotation error at 1 x, none at 2 x).
  RansacOptions<Scalar> ransac = [] {
    RansacOptions<Scalar> r;
    r.final_threshold_scale = Scalar(2);
    return r;
  }();
  /// The final refinement's LM (iterations, loss, tolerances), weighted by the per-point
  /// scores and information matrices of PointTerms.
  RefineOptions<Scalar> refine = [] {
    RefineOptions<Scalar> r;
    r.cost_tolerance = Scalar(1e-10);
    return r;
  }();
  MinimalSolver solver = MinimalSolver::P3P;
  int epnp_sample_size = 5;  ///< 4 or 5, for MinimalSolver::EPnP
  /// Inlier threshold on the reprojection error, px. With Gaussian keypoint noise of sigma
  /// per coordinate the error norm is Rayleigh-distributed and 2.45 sigma keeps 95% of the
  /// inliers (chi-square, 2 dof), so 3 px suits heatmap keypoints with sigma ~ 1.2 px; MSAC
  /// weighs errors below it, and the final refinement on the inliers recovers accuracy.
  /// Raise it (2.45-3 sigma) for noisier keypoints.
  Scalar threshold_px = Scalar(3);
  int local_optimization_iterations = 8;  ///< LM iterations per local optimisation round

  /// InvalidArgument naming the option (prefixed by `who`) when one is out of range.
  Status validate(const char* who) const {
    if (const Status s = ransac.validate(who); !s) return s;
    const auto name = [who] { return std::string(who); };
    if (!(threshold_px > 0) || !std::isfinite(static_cast<double>(threshold_px)))
      return Status(ErrorCode::InvalidArgument, name() + ": threshold_px must be finite and > 0");
    if (solver == MinimalSolver::EPnP && epnp_sample_size != 4 && epnp_sample_size != 5)
      return Status(ErrorCode::InvalidArgument,
                    name() + ": epnp_sample_size must be 4 or 5, got " + std::to_string(epnp_sample_size));
    if (local_optimization_iterations < 0)
      return Status(ErrorCode::InvalidArgument, name() + ": local_optimization_iterations must be >= 0");
    if (const Status s = refine.validate(who); !s) return detail::status_in_field(s, who, "refine");
    return Status::ok();
  }
};
using PnpRansacOptionsF = PnpRansacOptions<float>;
using PnpRansacOptionsD = PnpRansacOptions<double>;

template <typename Scalar>
struct PnpRansacResult : RansacStatus<PnpRansacResult<Scalar>> {
  Pose<Scalar> pose;   ///< cam_T_obj: object -> camera
  InlierMask inliers;  ///< per point: error < threshold_px for `pose`
  int num_inliers = 0;
  int iterations = 0;  ///< minimal samples drawn
  int local_optimizations = 0;
  Scalar inlier_rms_px = 0;  ///< RMS reprojection error over the inliers, px
};
using PnpRansacResultF = PnpRansacResult<float>;
using PnpRansacResultD = PnpRansacResult<double>;

namespace detail {

/// The estimator over the normalised inputs of one solve_pnp_ransac call; `checked_terms`:
/// the weights and information matrices refine::fill_terms checked (its depth terms unused).
template <typename Scalar>
AbsolutePoseEstimator pnp_estimator(const Matrix3Xd_& x, const Matrix2Xd_& uv, const Matrix2Xd_& xn,
                                    const Matrix3Xd_& bearings, const PinholeCamera<Scalar>& camera, int sample_size,
                                    const PnpRansacOptions<Scalar>& options, const RefineProblem& checked_terms,
                                    const Eigen::Matrix2d* distortion) {
  AbsolutePoseEstimator est;
  est.problem = RefineProblem::reprojection(x.data(), uv.data(), static_cast<int>(x.cols()), camera);
  est.problem.weights = checked_terms.weights;
  est.problem.information = checked_terms.information;
  est.problem.distortion = distortion;
  est.xn = xn.data();
  est.bearings = bearings.data();
  est.minimal_size = sample_size;
  est.local_optimization_iterations = options.local_optimization_iterations;
  est.final_refine = options.refine.template cast<double>();
  // The planar mirror is an alternative of the final refinement only: no PCA without one.
  est.planar = options.ransac.final_refinement &&
               points_are_planar(x.data(), est.problem.n, 1e-3, est.plane_centroid, est.plane_normal);
  return est;
}

}  // namespace detail

namespace detail {
/// solve_pnp_ransac's body; `distortion`: per-point lens Jacobians when `image_points` are
/// ideal px of a distorted camera (core/detail/correspondences.hpp, lens::to_ideal), else null.
template <typename D3, typename D2, typename Scalar>
PnpRansacResult<Scalar> pnp_ransac_solve(const Eigen::MatrixBase<D3>& points, const Eigen::MatrixBase<D2>& image_points,
                                         const PinholeCamera<Scalar>& camera, const PnpRansacOptions<Scalar>& options,
                                         const PointTerms<Scalar>& terms, const Eigen::Matrix2d* distortion) {
  PnpRansacResult<Scalar> result;
  const int m = options.solver == MinimalSolver::P3P ? 3 : options.epnp_sample_size;
  const Eigen::Index n = points.cols();
  result.inliers = InlierMask::Constant(n, false);
  if (Status s = options.validate("solve_pnp_ransac"); !s) return result.fail(std::move(s));
  if (Status s = detail::check_pnp_input("solve_pnp_ransac", points, image_points, camera, m + 1); !s)
    return result.fail(std::move(s));
  detail::refine::RefineBuffers terms_buffers;
  RefineProblem checked_terms;
  if (Status s = detail::refine::fill_terms("solve_pnp_ransac", n, terms, terms_buffers, checked_terms); !s)
    return result.fail(std::move(s));
  // Normalise: double copies, normalised image points and unit bearings.
  const detail::Matrix3Xd_ x = points.template cast<double>();
  const detail::Matrix2Xd_ uv = image_points.template cast<double>();
  const detail::Matrix2Xd_ xn = detail::normalized_image_points(image_points, camera);
  detail::Matrix3Xd_ bearings(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double len = std::sqrt(xn(0, i) * xn(0, i) + xn(1, i) * xn(1, i) + 1.0);
    bearings(0, i) = xn(0, i) / len;
    bearings(1, i) = xn(1, i) / len;
    bearings(2, i) = 1.0 / len;
  }
  const AbsolutePoseEstimator est =
      detail::pnp_estimator(x, uv, xn, bearings, camera, m, options, checked_terms, distortion);
  // RANSAC (PROSAC when scores are given), with the final refinement inside the engine.
  const double threshold = static_cast<double>(options.threshold_px);
  const RansacResult<Pose<double>> best = ransac_scored(est, options.ransac, threshold, checked_terms.weights);
  result.iterations = best.iterations;
  result.local_optimizations = best.lo_runs;
  const int min_inliers = options.ransac.min_inliers > 0 ? options.ransac.min_inliers : m + 1;
  InlierStats stats;
  const Status accepted = ransac_accept(est, best, threshold, min_inliers,
                                        {"solve_pnp_ransac", "pose", "px", "degenerate or collinear points?"},
                                        result.pose, result.inliers, stats);
  result.num_inliers = stats.count;
  result.inlier_rms_px = static_cast<Scalar>(stats.rms);
  if (!accepted) return result.fail(accepted);
  result.status = Status::ok();
  return result;
}
}  // namespace detail

/// Robust PnP: 3xN object points, 2xN pixels (N >= 4 for P3P, N >= epnp_sample_size + 1 for
/// EPnP), pinhole camera. `terms.weights` are per-point scores (PROSAC order and refinement
/// weights, >= 0) and `terms.information` per-point 2x2 information matrices for the
/// refinement; depth terms are ignored here (use refine_pose on the result).
/// Fails (status false, message says why) on invalid input or options, or when no model
/// reaches `ransac.min_inliers`; never returns a non-finite pose.
template <typename D3, typename D2, typename Scalar>
PnpRansacResult<Scalar> solve_pnp_ransac(const Eigen::MatrixBase<D3>& points, const Eigen::MatrixBase<D2>& image_points,
                                         const PinholeCamera<Scalar>& camera,
                                         const PnpRansacOptions<Scalar>& options = {},
                                         const PointTerms<Scalar>& terms = {}) {
  return detail::pnp_ransac_solve(points, image_points, camera, options, terms, nullptr);
}

/// Robust PnP through a lens model (OpenCvCamera, FisheyeCamera): `image_points` are raw
/// (distorted) image px. They are undistorted once; hypotheses come from the undistorted
/// rays, and the inlier threshold, the scores and the refinement (weighted by `terms`, whose
/// information matrices are in image px) act on the reprojection error in IMAGE px, through
/// each point's lens Jacobian (first order: exact as the error goes to zero). A point the
/// model cannot undistort is an InvalidArgument naming it.
template <typename D3, typename D2, template <typename> class CameraT, typename Scalar,
          detail::EnableIfDistorted<CameraT<Scalar>> = 0>
PnpRansacResult<Scalar> solve_pnp_ransac(const Eigen::MatrixBase<D3>& points, const Eigen::MatrixBase<D2>& image_points,
                                         const CameraT<Scalar>& camera, const PnpRansacOptions<Scalar>& options = {},
                                         const PointTerms<Scalar>& terms = {}) {
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> ideal;
  std::vector<Eigen::Matrix2d> jacobians;
  if (Status s = detail::lens::to_ideal("solve_pnp_ransac", points, image_points, camera, 1, ideal, jacobians); !s) {
    PnpRansacResult<Scalar> result;
    result.inliers = InlierMask::Constant(points.cols(), false);
    return result.fail(std::move(s));
  }
  return detail::pnp_ransac_solve(points, ideal, camera.pinhole(), options, terms, jacobians.data());
}

/// Compiled mode: see HEATPOSE_INSTANTIATE_PNP_RANSAC; the camera overloads, per camera model.
#define HEATPOSE_INSTANTIATE_PNP_RANSAC_CAMERA(EXTERN, S, C)                                                         \
  EXTERN template PnpRansacResult<S> solve_pnp_ransac(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, \
                                                      const Eigen::MatrixBase<Eigen::Matrix<S, 2, Eigen::Dynamic>>&, \
                                                      const C<S>&, const PnpRansacOptions<S>&, const PointTerms<S>&);
/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_PNP_RANSAC(EXTERN, S) \
  HEATPOSE_FOR_EACH_CAMERA(HEATPOSE_INSTANTIATE_PNP_RANSAC_CAMERA, EXTERN, S)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_PNP_RANSAC(extern, float)
HEATPOSE_INSTANTIATE_PNP_RANSAC(extern, double)
#endif

}  // namespace heatpose
