// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file pipeline/estimate_pose.hpp
/// `estimate_pose`: a network's keypoint heatmaps -> the object's pose, in one call, the way
/// the HeatNet method uses them (crop -> K heatmaps -> 2D keypoints -> PnP + RANSAC). It is
/// the composition of two public stages:
///
///   1. decode_image_keypoints (pipeline/keypoints.hpp): the [K, H, W] heatmaps (DARK by
///      default) -> sub-pixel keypoints with a score and a covariance, mapped to image px
///      through the detection's CropTransform (which must be the codec's input size);
///   2. pose_from_keypoints (pipeline/pose_from_keypoints.hpp): weighted RANSAC PnP, the
///      final refinement, the pose's covariance and the validity gate, with the inlier
///      threshold set per detection in heatmap px (threshold_heatmap_px).
///
/// The RGB-D form is in pipeline/estimate_pose_rgbd.hpp, the threaded batch in
/// pipeline/parallel.hpp. Frames: `keypoints_3d` are 3xK in the object frame (model units,
/// e.g. mm), keypoint k is heatmap k; the pose maps object to camera (p_cam = R p_obj + t);
/// `camera` is the full image's intrinsics. Bad input or options: InvalidArgument naming the
/// argument. Data-dependent failures (too few valid keypoints, no consensus, the gate):
/// NoConsensus; the pose is then the identity and must not be used.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/camera_list.hpp"
#include "heatpose/core/crop.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/tensor_view.hpp"
#include "heatpose/heatmap/codec.hpp"
#include "heatpose/pipeline/gate.hpp"
#include "heatpose/pipeline/keypoints.hpp"
#include "heatpose/pipeline/pose_from_keypoints.hpp"

namespace heatpose {

template <typename Scalar>
struct PipelineOptions {
  /// The network's heatmap codec: its grid must match the training targets and
  /// `codec.decoding` is how maps are read (the refinement, default DARK, and the map checks).
  /// Which refinement suits a network depends on its training: set the one its targets were
  /// matched to (a model's manifest records it); `decoder_mismatch(codec, r)` says why r is not.
  HeatmapCodec<Scalar> codec;
  /// A keypoint whose peak is not above this (nor codec.decoding.min_score) is invalid and
  /// never passed to PnP.
  Scalar min_keypoint_score = Scalar(0.1);
  /// Keypoints decoded from a peak on the heatmap's outermost row or column (`on_border`)
  /// are kept with their covariance times this (>= 1).
  Scalar border_variance_scale = Scalar(4);
  /// > 0: the RANSAC inlier threshold, in HEATMAP px, mapped per detection to image px
  /// through the codec stride and the crop scale (a network's keypoint error is about
  /// constant in heatmap px, so a fixed image-px threshold is too tight for near, large
  /// objects and too loose for far, small ones). 0: pose.pnp.threshold_px (image px) as is.
  /// Setting both is an error. 2 heatmap px (8 crop px at 256/64) keeps ~95% of keypoints
  /// with 0.8 hm px noise.
  Scalar threshold_heatmap_px = Scalar(2);
  /// Keypoints -> pose: selection, RANSAC PnP (`pose.pnp`), refinement, gate (`pose.gate`).
  KeypointPoseOptions<Scalar> pose;

  /// InvalidArgument naming the field (e.g. "estimate_pose: pose.gate.min_inliers ...").
  Status validate() const {
    if (Status s = codec.grid().validate(); !s) return s;
    const auto finite = [](Scalar v) { return std::isfinite(static_cast<double>(v)); };
    if (std::isnan(static_cast<double>(min_keypoint_score)))
      return Status(ErrorCode::InvalidArgument, "estimate_pose: min_keypoint_score must not be NaN");
    if (!(finite(border_variance_scale) && border_variance_scale >= 1))
      return Status(ErrorCode::InvalidArgument, "estimate_pose: border_variance_scale must be finite and >= 1");
    if (!(finite(threshold_heatmap_px) && threshold_heatmap_px >= 0))
      return Status(ErrorCode::InvalidArgument, "estimate_pose: threshold_heatmap_px must be finite and >= 0");
    if (threshold_heatmap_px > 0 && pose.pnp.threshold_px != PnpRansacOptions<Scalar>().threshold_px)
      return Status(
          ErrorCode::InvalidArgument,
          "estimate_pose: both threshold_heatmap_px (" + std::to_string(static_cast<double>(threshold_heatmap_px)) +
              " heatmap px) and pose.pnp.threshold_px (" + std::to_string(static_cast<double>(pose.pnp.threshold_px)) +
              " image px) are set: set threshold_heatmap_px = 0 to use an image-px threshold");
    if (Status s = codec.decoding.validate("estimate_pose"); !s)
      return detail::status_in_field(s, "estimate_pose", "codec.decoding");
    return detail::status_in_field(pose.validate("estimate_pose"), "estimate_pose", "pose");
  }

  /// The paper's configuration, reproduced with heatpose's solver: argmax decoding,
  /// unweighted RANSAC as the authors called cv2.solvePnPRansac (reprojection error 4 px,
  /// 100 iterations, confidence 0.99, 5-point EPnP hypotheses, refinement on the inliers,
  /// no local optimisation, no scores or covariances), after dropping keypoints that round
  /// to the same pixel.
  /// `codec`: the network's (its grid is kept; its decoding becomes the paper's argmax).
  static PipelineOptions paper(const HeatmapCodec<Scalar>& codec = HeatmapCodec<Scalar>()) {
    PipelineOptions o;
    o.codec = codec;
    o.codec.decoding.refinement = Refinement::Argmax;
    o.codec.decoding.min_score = 0;
    o.min_keypoint_score = 0;
    o.threshold_heatmap_px = 0;
    o.pose.drop_duplicate_pixels = true;
    o.pose.use_scores = false;
    o.pose.use_covariance = false;
    o.pose.pnp.threshold_px = Scalar(4);
    o.pose.pnp.ransac.max_iterations = 100;
    o.pose.pnp.ransac.min_iterations = 0;
    o.pose.pnp.ransac.confidence = Scalar(0.99);
    o.pose.pnp.solver = MinimalSolver::EPnP;
    o.pose.pnp.epnp_sample_size = 5;
    o.pose.pnp.ransac.local_optimization = false;
    o.pose.pnp.ransac.sampling = Sampling::Uniform;
    o.pose.min_keypoints = 6;
    return o;
  }
};
using PipelineOptionsF = PipelineOptions<float>;
using PipelineOptionsD = PipelineOptions<double>;

/// estimate_pose's result: pose_from_keypoints's, plus the K decoded keypoints.
template <typename Scalar>
struct PipelineResult : KeypointPoseResult<Scalar> {
  std::vector<DecodedKeypoint<Scalar>> keypoints;  ///< all K decoded keypoints, image px
};
using PipelineResultF = PipelineResult<float>;
using PipelineResultD = PipelineResult<double>;

/// Buffers reused across calls (one per thread), one member per stage: with a workspace, a
/// steady-state call allocates only inside the solver.
template <typename Scalar>
struct PipelineWorkspace {
  std::vector<DecodedKeypoint<Scalar>> decoded;  ///< stage 1, crop -> image px
  ImageKeypoints<Scalar> keypoints;              ///< stage 1's output
  KeypointPoseWorkspace<Scalar> pose;            ///< stage 2
};
using PipelineWorkspaceF = PipelineWorkspace<float>;
using PipelineWorkspaceD = PipelineWorkspace<double>;

namespace detail {
namespace pipeline {

/// The image-px inlier threshold for one detection (see threshold_heatmap_px).
template <typename Scalar>
Scalar threshold_px(const PipelineOptions<Scalar>& options, const CropTransform<Scalar>& crop) {
  if (!(options.threshold_heatmap_px > 0)) return options.pose.pnp.threshold_px;
  const Eigen::Matrix<Scalar, 2, 1> stride = options.codec.scale();  // crop px per heatmap px
  const Scalar crop_per_image = (crop.scale_x() + crop.scale_y()) / Scalar(2);
  return options.threshold_heatmap_px * (stride.x() + stride.y()) / Scalar(2) / crop_per_image;
}

/// The checks before decoding (so that a wrong call costs no decode), and stage 1.
template <typename Scalar, typename T, typename D3, typename Camera>
Status decode(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop, const Camera& camera,
              const Eigen::MatrixBase<D3>& keypoints_3d, const PipelineOptions<Scalar>& options,
              PipelineWorkspace<Scalar>& ws, PipelineResult<Scalar>& result) {
  if (Status s = validate_view(heatmaps, "estimate_pose: heatmaps"); !s) return s;
  if (Status s = options.validate(); !s) return s;
  if (Status s = camera.validate(); !s) return Status(s.error().code, "estimate_pose: " + s.error().message);
  if (Status s = pipeline::check_keypoints_3d("estimate_pose", keypoints_3d, heatmaps.extent(0), "heatmaps",
                                              options.pose.min_keypoints);
      !s)
    return s;
  if (Status s = decode_image_keypoints(options.codec, heatmaps, crop, options.min_keypoint_score,
                                        options.border_variance_scale, ws.decoded, ws.keypoints);
      !s)
    return s;
  result.keypoints.assign(ws.decoded.begin(), ws.decoded.end());
  result.threshold_px = pipeline::threshold_px(options, crop);
  if (!(std::isfinite(static_cast<double>(result.threshold_px)) && result.threshold_px > 0))
    return Status(ErrorCode::InvalidArgument, "estimate_pose: the RANSAC threshold must be finite and > 0");
  return Status::ok();
}

/// The pose stage's options for one detection: options.pose with the threshold in image px.
template <typename Scalar>
KeypointPoseOptions<Scalar> pose_options(const PipelineOptions<Scalar>& options, Scalar threshold_px) {
  KeypointPoseOptions<Scalar> pose = options.pose;
  pose.pnp.threshold_px = threshold_px;
  return pose;
}

}  // namespace pipeline
}  // namespace detail

/// RGB: the pose of one detection from its [K, H, W] heatmaps (T = float, Float16 or
/// BFloat16; any strides), the crop the network saw, the image camera and the K 3D keypoints.
/// `workspace` keeps buffers between calls; use one per thread.
template <typename Scalar, typename T, template <typename> class CameraT, typename D3>
PipelineResult<Scalar> estimate_pose(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop,
                                     const CameraT<Scalar>& camera, const Eigen::MatrixBase<D3>& keypoints_3d,
                                     const PipelineOptions<Scalar>& options, PipelineWorkspace<Scalar>& workspace) {
  const auto t0 = std::chrono::steady_clock::now();
  PipelineResult<Scalar> result;
  result.status = detail::pipeline::decode(heatmaps, crop, camera, keypoints_3d, options, workspace, result);
  if (!result.status) return result;
  const double decode_us = detail::pipeline::elapsed_us(t0);
  const KeypointPoseOptions<Scalar> pose_options = detail::pipeline::pose_options(options, result.threshold_px);
  // The decoded keypoints are finite with positive-definite information (to_image_keypoints)
  // and the options and 3D keypoints are checked: the stage runs without its input checks.
  detail::pipeline::run(workspace.keypoints, camera, keypoints_3d, pose_options, workspace.pose, result);
  result.timings.decode_us = decode_us;
  result.timings.total_us = detail::pipeline::elapsed_us(t0);
  return result;
}

template <typename Scalar, typename T, template <typename> class CameraT, typename D3>
PipelineResult<Scalar> estimate_pose(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop,
                                     const CameraT<Scalar>& camera, const Eigen::MatrixBase<D3>& keypoints_3d,
                                     const PipelineOptions<Scalar>& options = {}) {
  PipelineWorkspace<Scalar> workspace;
  return estimate_pose(heatmaps, crop, camera, keypoints_3d, options, workspace);
}

/// Batch: [N, K, H, W] heatmaps of N detections of the same object, one crop each. Always
/// one result per detection; a crop count other than N fails every one (InvalidArgument).
template <typename Scalar, typename T, template <typename> class CameraT, typename D3>
std::vector<PipelineResult<Scalar>> estimate_pose(const TensorView<T, 4>& heatmaps,
                                                  const std::vector<CropTransform<Scalar>>& crops,
                                                  const CameraT<Scalar>& camera,
                                                  const Eigen::MatrixBase<D3>& keypoints_3d,
                                                  const PipelineOptions<Scalar>& options = {}) {
  std::vector<PipelineResult<Scalar>> results;
  if (Status s = validate_view(heatmaps, "estimate_pose: heatmaps"); !s) {
    results.resize(crops.size());
    for (auto& r : results) r.status = s;
    return results;
  }
  if (static_cast<TensorIndex>(crops.size()) != heatmaps.extent(0)) {
    // One result per detection, every one failed: the caller's indexing stays valid.
    const Status s(ErrorCode::InvalidArgument, "estimate_pose: " + std::to_string(heatmaps.extent(0)) +
                                                   " detections but " + std::to_string(crops.size()) +
                                                   " crops (one crop per detection is needed)");
    results.resize(static_cast<std::size_t>(heatmaps.extent(0)));
    for (auto& r : results) r.status = s;
    return results;
  }
  PipelineWorkspace<Scalar> workspace;
  results.reserve(crops.size());
  for (TensorIndex n = 0; n < heatmaps.extent(0); ++n)
    results.push_back(
        estimate_pose(heatmaps[n], crops[static_cast<std::size_t>(n)], camera, keypoints_3d, options, workspace));
  return results;
}

/// Compiled mode: see HEATPOSE_INSTANTIATE_PIPELINE; the camera overloads, per camera model.
#define HEATPOSE_INSTANTIATE_PIPELINE_CAMERA(EXTERN, S, C)                                                       \
  EXTERN template PipelineResult<S> estimate_pose(const TensorView<const float, 3>&, const CropTransform<S>&,    \
                                                  const C<S>&,                                                   \
                                                  const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, \
                                                  const PipelineOptions<S>&, PipelineWorkspace<S>&);             \
  EXTERN template PipelineResult<S> estimate_pose(                                                               \
      const TensorView<const float, 3>&, const CropTransform<S>&, const C<S>&,                                   \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const PipelineOptions<S>&);                 \
  EXTERN template std::vector<PipelineResult<S>> estimate_pose(                                                  \
      const TensorView<const float, 4>&, const std::vector<CropTransform<S>>&, const C<S>&,                      \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const PipelineOptions<S>&);                 \
  EXTERN template KeypointPoseResult<S> pose_from_keypoints(                                                     \
      const ImageKeypoints<S>&, const C<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&,      \
      const KeypointPoseOptions<S>&, KeypointPoseWorkspace<S>&);                                                 \
  EXTERN template KeypointPoseResult<S> pose_from_keypoints(                                                     \
      const ImageKeypoints<S>&, const C<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&,      \
      const KeypointPoseOptions<S>&);
/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_PIPELINE(EXTERN, S) \
  HEATPOSE_FOR_EACH_CAMERA(HEATPOSE_INSTANTIATE_PIPELINE_CAMERA, EXTERN, S)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_PIPELINE(extern, float)
HEATPOSE_INSTANTIATE_PIPELINE(extern, double)
#endif

}  // namespace heatpose
