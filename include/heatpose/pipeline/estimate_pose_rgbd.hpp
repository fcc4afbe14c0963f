// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file pipeline/estimate_pose_rgbd.hpp
/// RGB-D: the pose from image keypoints (or heatmaps) and a depth map registered to the
/// image. Stages, after the RGB selection and RANSAC of pose_from_keypoints:
///   1. lift each selected keypoint with the depth map (median over a small window);
///   2. keep the better, by a joint robust cost, of the RGB pose and a 3D-3D RANSAC pose
///      (Umeyama) on the lifted keypoints;
///   3. refine reprojection and range residuals jointly (two rounds of projective
///      association: each lifted point is re-measured along the ray of its projection);
///   4. the covariance with the range terms (refine/covariance.hpp) and the validity gate,
///      run exactly once, on the final pose.
/// The depth map is [H, W] (float, double, Float16, BFloat16 or integer such as a uint16 map
/// in mm); `DepthOptions::depth_scale` converts its values to model units; 0 or non-finite
/// = no measurement. With no usable depth the RGB pose is refined and returned as RGB.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera_list.hpp"
#include "heatpose/core/tensor_view.hpp"
#include "heatpose/pipeline/detail/rgbd.hpp"
#include "heatpose/pipeline/estimate_pose.hpp"
#include "heatpose/pipeline/pose_from_keypoints.hpp"
#include "heatpose/refine/refine_pose.hpp"
#include "heatpose/robust/rigid_ransac.hpp"

namespace heatpose {

template <typename Scalar>
struct DepthOptions {
  Scalar depth_scale = Scalar(1);  ///< depth-map units -> model units
  int depth_window = 1;            ///< median over the (2r+1)^2 valid pixels around the keypoint, r in [0, 16]
  Scalar depth_sigma = Scalar(3);  ///< std of a range measurement, model units (joint weight 1 / sigma^2)
  /// The 3D-3D RANSAC on the lifted keypoints; `rigid.threshold` (model units) is also the
  /// depth inlier threshold of the joint refinement.
  RigidRansacOptions<Scalar> rigid = [] {
    RigidRansacOptions<Scalar> r;
    r.threshold = Scalar(15);
    return r;
  }();
  /// The joint refinement (Huber on both residuals by default).
  RefineOptions<Scalar> joint_refine = [] {
    RefineOptions<Scalar> r;
    r.loss = LossType::Huber;
    r.loss_scale = Scalar(2);
    r.depth_loss = LossType::Huber;
    r.depth_loss_scale = Scalar(2);
    return r;
  }();

  /// InvalidArgument naming the field, prefixed by `who`.
  Status validate(const char* who) const {
    const auto name = [who] { return std::string(who) + ": depth."; };
    const auto finite = [](Scalar v) { return std::isfinite(static_cast<double>(v)); };
    if (!(finite(depth_scale) && depth_scale > 0))
      return Status(ErrorCode::InvalidArgument, name() + "depth_scale must be finite and > 0");
    if (depth_window < 0 || depth_window > 16)
      return Status(ErrorCode::InvalidArgument, name() + "depth_window must be in [0, 16] (a (2r+1)^2 window)");
    if (!(finite(depth_sigma) && depth_sigma > 0))
      return Status(ErrorCode::InvalidArgument, name() + "depth_sigma must be finite and > 0");
    if (Status s = joint_refine.validate(who); !s) return detail::status_in_field(s, who, "depth.joint_refine");
    return detail::status_in_field(rigid.validate(who), who, "depth.rigid");
  }
};
using DepthOptionsF = DepthOptions<float>;
using DepthOptionsD = DepthOptions<double>;

/// Buffers reused across RGB-D calls (one per thread).
template <typename Scalar>
struct RgbdWorkspace {
  PipelineWorkspace<Scalar> rgb;        ///< decoding and the keypoints' selection
  detail::rgbd::Buffers<Scalar> depth;  ///< lifting and the joint refinement
};
using RgbdWorkspaceF = RgbdWorkspace<float>;
using RgbdWorkspaceD = RgbdWorkspace<double>;

namespace detail {
namespace pipeline {

/// The RGB-D stages on checked input (pipeline::check_input or estimate_pose's checks, the depth
/// view and options validated).
template <typename Scalar, typename D, typename D3, typename Camera>
void run_rgbd(const ImageKeypoints<Scalar>& keypoints, const Camera& lens_camera,
              const Eigen::MatrixBase<D3>& keypoints_3d, const TensorView<D, 2>& depth,
              const KeypointPoseOptions<Scalar>& options, const DepthOptions<Scalar>& depth_options,
              RgbdWorkspace<Scalar>& ws, KeypointPoseResult<Scalar>& result) {
  const auto t0 = std::chrono::steady_clock::now();
  KeypointPoseWorkspace<Scalar>& sel = ws.rgb.pose;
  const bool have_information = !keypoints.information.empty();
  const PinholeCamera<Scalar>& camera = lens_camera.pinhole();
  pipeline::select(keypoints, keypoints_3d, options, sel, result);
  pipeline::undistort(lens_camera, sel, result);
  pipeline::ransac(camera, options, have_information, sel, result);
  result.timings.ransac_us = pipeline::elapsed_us(t0);
  const auto t1 = std::chrono::steady_clock::now();
  result.depth_inliers = InlierMask::Constant(keypoints.size(), false);
  if (result.num_used < options.min_keypoints) return;  // the RGB stage's NoConsensus
  rgbd::Params<Scalar> params;
  params.depth_scale = depth_options.depth_scale;
  params.window = depth_options.depth_window;
  params.depth_weight = Scalar(1) / (depth_options.depth_sigma * depth_options.depth_sigma);
  params.threshold_3d = depth_options.rigid.threshold;
  params.use_scores = options.use_scores;
  params.use_covariance = options.use_covariance;
  rgbd::lift(sel, depth, camera, params, ws.depth);
  Pose<Scalar> cam_T_obj;
  if (!rgbd::choose(static_cast<bool>(result.status), result.pose, sel, ws.depth, camera, params, depth_options.rigid,
                    result.threshold_px, cam_T_obj)) {
    result.timings.depth_us = pipeline::elapsed_us(t1);
    return;  // neither RGB nor depth gave a pose: the RGB stage's failure
  }
  cam_T_obj = rgbd::joint_refinement(cam_T_obj, sel, depth, lens_camera, params, depth_options.joint_refine,
                                     have_information, result.threshold_px, ws.depth);
  // Flags, counts and inlier RMS of the returned pose.
  result.pose = cam_T_obj;
  result.num_inliers = 0;
  double sum_sq = 0;
  for (Eigen::Index i = 0; i < sel.points.cols(); ++i) {
    const auto s = static_cast<std::size_t>(i);
    const Eigen::Index k = sel.selected[s];
    result.inliers[k] = ws.depth.joint_in_2d[s];
    result.depth_inliers[k] = ws.depth.joint_depth_weights[s] > 0;
    if (result.inliers[k]) {
      ++result.num_inliers;
      const Eigen::Matrix<Scalar, 3, 1> p = cam_T_obj.R * sel.points.col(i) + cam_T_obj.t;
      sum_sq += static_cast<double>(rgbd::error_sq(sel, i, camera, p));
    }
  }
  result.inlier_rms_px =
      result.num_inliers > 0 ? static_cast<Scalar>(std::sqrt(sum_sq / result.num_inliers)) : Scalar(0);
  result.status = Status::ok();
  pipeline::finish(keypoints, keypoints_3d, lens_camera, options, have_information, sel, ws.depth.measured.data(),
                   ws.depth.joint_depth_weights.data(), result);
  result.timings.depth_us = pipeline::elapsed_us(t1);
  result.timings.total_us = pipeline::elapsed_us(t0);
}

}  // namespace pipeline
}  // namespace detail

/// RGB-D pose from K image keypoints, the K 3D keypoints and the depth map (see the file
/// comment); `options.pnp.threshold_px` is the 2D inlier threshold in image px.
template <typename Scalar, template <typename> class CameraT, typename D, typename D3>
KeypointPoseResult<Scalar> pose_from_keypoints(const ImageKeypoints<Scalar>& keypoints, const CameraT<Scalar>& camera,
                                               const Eigen::MatrixBase<D3>& keypoints_3d, const TensorView<D, 2>& depth,
                                               const KeypointPoseOptions<Scalar>& options,
                                               const DepthOptions<Scalar>& depth_options, RgbdWorkspace<Scalar>& ws) {
  KeypointPoseResult<Scalar> result;
  result.status = detail::pipeline::check_input("pose_from_keypoints", keypoints, camera, keypoints_3d, options);
  if (result.status) result.status = validate_view(depth, "pose_from_keypoints: depth");
  if (result.status) result.status = depth_options.validate("pose_from_keypoints");
  if (result.status)
    detail::pipeline::run_rgbd(keypoints, camera, keypoints_3d, depth, options, depth_options, ws, result);
  return result;
}

/// RGB-D estimate_pose: decode (as the RGB form), then the RGB-D pose_from_keypoints.
template <typename Scalar, typename T, typename D, template <typename> class CameraT, typename D3>
PipelineResult<Scalar> estimate_pose(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop,
                                     const CameraT<Scalar>& camera, const Eigen::MatrixBase<D3>& keypoints_3d,
                                     const TensorView<D, 2>& depth, const PipelineOptions<Scalar>& options,
                                     const DepthOptions<Scalar>& depth_options, RgbdWorkspace<Scalar>& workspace) {
  const auto t0 = std::chrono::steady_clock::now();
  PipelineResult<Scalar> result;
  result.status = detail::pipeline::decode(heatmaps, crop, camera, keypoints_3d, options, workspace.rgb, result);
  if (result.status) result.status = validate_view(depth, "estimate_pose: depth");
  if (result.status) result.status = depth_options.validate("estimate_pose");
  if (!result.status) return result;
  const double decode_us = detail::pipeline::elapsed_us(t0);
  // Decoded keypoints, checked options and 3D keypoints: the stages run without re-checking.
  detail::pipeline::run_rgbd(workspace.rgb.keypoints, camera, keypoints_3d, depth,
                             detail::pipeline::pose_options(options, result.threshold_px), depth_options, workspace,
                             result);
  result.timings.decode_us = decode_us;
  result.timings.total_us = detail::pipeline::elapsed_us(t0);
  return result;
}

template <typename Scalar, typename T, typename D, template <typename> class CameraT, typename D3>
PipelineResult<Scalar> estimate_pose(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop,
                                     const CameraT<Scalar>& camera, const Eigen::MatrixBase<D3>& keypoints_3d,
                                     const TensorView<D, 2>& depth, const PipelineOptions<Scalar>& options = {},
                                     const DepthOptions<Scalar>& depth_options = {}) {
  RgbdWorkspace<Scalar> workspace;
  return estimate_pose(heatmaps, crop, camera, keypoints_3d, depth, options, depth_options, workspace);
}

/// Compiled mode: see HEATPOSE_INSTANTIATE_PIPELINE (float depth maps and uint16 ones in mm, each camera model).
#define HEATPOSE_INSTANTIATE_PIPELINE_RGBD_DEPTH(EXTERN, S, C, D)                                           \
  EXTERN template PipelineResult<S> estimate_pose(                                                          \
      const TensorView<const float, 3>&, const CropTransform<S>&, const C<S>&,                              \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const TensorView<const D, 2>&,         \
      const PipelineOptions<S>&, const DepthOptions<S>&, RgbdWorkspace<S>&);                                \
  EXTERN template PipelineResult<S> estimate_pose(                                                          \
      const TensorView<const float, 3>&, const CropTransform<S>&, const C<S>&,                              \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const TensorView<const D, 2>&,         \
      const PipelineOptions<S>&, const DepthOptions<S>&);                                                   \
  EXTERN template KeypointPoseResult<S> pose_from_keypoints(                                                \
      const ImageKeypoints<S>&, const C<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, \
      const TensorView<const D, 2>&, const KeypointPoseOptions<S>&, const DepthOptions<S>&, RgbdWorkspace<S>&);
#define HEATPOSE_INSTANTIATE_PIPELINE_RGBD_CAMERA(EXTERN, S, C) \
  HEATPOSE_INSTANTIATE_PIPELINE_RGBD_DEPTH(EXTERN, S, C, float) \
  HEATPOSE_INSTANTIATE_PIPELINE_RGBD_DEPTH(EXTERN, S, C, std::uint16_t)
#define HEATPOSE_INSTANTIATE_PIPELINE_RGBD(EXTERN, S) \
  HEATPOSE_FOR_EACH_CAMERA(HEATPOSE_INSTANTIATE_PIPELINE_RGBD_CAMERA, EXTERN, S)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_PIPELINE_RGBD(extern, float)
HEATPOSE_INSTANTIATE_PIPELINE_RGBD(extern, double)
#endif

}  // namespace heatpose
