// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file pipeline/pose_from_keypoints.hpp
/// `pose_from_keypoints`: K image keypoints (any source, ImageKeypoints) + their K 3D
/// keypoints -> the object's pose, its covariance and the gate's verdict. The same stage
/// estimate_pose runs after decoding, so keypoints from another decoder, or undistorted by
/// the caller's own code, get the same weighting, refinement and validity gate:
///
///   1. select: valid keypoints with a finite position (and, optionally, drop those rounding
///      to the pixel of a better-scored one, as the HeatNet authors did);
///   2. RANSAC PnP (P3P hypotheses, MSAC, local optimisation) with PROSAC ordering by score,
///      and the final Levenberg-Marquardt refinement on the inliers weighted by the scores
///      and the information matrices;
///   3. the pose's 6x6 covariance (refine/covariance.hpp: rotation tangent in the camera
///      frame [rad], then translation [model units]) and its per-axis standard deviations;
///   4. the validity gate (pipeline/gate.hpp) on the pose, the inliers and the covariance.
///
/// Frames: `keypoints_3d` is 3xK in the object frame; the pose maps object to camera
/// (p_cam = R p_obj + t); `camera` is the image's. Bad input or options: InvalidArgument
/// naming the argument. Data-dependent failures (too few valid keypoints, no consensus, the
/// gate): NoConsensus; the pose is then the identity and must not be used.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/pipeline/gate.hpp"
#include "heatpose/pipeline/keypoints.hpp"
#include "heatpose/refine/covariance.hpp"
#include "heatpose/robust/pnp_ransac.hpp"

namespace heatpose {

template <typename Scalar>
struct KeypointPoseOptions {
  /// Drop a keypoint whose image position rounds to the pixel of a better-scored one (the
  /// authors' preprocessing before cv2.solvePnPRansac). Off by default: distinct keypoints
  /// may legitimately project close together.
  bool drop_duplicate_pixels = false;
  /// Use the scores for PROSAC ordering and as refinement weights.
  bool use_scores = true;
  /// Use the information matrices in the refinement and the covariance (without them the
  /// covariance takes the keypoint noise from the residuals).
  bool use_covariance = true;
  /// Fewer usable keypoints than this is a failure (>= 4). K below it is an invalid argument.
  int min_keypoints = 6;
  /// Robust PnP: the engine (`pnp.ransac`), the final refinement (`pnp.refine`), the minimal
  /// solver and the inlier threshold in IMAGE px (`pnp.threshold_px`).
  PnpRansacOptions<Scalar> pnp;
  /// The pose-validity gate every success passes.
  PoseGateOptions<Scalar> gate;

  /// InvalidArgument naming the field, prefixed by `who`.
  Status validate(const char* who) const {
    if (min_keypoints < 4)
      return Status(ErrorCode::InvalidArgument,
                    std::string(who) + ": min_keypoints must be >= 4, got " + std::to_string(min_keypoints));
    if (Status s = pnp.validate(who); !s) return detail::status_in_field(s, who, "pnp");
    return gate.validate(who);
  }
};
using KeypointPoseOptionsF = KeypointPoseOptions<float>;
using KeypointPoseOptionsD = KeypointPoseOptions<double>;

/// Wall time of each stage of one call, microseconds.
struct PipelineTimings {
  double decode_us = 0;
  double ransac_us = 0;  ///< RANSAC incl. its final refinement, the covariance and the gate
  double depth_us = 0;   ///< RGB-D: lifting, 3D-3D RANSAC, joint refinement
  double total_us = 0;
};

/// The pose of one detection and how well the data support it.
template <typename Scalar>
struct KeypointPoseResult {
  Pose<Scalar> pose;  ///< cam_T_obj: object -> camera (identity on failure)
  /// 6x6 covariance of `pose` (success only, else zero): rows/cols (w, dt), w the rotation
  /// tangent in the camera frame (rad, R_true = exp([w]x) R), dt the translation (model units).
  PoseCovariance<Scalar> covariance = PoseCovariance<Scalar>::Zero();
  Eigen::Matrix<Scalar, 3, 1> rotation_std_deg = Eigen::Matrix<Scalar, 3, 1>::Zero();  ///< about camera x, y, z
  Eigen::Matrix<Scalar, 3, 1> translation_std = Eigen::Matrix<Scalar, 3, 1>::Zero();   ///< along camera x, y, z
  InlierMask used;                                                                     ///< per keypoint: passed to PnP
  InlierMask inliers;        ///< per keypoint: reprojection inlier of `pose`
  InlierMask depth_inliers;  ///< RGB-D: per keypoint, 3D inlier of `pose` (empty for RGB)
  int num_used = 0;
  int num_inliers = 0;
  int iterations = 0;  ///< RANSAC samples drawn
  Scalar inlier_rms_px = 0;
  Scalar threshold_px = 0;  ///< the RANSAC inlier threshold used, image px
  /// The gate's view of `pose`, in [0, 1]: inlier fraction x min(1, spread ratio); set
  /// whenever a pose was found, also when the gate rejected it.
  Scalar quality = 0;
  GateFailure rejection = GateFailure::None;  ///< why the gate rejected the pose
  PipelineTimings timings;
  Status status;  ///< why it failed, when it did
  explicit operator bool() const { return static_cast<bool>(status); }
  const Error& error() const { return status.error(); }
};
using KeypointPoseResultF = KeypointPoseResult<float>;
using KeypointPoseResultD = KeypointPoseResult<double>;

/// Buffers reused across calls (one per thread): the selected keypoints packed for PnP.
template <typename Scalar>
struct KeypointPoseWorkspace {
  std::vector<int> selected;                              ///< n indices into the K keypoints
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> points;        ///< 3xn, object frame
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> image_points;  ///< 2xn, image px
  std::vector<Scalar> weights;                            ///< n scores (1 without)
  std::vector<Eigen::Matrix<Scalar, 2, 2>> information;   ///< n, image px^-2 (identity without)
  std::vector<Scalar> covariance_weights;                 ///< n: weight of inliers, 0 otherwise
  /// A distorted camera: `image_points` hold ideal (undistorted) px of its intrinsics, these
  /// the n lens Jacobians d(image px)/d(ideal px) and `raw_image_points` the image px
  /// (empty for a pinhole camera).
  std::vector<Eigen::Matrix2d> distortion;
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> raw_image_points;
};
using KeypointPoseWorkspaceF = KeypointPoseWorkspace<float>;
using KeypointPoseWorkspaceD = KeypointPoseWorkspace<double>;

namespace detail {
namespace pipeline {

inline double elapsed_us(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - since).count();
}

/// The 3D keypoints against the K inputs (`noun`: "image keypoints", "heatmaps"): 3xK, K >=
/// min_keypoints, finite. Shared by pose_from_keypoints and estimate_pose.
template <typename D3>
Status check_keypoints_3d(const char* who, const Eigen::MatrixBase<D3>& keypoints_3d, Eigen::Index k, const char* noun,
                          int min_keypoints) {
  const auto name = [who] { return std::string(who); };
  if (keypoints_3d.rows() != 3) return Status(ErrorCode::InvalidArgument, name() + ": keypoints_3d must be 3xK");
  if (keypoints_3d.cols() != k)
    return Status(ErrorCode::InvalidArgument, name() + ": " + std::to_string(k) + " " + noun + " but " +
                                                  std::to_string(keypoints_3d.cols()) + " 3D keypoints");
  if (k < min_keypoints)
    return Status(ErrorCode::InvalidArgument, name() + ": K = " + std::to_string(k) +
                                                  " keypoints, fewer than min_keypoints = " +
                                                  std::to_string(min_keypoints) + " (a pose needs at least that many)");
  if (!keypoints_3d.allFinite())
    return Status(ErrorCode::InvalidArgument, name() + ": keypoints_3d has non-finite entries");
  return Status::ok();
}

/// The checks every keypoint-to-pose entry runs before any work.
template <typename Scalar, typename D3, typename Camera>
Status check_input(const char* who, const ImageKeypoints<Scalar>& keypoints, const Camera& camera,
                   const Eigen::MatrixBase<D3>& keypoints_3d, const KeypointPoseOptions<Scalar>& options) {
  if (Status s = camera.validate(); !s) return Status(s.error().code, std::string(who) + ": " + s.error().message);
  if (Status s = options.validate(who); !s) return s;
  if (Status s =
          pipeline::check_keypoints_3d(who, keypoints_3d, keypoints.size(), "image keypoints", options.min_keypoints);
      !s)
    return s;
  return keypoints.validate(who);
}

/// Step 1: the usable keypoints packed into the workspace; result.used and num_used.
template <typename Scalar, typename D3>
void select(const ImageKeypoints<Scalar>& keypoints, const Eigen::MatrixBase<D3>& keypoints_3d,
            const KeypointPoseOptions<Scalar>& options, KeypointPoseWorkspace<Scalar>& ws,
            KeypointPoseResult<Scalar>& result) {
  const Eigen::Index k_count = keypoints.size();
  ws.selected.clear();
  for (Eigen::Index k = 0; k < k_count; ++k)
    if (keypoints.is_valid(k)) ws.selected.push_back(static_cast<int>(k));
  if (options.drop_duplicate_pixels) {
    // Best score first, then keep the first keypoint to claim each rounded pixel.
    std::stable_sort(ws.selected.begin(), ws.selected.end(),
                     [&](int a, int b) { return keypoints.score(a) > keypoints.score(b); });
    std::size_t kept = 0;
    for (std::size_t i = 0; i < ws.selected.size(); ++i) {
      const auto xy = keypoints.xy.col(ws.selected[i]);
      bool duplicate = false;
      for (std::size_t j = 0; j < kept && !duplicate; ++j) {
        const auto other = keypoints.xy.col(ws.selected[j]);
        duplicate = std::lround(xy.x()) == std::lround(other.x()) && std::lround(xy.y()) == std::lround(other.y());
      }
      if (!duplicate) ws.selected[kept++] = ws.selected[i];
    }
    ws.selected.resize(kept);
    std::sort(ws.selected.begin(), ws.selected.end());
  }
  const auto n = static_cast<Eigen::Index>(ws.selected.size());
  result.used = InlierMask::Constant(k_count, false);
  result.inliers = InlierMask::Constant(k_count, false);
  result.num_used = static_cast<int>(n);
  ws.points.resize(3, n);
  ws.image_points.resize(2, n);
  ws.weights.resize(static_cast<std::size_t>(n));
  ws.information.resize(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const int k = ws.selected[static_cast<std::size_t>(i)];
    result.used[k] = true;
    for (int r = 0; r < 3; ++r) ws.points(r, i) = static_cast<Scalar>(keypoints_3d(r, k));
    ws.image_points.col(i) = keypoints.xy.col(k);
    ws.weights[static_cast<std::size_t>(i)] = keypoints.score(k);
    if (keypoints.information.empty())
      ws.information[static_cast<std::size_t>(i)].setIdentity();
    else
      ws.information[static_cast<std::size_t>(i)] = keypoints.information[static_cast<std::size_t>(k)];
  }
}

/// Step 1b, a distorted camera: the selected keypoints in ideal px with their lens
/// Jacobians (core/detail/correspondences.hpp); a keypoint the lens model cannot undistort
/// is not used. A pinhole camera: nothing to do.
template <typename Scalar, typename Camera>
void undistort(const Camera& camera, KeypointPoseWorkspace<Scalar>& ws, KeypointPoseResult<Scalar>& result) {
  ws.distortion.clear();
  if constexpr (Camera::is_distorted) {
    const auto n = static_cast<Eigen::Index>(ws.selected.size());
    ws.distortion.resize(static_cast<std::size_t>(n));
    ws.raw_image_points.resize(2, n);
    Eigen::Index kept = 0;
    Eigen::Matrix<Scalar, 2, 1> xn = Eigen::Matrix<Scalar, 2, 1>::Zero();
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto si = static_cast<std::size_t>(i), sk = static_cast<std::size_t>(kept);
      const Eigen::Matrix<Scalar, 2, 1> raw = ws.image_points.col(i);
      if (!camera.undistort_point(raw, xn) ||
          !lens::ideal_point(camera, xn, ws.image_points, kept, ws.distortion[sk])) {
        result.used[ws.selected[si]] = false;
        --result.num_used;
        continue;
      }
      ws.raw_image_points.col(kept) = raw;
      ws.selected[sk] = ws.selected[si];
      ws.points.col(kept) = ws.points.col(i);
      ws.weights[sk] = ws.weights[si];
      ws.information[sk] = ws.information[si];
      ++kept;
    }
    ws.selected.resize(static_cast<std::size_t>(kept));
    ws.points.conservativeResize(3, kept);
    ws.image_points.conservativeResize(2, kept);
    ws.raw_image_points.conservativeResize(2, kept);
    ws.weights.resize(static_cast<std::size_t>(kept));
    ws.information.resize(static_cast<std::size_t>(kept));
    ws.distortion.resize(static_cast<std::size_t>(kept));
  } else {
    (void)camera, (void)result;
  }
}

/// Step 2: RANSAC PnP on the selected keypoints (pose, inliers, counts; status).
template <typename Scalar>
void ransac(const PinholeCamera<Scalar>& camera, const KeypointPoseOptions<Scalar>& options, bool have_information,
            const KeypointPoseWorkspace<Scalar>& ws, KeypointPoseResult<Scalar>& result) {
  result.threshold_px = options.pnp.threshold_px;
  const auto n = static_cast<Eigen::Index>(ws.selected.size());
  if (n < options.min_keypoints) {
    result.status =
        Status(ErrorCode::NoConsensus, "pose_from_keypoints: only " + std::to_string(n) + " of " +
                                           std::to_string(result.used.size()) + " keypoints are valid (need " +
                                           std::to_string(options.min_keypoints) + ")");
    return;
  }
  PointTerms<Scalar> terms;
  if (options.use_scores) terms.weights = ws.weights.data();
  if (options.use_covariance && have_information) terms.information = ws.information.data();
  const auto ransac = pnp_ransac_solve(ws.points, ws.image_points, camera, options.pnp, terms,
                                       ws.distortion.empty() ? nullptr : ws.distortion.data());
  result.iterations = ransac.iterations;
  if (!ransac) {
    result.status = ransac.status;
    return;
  }
  result.pose = ransac.pose;
  result.inlier_rms_px = ransac.inlier_rms_px;
  result.num_inliers = ransac.num_inliers;
  for (Eigen::Index i = 0; i < n; ++i) result.inliers[ws.selected[static_cast<std::size_t>(i)]] = ransac.inliers(i);
  result.status = Status::ok();
}

/// Steps 3-4 on a pose with its inlier flags: the covariance from the inliers (and the depth
/// terms of the RGB-D path), then the gate, exactly once. On rejection: NoConsensus, identity.
template <typename Scalar, typename D3, typename Camera>
void finish(const ImageKeypoints<Scalar>& keypoints, const Eigen::MatrixBase<D3>& keypoints_3d, const Camera& camera,
            const KeypointPoseOptions<Scalar>& options, bool have_information, KeypointPoseWorkspace<Scalar>& ws,
            const Eigen::Matrix<Scalar, 3, 1>* depth_points, const Scalar* depth_weights,
            KeypointPoseResult<Scalar>& result) {
  const auto n = static_cast<Eigen::Index>(ws.selected.size());
  ws.covariance_weights.assign(static_cast<std::size_t>(n), Scalar(0));
  for (Eigen::Index i = 0; i < n; ++i)
    if (result.inliers[ws.selected[static_cast<std::size_t>(i)]])
      ws.covariance_weights[static_cast<std::size_t>(i)] =
          options.use_scores ? ws.weights[static_cast<std::size_t>(i)] : Scalar(1);
  PointTerms<Scalar> terms;
  terms.weights = ws.covariance_weights.data();
  if (options.use_covariance && have_information) terms.information = ws.information.data();
  terms.depth_points = depth_points;
  terms.depth_weights = depth_weights;
  const auto covariance = pose_covariance_solve(ws.points, ws.image_points, camera.pinhole(), result.pose, terms,
                                                ws.distortion.empty() ? nullptr : ws.distortion.data());
  const GateReport<Scalar> gate = gate_pose(result.pose, keypoints_3d, result.inliers, result.num_used, camera,
                                            options.gate, covariance ? &*covariance : nullptr, &keypoints);
  result.quality = gate.quality;
  result.rejection = gate.rejection;
  if (gate && !covariance) {
    result.status = Status(ErrorCode::NoConsensus, "pose_from_keypoints: " + covariance.error().message);
  } else if (!gate) {
    result.status =
        Status(ErrorCode::NoConsensus, gate.message("pose_from_keypoints", result.num_inliers, result.num_used));
  } else {
    result.covariance = *covariance;
    const PoseStdDev<Scalar> sd = pose_std_dev(*covariance);
    result.rotation_std_deg = sd.rotation_deg;
    result.translation_std = sd.translation;
    return;
  }
  result.pose = Pose<Scalar>();
}

}  // namespace pipeline
}  // namespace detail

namespace detail {
namespace pipeline {

/// Steps 1-4 on checked input (pipeline::check_input, or estimate_pose's own checks of decoded
/// keypoints, which the decoder makes finite and positive definite).
template <typename Scalar, typename D3, typename Camera>
void run(const ImageKeypoints<Scalar>& keypoints, const Camera& camera, const Eigen::MatrixBase<D3>& keypoints_3d,
         const KeypointPoseOptions<Scalar>& options, KeypointPoseWorkspace<Scalar>& workspace,
         KeypointPoseResult<Scalar>& result) {
  const auto t0 = std::chrono::steady_clock::now();
  const bool have_information = !keypoints.information.empty();
  pipeline::select(keypoints, keypoints_3d, options, workspace, result);
  pipeline::undistort(camera, workspace, result);
  pipeline::ransac(camera.pinhole(), options, have_information, workspace, result);
  if (result.status)
    pipeline::finish(keypoints, keypoints_3d, camera, options, have_information, workspace,
                     static_cast<const Eigen::Matrix<Scalar, 3, 1>*>(nullptr), static_cast<const Scalar*>(nullptr),
                     result);
  result.timings.ransac_us = result.timings.total_us = pipeline::elapsed_us(t0);
}

}  // namespace pipeline
}  // namespace detail

/// The pose from K image keypoints and the K 3D keypoints (see the file comment).
/// `workspace` keeps buffers between calls; use one per thread.
template <typename Scalar, template <typename> class CameraT, typename D3>
KeypointPoseResult<Scalar> pose_from_keypoints(const ImageKeypoints<Scalar>& keypoints, const CameraT<Scalar>& camera,
                                               const Eigen::MatrixBase<D3>& keypoints_3d,
                                               const KeypointPoseOptions<Scalar>& options,
                                               KeypointPoseWorkspace<Scalar>& workspace) {
  KeypointPoseResult<Scalar> result;
  result.status = detail::pipeline::check_input("pose_from_keypoints", keypoints, camera, keypoints_3d, options);
  if (result.status) detail::pipeline::run(keypoints, camera, keypoints_3d, options, workspace, result);
  return result;
}

template <typename Scalar, template <typename> class CameraT, typename D3>
KeypointPoseResult<Scalar> pose_from_keypoints(const ImageKeypoints<Scalar>& keypoints, const CameraT<Scalar>& camera,
                                               const Eigen::MatrixBase<D3>& keypoints_3d,
                                               const KeypointPoseOptions<Scalar>& options = {}) {
  KeypointPoseWorkspace<Scalar> workspace;
  return pose_from_keypoints(keypoints, camera, keypoints_3d, options, workspace);
}

}  // namespace heatpose
