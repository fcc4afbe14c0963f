// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file pipeline/estimate_pose.hpp
/// `estimate_pose`: a network's keypoint heatmaps -> the object's pose, in one call, the way
/// the HeatNet method uses them (crop -> K heatmaps -> 2D keypoints -> PnP + RANSAC):
///
///   1. decode the [K, H, W] heatmaps (DARK by default) to sub-pixel keypoints with a score
///      (peak value) and a 2x2 covariance, in crop px;
///   2. map them to image px through the detection's CropTransform (covariance too);
///   3. drop invalid keypoints and those scoring below `min_score` (optionally, as the
///      authors did, those rounding to an already used pixel); keypoints whose peak is on
///      the heatmap border are kept with an inflated covariance (`border_variance_scale`);
///   4. RANSAC PnP (P3P hypotheses, MSAC, local optimisation) with PROSAC ordering by score,
///      and a final Levenberg-Marquardt refinement on the inliers weighted by the scores and
///      the inverse covariances (information matrices).
///
/// The RGB-D form also lifts each keypoint with the depth map (median over a small window),
/// runs 3D-3D RANSAC (Umeyama) on the lifted points, keeps the better of that pose and the
/// RGB pose under a joint robust cost, and refines reprojection and depth residuals jointly.
///
/// Frames: `keypoints_3d` are 3xK in the object frame (model units, e.g. mm), keypoint k is
/// heatmap k; the pose maps object to camera (p_cam = R p_obj + t); `camera` is the full
/// image's intrinsics. Data-dependent failures (too few valid keypoints, no consensus) are
/// reported in `status`; the pose is then the identity and must not be used.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/crop.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/core/tensor_view.hpp"
#include "heatpose/heatmap/codec.hpp"
#include "heatpose/heatmap/decode.hpp"
#include "heatpose/heatmap/scheme.hpp"
#include "heatpose/refine/refine_pose.hpp"
#include "heatpose/robust/pnp_ransac.hpp"
#include "heatpose/robust/rigid_ransac.hpp"

namespace heatpose {

/// Why the pose-validity gate rejected a pose (PipelineResult::rejection).
enum class GateFailure {
  None,           ///< accepted
  FewInliers,     ///< fewer reprojection inliers than PoseGateOptions::min_inliers
  InlierFraction, ///< inliers are too small a fraction of the usable keypoints
  Clustered,      ///< the inliers cover too little of the object (e.g. 4 keypoints in a corner)
  BehindCamera,   ///< the object's centre is not in front of the camera
  OutOfView,      ///< the object's centre projects far outside the image
};

inline constexpr const char* to_string(GateFailure f) noexcept {
  switch (f) {
    case GateFailure::None: return "accepted";
    case GateFailure::FewInliers: return "too few inliers";
    case GateFailure::InlierFraction: return "too small an inlier fraction";
    case GateFailure::Clustered: return "the inliers cover too little of the object";
    case GateFailure::BehindCamera: return "the object is not in front of the camera";
    case GateFailure::OutOfView: return "the object projects far outside the image";
  }
  return "unknown";
}

/// When estimate_pose may report success: the pose must be supported by the data, not by
/// the minimal sample plus one. With K usable keypoints (those passed to PnP) and I of them
/// reprojection inliers: I >= min_inliers, I / K >= min_inlier_fraction, and the inliers'
/// spread over the object (RMS distance from their centroid, object frame) at least
/// min_spread_fraction of the spread of all K 3D keypoints; the object's keypoint centroid in
/// front of the camera and projecting inside the image grown by `view_margin` of its size on
/// every side. A network that failed, a false detection or a crop that does not hold the
/// object gives peaks that no pose explains together, so only a few keypoints agree: the
/// fraction is what separates them; a crop far from where the maps were made shifts a
/// pattern that only a grazing, out-of-view pose explains: the view check rejects those
/// (calibration: benchmarks/README.md, "Pose-validity gate").
template <typename Scalar>
struct PoseGateOptions {
  int min_inliers = 6;
  Scalar min_inlier_fraction = Scalar(0.4);
  Scalar min_spread_fraction = Scalar(0.3);
  /// The image is image_width x image_height px, or [0, 2 cx] x [0, 2 cy] when they are 0
  /// (a principal point at the image centre). Negative view_margin: no view check.
  Scalar view_margin = Scalar(0.25);
  int image_width = 0;
  int image_height = 0;

  Status validate(const char* who) const {
    const std::string name = std::string(who) + ": gate.";
    if (min_inliers < 4) return Status(ErrorCode::InvalidArgument, name + "min_inliers must be >= 4");
    if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1))
      return Status(ErrorCode::InvalidArgument, name + "min_inlier_fraction must be in [0, 1]");
    if (!(min_spread_fraction >= 0 && min_spread_fraction <= 1))
      return Status(ErrorCode::InvalidArgument, name + "min_spread_fraction must be in [0, 1]");
    if (!std::isfinite(static_cast<double>(view_margin)))
      return Status(ErrorCode::InvalidArgument, name + "view_margin must be finite (negative: no view check)");
    if (image_width < 0 || image_height < 0)
      return Status(ErrorCode::InvalidArgument, name + "image_width and image_height must be >= 0 (0: from the camera)");
    return Status::ok();
  }
};
using PoseGateOptionsF = PoseGateOptions<float>;
using PoseGateOptionsD = PoseGateOptions<double>;

template <typename Scalar>
struct PipelineOptions {
  /// The network's heatmap convention: `heatmap.codec` must match its training targets;
  /// `heatmap.decoding` is the refinement (default DARK) and the map checks.
  HeatmapScheme<Scalar> heatmap;
  /// Keypoints whose peak value is below this are dropped before PnP.
  Scalar min_score = Scalar(0.1);
  /// Drop a keypoint whose image position rounds to the pixel of a better-scored one (the
  /// authors' preprocessing before cv2.solvePnPRansac). Off by default: distinct keypoints
  /// may legitimately project close together.
  bool drop_duplicate_pixels = false;
  /// Use the peak values for PROSAC ordering and as refinement weights.
  bool use_scores = true;
  /// Use the decoded covariances (their inverses, the information matrices) in refinement.
  bool use_covariance = true;
  /// Keypoints decoded from a peak on the heatmap's outermost row or column (`on_border`)
  /// are kept, with their covariance times this (>= 1): their stencil sits one pixel
  /// inward and the true peak may lie off the map, so they count less, not nothing.
  Scalar border_variance_scale = Scalar(4);
  /// Robust PnP: engine options (`pnp.ransac`), the final refinement (`pnp.refine`), the
  /// minimal solver and the fallback threshold (`pnp.threshold_px`, see threshold_heatmap_px).
  PnpRansacOptions<Scalar> pnp;
  /// > 0: the RANSAC inlier threshold is set per detection to this many HEATMAP px, mapped
  /// to image px through the codec stride and the crop scale (a network's keypoint error is
  /// about constant in heatmap px, so a fixed image-px threshold is too tight for near,
  /// large objects and too loose for far, small ones). 0: use pnp.threshold_px as is.
  /// 2 heatmap px (8 crop px at 256/64) keeps ~95% of keypoints with 0.8 hm px noise.
  Scalar threshold_heatmap_px = Scalar(2);
  /// Fewer usable keypoints than this is a failure (PnP needs >= 4).
  int min_keypoints = 6;
  /// The pose-validity gate every success passes (RGB and RGB-D).
  PoseGateOptions<Scalar> gate;

  // --- RGB-D only ---
  Scalar depth_scale = Scalar(1);          ///< depth-map units -> model units
  int depth_window = 1;                    ///< median over (2r+1)^2 valid pixels around the keypoint
  Scalar depth_inlier_threshold = Scalar(15);  ///< 3D-3D RANSAC threshold, model units
  Scalar depth_sigma = Scalar(3);          ///< std of a range measurement, model units (joint weight 1/s^2)
  RefineOptions<Scalar> joint_refine = [] {
    RefineOptions<Scalar> r;
    r.loss = LossType::Huber;
    r.loss_scale = Scalar(2);
    r.depth_loss = LossType::Huber;
    r.depth_loss_scale = Scalar(2);
    return r;
  }();

  /// The paper's configuration, reproduced with heatpose's solver: argmax decoding,
  /// unweighted RANSAC as the authors called cv2.solvePnPRansac (reprojection error 4 px,
  /// 100 iterations, confidence 0.99, 5-point EPnP hypotheses, refinement on the inliers,
  /// no local optimisation, no scores or covariances), after dropping keypoints that round
  /// to the same pixel.
  static PipelineOptions paper() {
    PipelineOptions o;
    o.heatmap.decoding.refinement = Refinement::Argmax;
    o.min_score = 0;
    o.drop_duplicate_pixels = true;
    o.use_scores = false;
    o.use_covariance = false;
    o.threshold_heatmap_px = 0;
    o.pnp.threshold_px = Scalar(4);
    o.pnp.ransac.max_iterations = 100;
    o.pnp.ransac.min_iterations = 0;
    o.pnp.ransac.confidence = Scalar(0.99);
    o.pnp.solver = MinimalSolver::EPnP;
    o.pnp.epnp_sample_size = 5;
    o.pnp.ransac.local_optimization = false;
    o.pnp.ransac.sampling = Sampling::Uniform;
    o.min_keypoints = 6;
    return o;
  }
};
using PipelineOptionsF = PipelineOptions<float>;
using PipelineOptionsD = PipelineOptions<double>;

/// Wall time of each stage of one call, microseconds.
struct PipelineTimings {
  double decode_us = 0;
  double ransac_us = 0;  ///< RANSAC incl. its final refinement
  double depth_us = 0;   ///< RGB-D: lifting, 3D-3D RANSAC, joint refinement
  double total_us = 0;
};

template <typename Scalar>
struct PipelineResult {
  Pose<Scalar> pose;                                 ///< object -> camera (identity on failure)
  std::vector<DecodedKeypoint<Scalar>> keypoints;    ///< all K decoded keypoints, image px
  InlierMask used;                                   ///< per keypoint: passed to PnP
  InlierMask inliers;                                ///< per keypoint: reprojection inlier of `pose`
  InlierMask depth_inliers;                          ///< RGB-D: per keypoint, 3D inlier of `pose`
  int num_used = 0;
  int num_inliers = 0;
  int iterations = 0;                                ///< RANSAC samples drawn
  Scalar inlier_rms_px = 0;
  Scalar threshold_px = 0;                           ///< the RANSAC inlier threshold used, image px
  /// The gate's view of `pose`, in [0, 1]: inlier fraction x min(1, spread ratio); set
  /// whenever a pose was found, also when the gate rejected it.
  Scalar quality = 0;
  GateFailure rejection = GateFailure::None;         ///< why the gate rejected the pose
  PipelineTimings timings;
  Status status;                                     ///< why it failed, when it did
  explicit operator bool() const { return static_cast<bool>(status); }
  const Error& error() const { return status.error(); }
};
using PipelineResultF = PipelineResult<float>;
using PipelineResultD = PipelineResult<double>;
template <typename Scalar>
using PoseEstimate = PipelineResult<Scalar>;  ///< the name before results all ended in Result

/// Buffers reused across calls (one per thread): with a workspace, a steady-state call
/// allocates only inside the solver.
template <typename Scalar>
struct PipelineWorkspace {
  std::vector<DecodedKeypoint<Scalar>> decoded;
  std::vector<int> selected;
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> points;
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> image_points;
  std::vector<Scalar> weights;
  std::vector<Eigen::Matrix<Scalar, 2, 2>> information;
  std::vector<Eigen::Matrix<Scalar, 3, 1>> depth_points;
  std::vector<Scalar> depth_weights;
  std::vector<float> depth_samples;
  // RGB-D: lifted keypoints for 3D-3D RANSAC and the joint refinement's per-point terms.
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> lifted_src, lifted_dst;
  std::vector<Scalar> lifted_scores;
  std::vector<Scalar> joint_weights, joint_depth_weights;
  std::vector<bool> joint_in_2d;
};
using PipelineWorkspaceF = PipelineWorkspace<float>;
using PipelineWorkspaceD = PipelineWorkspace<double>;

namespace detail {

inline double pipeline_elapsed_us(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - since).count();
}

template <typename Scalar, typename D3>
Status pipeline_check(const PipelineOptions<Scalar>& options, const PinholeCamera<Scalar>& camera,
                      const Eigen::MatrixBase<D3>& keypoints_3d, TensorIndex num_maps) {
  if (Status s = camera.validate(); !s) return s;
  if (Status s = options.heatmap.codec.validate(); !s) return s;
  if (keypoints_3d.rows() != 3)
    return Status(ErrorCode::InvalidArgument, "estimate_pose: keypoints_3d must be 3xK");
  if (keypoints_3d.cols() != num_maps)
    return Status(ErrorCode::InvalidArgument, "estimate_pose: " + std::to_string(num_maps) + " heatmaps but " +
                                                  std::to_string(keypoints_3d.cols()) + " 3D keypoints");
  if (!keypoints_3d.allFinite())
    return Status(ErrorCode::InvalidArgument, "estimate_pose: keypoints_3d has non-finite entries");
  if (options.min_keypoints < 4)
    return Status(ErrorCode::InvalidArgument, "estimate_pose: min_keypoints must be >= 4");
  if (Status s = options.pnp.validate("estimate_pose: pnp"); !s) return s;
  if (Status s = options.gate.validate("estimate_pose"); !s) return s;
  auto finite = [](Scalar v) { return std::isfinite(static_cast<double>(v)); };
  if (!finite(options.min_score))
    return Status(ErrorCode::InvalidArgument, "estimate_pose: min_score must be finite");
  if (!(finite(options.border_variance_scale) && options.border_variance_scale >= 1))
    return Status(ErrorCode::InvalidArgument, "estimate_pose: border_variance_scale must be finite and >= 1");
  if (!(finite(options.threshold_heatmap_px) && options.threshold_heatmap_px >= 0))
    return Status(ErrorCode::InvalidArgument, "estimate_pose: threshold_heatmap_px must be finite and >= 0");
  if (!(finite(options.depth_scale) && options.depth_scale > 0))
    return Status(ErrorCode::InvalidArgument, "estimate_pose: depth_scale must be finite and > 0");
  if (options.depth_window < 0 || options.depth_window > 16)
    return Status(ErrorCode::InvalidArgument, "estimate_pose: depth_window must be in [0, 16] (a (2r+1)^2 window)");
  if (!(finite(options.depth_inlier_threshold) && options.depth_inlier_threshold > 0))
    return Status(ErrorCode::InvalidArgument, "estimate_pose: depth_inlier_threshold must be finite and > 0");
  if (!(finite(options.depth_sigma) && options.depth_sigma > 0))
    return Status(ErrorCode::InvalidArgument, "estimate_pose: depth_sigma must be finite and > 0");
  return Status::ok();
}

/// The pose-validity gate (PoseGateOptions) on a pose the solver accepted: sets quality and
/// rejection, and on rejection the status (NoConsensus, with the numbers) and an identity pose.
template <typename Scalar, typename D3>
void pipeline_apply_gate(const Eigen::MatrixBase<D3>& keypoints_3d, const PinholeCamera<Scalar>& camera,
                         const PoseGateOptions<Scalar>& gate, PipelineResult<Scalar>& result) {
  const Eigen::Index k_count = keypoints_3d.cols();
  // Spread = RMS distance from the centroid, object frame: of the inliers and of all K.
  auto spread = [&](bool inliers_only, double (&c)[3]) {
    double n = 0;
    c[0] = c[1] = c[2] = 0;
    for (Eigen::Index k = 0; k < k_count; ++k) {
      if (inliers_only && !result.inliers[k]) continue;
      for (int r = 0; r < 3; ++r) c[r] += static_cast<double>(keypoints_3d(r, k));
      n += 1;
    }
    if (n == 0) return 0.0;
    for (double& v : c) v /= n;
    double s = 0;
    for (Eigen::Index k = 0; k < k_count; ++k) {
      if (inliers_only && !result.inliers[k]) continue;
      for (int r = 0; r < 3; ++r) {
        const double d = static_cast<double>(keypoints_3d(r, k)) - c[r];
        s += d * d;
      }
    }
    return std::sqrt(s / n);
  };
  double all_c[3], in_c[3];
  const double all_spread = spread(false, all_c), in_spread = spread(true, in_c);
  const double spread_ratio = all_spread > 0 ? in_spread / all_spread : 0.0;
  const double fraction = result.num_used > 0 ? static_cast<double>(result.num_inliers) / result.num_used : 0.0;
  result.quality = static_cast<Scalar>(fraction * std::min(1.0, spread_ratio));
  double centre_cam[3];
  for (int row = 0; row < 3; ++row) {
    centre_cam[row] = static_cast<double>(result.pose.t(row));
    for (int r = 0; r < 3; ++r) centre_cam[row] += static_cast<double>(result.pose.R(row, r)) * all_c[r];
  }
  const double z = centre_cam[2];
  bool in_view = true;
  if (gate.view_margin >= 0 && z > 0) {
    const double width = gate.image_width > 0 ? gate.image_width : 2.0 * static_cast<double>(camera.cx);
    const double height = gate.image_height > 0 ? gate.image_height : 2.0 * static_cast<double>(camera.cy);
    const double u = static_cast<double>(camera.fx) * centre_cam[0] / z + static_cast<double>(camera.cx);
    const double v = static_cast<double>(camera.fy) * centre_cam[1] / z + static_cast<double>(camera.cy);
    const double m = static_cast<double>(gate.view_margin);
    if (width > 0) in_view = in_view && u >= -m * width && u <= (1 + m) * width;
    if (height > 0) in_view = in_view && v >= -m * height && v <= (1 + m) * height;
  }
  GateFailure why = GateFailure::None;
  if (result.num_inliers < gate.min_inliers) why = GateFailure::FewInliers;
  else if (fraction < static_cast<double>(gate.min_inlier_fraction)) why = GateFailure::InlierFraction;
  else if (spread_ratio < static_cast<double>(gate.min_spread_fraction)) why = GateFailure::Clustered;
  else if (!(z > 0)) why = GateFailure::BehindCamera;
  else if (!in_view) why = GateFailure::OutOfView;
  result.rejection = why;
  if (why == GateFailure::None) return;
  result.status = Status(ErrorCode::NoConsensus,
                         std::string("estimate_pose: pose rejected by the validity gate: ") + to_string(why) + " (" +
                             std::to_string(result.num_inliers) + " inliers of " + std::to_string(result.num_used) +
                             " usable keypoints, fraction " + std::to_string(fraction) + ", spread ratio " +
                             std::to_string(spread_ratio) + ")");
  result.pose = Pose<Scalar>();
}

/// The image-px inlier threshold for one detection (see threshold_heatmap_px).
template <typename Scalar>
Scalar pipeline_threshold_px(const PipelineOptions<Scalar>& options, const CropTransform<Scalar>& crop) {
  if (!(options.threshold_heatmap_px > 0)) return options.pnp.threshold_px;
  const Eigen::Matrix<Scalar, 2, 1> stride = options.heatmap.codec.scale();  // crop px per heatmap px
  const Scalar crop_per_image = (crop.scale_x() + crop.scale_y()) / Scalar(2);
  return options.threshold_heatmap_px * (stride.x() + stride.y()) / Scalar(2) / crop_per_image;
}

/// Steps 3-4: select keypoints, RANSAC PnP with scores and information matrices. The
/// decoded keypoints (image px) are in result.keypoints.
template <typename Scalar, typename D3>
void pipeline_solve_rgb(const PinholeCamera<Scalar>& camera, const Eigen::MatrixBase<D3>& keypoints_3d,
                        const PipelineOptions<Scalar>& options, PipelineWorkspace<Scalar>& ws,
                        PipelineResult<Scalar>& result) {
  const auto k_count = static_cast<int>(result.keypoints.size());
  ws.selected.clear();
  for (int k = 0; k < k_count; ++k) {
    const DecodedKeypoint<Scalar>& kp = result.keypoints[static_cast<std::size_t>(k)];
    // The information matrix needs the covariance's determinant, finite and > 0 in Scalar
    // (absurd codec scales can overflow it in float).
    const auto& c = kp.covariance;
    const Scalar det = c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0);
    if (kp.valid && kp.score >= options.min_score && detail::linalg_all_finite(kp.xy) && std::isfinite(det) && det > 0)
      ws.selected.push_back(k);
  }
  if (options.drop_duplicate_pixels) {
    // Best score first, then keep the first keypoint to claim each rounded pixel.
    std::stable_sort(ws.selected.begin(), ws.selected.end(), [&](int a, int b) {
      return result.keypoints[static_cast<std::size_t>(a)].score > result.keypoints[static_cast<std::size_t>(b)].score;
    });
    std::size_t kept = 0;
    for (std::size_t i = 0; i < ws.selected.size(); ++i) {
      const auto& kp = result.keypoints[static_cast<std::size_t>(ws.selected[i])];
      bool duplicate = false;
      for (std::size_t j = 0; j < kept && !duplicate; ++j) {
        const auto& other = result.keypoints[static_cast<std::size_t>(ws.selected[j])];
        duplicate = std::lround(kp.xy.x()) == std::lround(other.xy.x()) && std::lround(kp.xy.y()) == std::lround(other.xy.y());
      }
      if (!duplicate) ws.selected[kept++] = ws.selected[i];
    }
    ws.selected.resize(kept);
    std::sort(ws.selected.begin(), ws.selected.end());
  }
  const auto n = static_cast<Eigen::Index>(ws.selected.size());
  result.num_used = static_cast<int>(n);
  for (const int k : ws.selected) result.used[k] = true;
  ws.points.resize(3, n);
  ws.image_points.resize(2, n);
  ws.weights.resize(static_cast<std::size_t>(n));
  ws.information.resize(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const int k = ws.selected[static_cast<std::size_t>(i)];
    const DecodedKeypoint<Scalar>& kp = result.keypoints[static_cast<std::size_t>(k)];
    for (int r = 0; r < 3; ++r) ws.points(r, i) = static_cast<Scalar>(keypoints_3d(r, k));
    for (int r = 0; r < 2; ++r) ws.image_points(r, i) = kp.xy(r);
    ws.weights[static_cast<std::size_t>(i)] = kp.score;
    // The decoder guarantees a finite positive-definite covariance for valid keypoints.
    const Eigen::Matrix<Scalar, 2, 2>& c = kp.covariance;
    const Scalar det = c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0);
    Eigen::Matrix<Scalar, 2, 2>& info = ws.information[static_cast<std::size_t>(i)];
    info(0, 0) = c(1, 1) / det, info(0, 1) = -c(0, 1) / det, info(1, 0) = -c(1, 0) / det, info(1, 1) = c(0, 0) / det;
    if (kp.on_border) info /= options.border_variance_scale;
  }
  if (n < options.min_keypoints) {
    result.status = Status(ErrorCode::NoConsensus, "estimate_pose: only " + std::to_string(n) + " of " +
                                                       std::to_string(k_count) + " keypoints are valid (need " +
                                                       std::to_string(options.min_keypoints) + ")");
    return;
  }
  PointTerms<Scalar> terms;
  if (options.use_scores) terms.weights = ws.weights.data();
  if (options.use_covariance) terms.information = ws.information.data();
  PnpRansacOptions<Scalar> pnp_options = options.pnp;
  pnp_options.threshold_px = result.threshold_px;
  const auto ransac = solve_pnp_ransac(ws.points, ws.image_points, camera, pnp_options, terms);
  result.iterations = ransac.iterations;
  if (!ransac) {
    result.status = ransac.status;
    return;
  }
  result.pose = ransac.pose;
  result.inlier_rms_px = ransac.inlier_rms_px;
  result.num_inliers = ransac.num_inliers;
  for (Eigen::Index i = 0; i < n; ++i)
    result.inliers[ws.selected[static_cast<std::size_t>(i)]] = ransac.inliers(i);
  result.status = Status::ok();
}

template <typename Scalar, typename T>
void pipeline_start(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop,
                    const PipelineOptions<Scalar>& options, PipelineWorkspace<Scalar>& ws,
                    PipelineResult<Scalar>& result) {
  const auto k_count = static_cast<std::size_t>(heatmaps.extent(0));
  ws.decoded.resize(k_count);
  result.status = options.heatmap.decode_to_image(heatmaps, crop, ws.decoded.data());
  result.keypoints.assign(ws.decoded.begin(), ws.decoded.end());
  result.used = InlierMask::Constant(static_cast<Eigen::Index>(k_count), false);
  result.inliers = InlierMask::Constant(static_cast<Eigen::Index>(k_count), false);
}

}  // namespace detail

/// RGB: the pose of one detection from its [K, H, W] heatmaps (T = float, Float16 or
/// BFloat16; any strides), the crop the network saw, the image camera and the K 3D keypoints.
/// `workspace` keeps buffers between calls; use one per thread.
template <typename Scalar, typename T, typename D3>
PipelineResult<Scalar> estimate_pose(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop,
                                   const PinholeCamera<Scalar>& camera, const Eigen::MatrixBase<D3>& keypoints_3d,
                                   const PipelineOptions<Scalar>& options, PipelineWorkspace<Scalar>& workspace) {
  const auto t0 = std::chrono::steady_clock::now();
  PipelineResult<Scalar> result;
  if (Status s = validate_view(heatmaps, "estimate_pose: heatmaps"); !s) {
    result.status = s;
    return result;
  }
  if (Status s = detail::pipeline_check(options, camera, keypoints_3d, heatmaps.extent(0)); !s) {
    result.status = s;
    return result;
  }
  const auto finite_positive = [](Scalar v) { return std::isfinite(static_cast<double>(v)) && v > 0; };
  if (!finite_positive(crop.scale_x()) || !finite_positive(crop.scale_y()) ||
      !std::isfinite(static_cast<double>(crop.left())) || !std::isfinite(static_cast<double>(crop.top()))) {
    result.status = Status(ErrorCode::InvalidArgument,
                           "estimate_pose: crop must have finite edges and finite scales > 0 (crop px per image px)");
    return result;
  }
  result.threshold_px = detail::pipeline_threshold_px(options, crop);
  if (!(std::isfinite(result.threshold_px) && result.threshold_px > 0)) {
    result.status = Status(ErrorCode::InvalidArgument, "estimate_pose: the RANSAC threshold must be finite and > 0");
    return result;
  }
  detail::pipeline_start(heatmaps, crop, options, workspace, result);
  result.timings.decode_us = detail::pipeline_elapsed_us(t0);
  if (!result.status) return result;
  const auto t1 = std::chrono::steady_clock::now();
  detail::pipeline_solve_rgb(camera, keypoints_3d, options, workspace, result);
  if (result.status) detail::pipeline_apply_gate(keypoints_3d, camera, options.gate, result);
  result.timings.ransac_us = detail::pipeline_elapsed_us(t1);
  result.timings.total_us = detail::pipeline_elapsed_us(t0);
  return result;
}

template <typename Scalar, typename T, typename D3>
PipelineResult<Scalar> estimate_pose(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop,
                                   const PinholeCamera<Scalar>& camera, const Eigen::MatrixBase<D3>& keypoints_3d,
                                   const PipelineOptions<Scalar>& options = {}) {
  PipelineWorkspace<Scalar> workspace;
  return estimate_pose(heatmaps, crop, camera, keypoints_3d, options, workspace);
}

/// Batch: [N, K, H, W] heatmaps of N detections of the same object, one crop each.
/// A crop count other than N is a precondition violation.
template <typename Scalar, typename T, typename D3>
std::vector<PipelineResult<Scalar>> estimate_pose(const TensorView<T, 4>& heatmaps,
                                                const std::vector<CropTransform<Scalar>>& crops,
                                                const PinholeCamera<Scalar>& camera,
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
    results.push_back(estimate_pose(heatmaps[n], crops[static_cast<std::size_t>(n)], camera, keypoints_3d, options,
                                    workspace));
  return results;
}

namespace detail {

/// A depth element as float: float, double, 16-bit floats, or integer depth (e.g. a
/// Kinect/RealSense uint16 map in millimetres).
template <typename D>
float pipeline_depth_value(D value) {
  if constexpr (std::is_integral<D>::value) {
    return static_cast<float>(value);
  } else {
    return load_as_float(value);
  }
}

/// Median of the valid (> 0, finite) depth values within `radius` of pixel (u, v), or 0.
template <typename D>
float pipeline_depth_median(const TensorView<D, 2>& depth, long u, long v, int radius, std::vector<float>& samples) {
  samples.clear();
  for (long dv = -radius; dv <= radius; ++dv)
    for (long du = -radius; du <= radius; ++du) {
      const long uu = u + du, vv = v + dv;
      if (uu < 0 || vv < 0 || uu >= depth.extent(1) || vv >= depth.extent(0)) continue;
      const float z = pipeline_depth_value(depth(vv, uu));
      if (std::isfinite(z) && z > 0) samples.push_back(z);
    }
  if (samples.empty()) return 0.f;
  const auto mid = samples.begin() + static_cast<std::ptrdiff_t>(samples.size() / 2);
  std::nth_element(samples.begin(), mid, samples.end());
  return *mid;
}

/// The depth median around image point uv (0 when uv is not finite or off the map: a
/// keypoint far outside the image must not reach lround's or the window's overflow).
template <typename Scalar, typename D>
float pipeline_depth_at(const TensorView<D, 2>& depth, const Eigen::Matrix<Scalar, 2, 1>& uv, int radius,
                        std::vector<float>& samples) {
  const double u = static_cast<double>(uv.x()), v = static_cast<double>(uv.y());
  const double margin = static_cast<double>(radius) + 1.0;
  if (!(u > -margin && v > -margin && u < static_cast<double>(depth.extent(1)) + margin &&
        v < static_cast<double>(depth.extent(0)) + margin))
    return 0.f;
  return pipeline_depth_median(depth, std::lround(u), std::lround(v), radius, samples);
}

/// Robust (MSAC-like) joint cost of a pose, each term in units of its own threshold so an
/// outlier costs 1 in either: sum_i min(1, ||pi(R X_i + t) - u_i||^2 / T_px^2)
///                          + sum_{i lifted} min(1, ||R X_i + t - P_i||^2 / T_3d^2).
template <typename Scalar>
double pipeline_joint_cost(const Pose<Scalar>& pose, const PinholeCamera<Scalar>& camera,
                           const PipelineWorkspace<Scalar>& ws, Scalar threshold_px, Scalar threshold_3d) {
  double cost = 0;
  for (Eigen::Index i = 0; i < ws.points.cols(); ++i) {
    const Eigen::Matrix<Scalar, 3, 1> p = pose.R * ws.points.col(i) + pose.t;
    double r2 = 1.0;
    if (p.z() > 0) r2 = std::min(1.0, static_cast<double>((camera.project(p) - ws.image_points.col(i)).squaredNorm() /
                                                          (threshold_px * threshold_px)));
    cost += r2;
    if (ws.depth_weights[static_cast<std::size_t>(i)] > 0)
      cost += std::min(1.0, static_cast<double>((p - ws.depth_points[static_cast<std::size_t>(i)]).squaredNorm() /
                                                (threshold_3d * threshold_3d)));
  }
  return cost;
}

}  // namespace detail

namespace detail {

/// The keypoints the RGB stage passed to PnP (PipelineWorkspace::selected, points,
/// image_points, weights, information), seen by the RGB-D stages, which never change them.
template <typename Scalar>
struct SelectedKeypoints {
  const std::vector<int>& keypoint_index;                    ///< n indices into the K keypoints
  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& points;    ///< 3xn, object frame
  const Eigen::Matrix<Scalar, 2, Eigen::Dynamic>& pixels;    ///< 2xn, image px
  const std::vector<Scalar>& scores;                         ///< n peak values
  const std::vector<Eigen::Matrix<Scalar, 2, 2>>& information;  ///< n, image px^-2
  Eigen::Index size() const { return points.cols(); }
};

/// Per selected keypoint, the measured camera-frame point and its depth weight (0 = no
/// measurement); `lifted_*` hold the m lifted keypoints packed for the 3D-3D RANSAC.
template <typename Scalar>
struct LiftedKeypoints {
  std::vector<Eigen::Matrix<Scalar, 3, 1>>& measured;
  std::vector<Scalar>& depth_weights;
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& lifted_src;  ///< 3xm object points
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& lifted_dst;  ///< 3xm measured points
  std::vector<Scalar>& lifted_scores;                    ///< m
  Eigen::Index lifted = 0;
};

/// Stage 1: lift each selected keypoint with the median depth around its pixel.
template <typename Scalar, typename D>
void pipeline_lift_keypoints(const SelectedKeypoints<Scalar>& sel, const TensorView<D, 2>& depth,
                             const PinholeCamera<Scalar>& camera, const PipelineOptions<Scalar>& options,
                             std::vector<float>& depth_samples, LiftedKeypoints<Scalar>& out) {
  const Eigen::Index n = sel.size();
  out.measured.assign(static_cast<std::size_t>(n), Eigen::Matrix<Scalar, 3, 1>(0, 0, 0));
  out.depth_weights.assign(static_cast<std::size_t>(n), Scalar(0));
  out.lifted_src.resize(3, n);
  out.lifted_dst.resize(3, n);
  out.lifted_scores.clear();
  out.lifted = 0;
  const Scalar depth_weight = Scalar(1) / (options.depth_sigma * options.depth_sigma);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Matrix<Scalar, 2, 1> uv = sel.pixels.col(i);
    const float z = pipeline_depth_at(depth, uv, options.depth_window, depth_samples);
    if (!(z > 0)) continue;
    const Eigen::Matrix<Scalar, 3, 1> p = camera.unproject(uv, static_cast<Scalar>(z) * options.depth_scale);
    out.measured[static_cast<std::size_t>(i)] = p;
    out.depth_weights[static_cast<std::size_t>(i)] = depth_weight;
    out.lifted_src.col(out.lifted) = sel.points.col(i);
    out.lifted_dst.col(out.lifted) = p;
    out.lifted_scores.push_back(sel.scores[static_cast<std::size_t>(i)]);
    ++out.lifted;
  }
}

/// Stage 2: the RGB pose (if the RGB stage found one) against the 3D-3D RANSAC pose (if 4 or
/// more keypoints were lifted), by the joint robust cost; false when there is neither.
template <typename Scalar>
bool pipeline_choose_hypothesis(const PipelineResult<Scalar>& rgb, const LiftedKeypoints<Scalar>& lifted,
                                const PinholeCamera<Scalar>& camera, const PipelineOptions<Scalar>& options,
                                const PipelineWorkspace<Scalar>& ws, Pose<Scalar>& cam_T_obj) {
  bool have = static_cast<bool>(rgb.status);
  cam_T_obj = rgb.pose;
  double best_cost = have ? pipeline_joint_cost(cam_T_obj, camera, ws, rgb.threshold_px, options.depth_inlier_threshold)
                          : std::numeric_limits<double>::infinity();
  if (lifted.lifted < 4) return have;
  RigidRansacOptions<Scalar> rigid;
  rigid.threshold = options.depth_inlier_threshold;
  rigid.ransac.seed = options.pnp.ransac.seed;
  rigid.ransac.confidence = options.pnp.ransac.confidence;
  rigid.ransac.max_iterations = std::max(100, options.pnp.ransac.max_iterations);
  const auto r = solve_rigid_ransac(lifted.lifted_src.leftCols(lifted.lifted), lifted.lifted_dst.leftCols(lifted.lifted),
                                    rigid, options.use_scores ? lifted.lifted_scores.data() : nullptr);
  if (!r) return have;
  const double cost = pipeline_joint_cost(r.pose, camera, ws, rgb.threshold_px, options.depth_inlier_threshold);
  if (cost < best_cost) {
    cam_T_obj = r.pose;
    have = true;
  }
  return have;
}

/// Which selected keypoints a pose explains: reprojection error below threshold_px (2D) and
/// distance to the measured point below depth_inlier_threshold (3D); the joint refinement's
/// weights follow (a weight 0 switches a term off). Returns the 2D inlier count.
template <typename Scalar>
int pipeline_classify(const Pose<Scalar>& cam_T_obj, const SelectedKeypoints<Scalar>& sel,
                      const LiftedKeypoints<Scalar>& lifted, const PinholeCamera<Scalar>& camera,
                      const PipelineOptions<Scalar>& options, Scalar threshold_px, std::vector<Scalar>& weights,
                      std::vector<Scalar>& depth_weights, std::vector<bool>& in_2d) {
  const Eigen::Index n = sel.size();
  weights.assign(static_cast<std::size_t>(n), Scalar(0));
  depth_weights.assign(static_cast<std::size_t>(n), Scalar(0));
  in_2d.assign(static_cast<std::size_t>(n), false);
  const Scalar t2 = threshold_px * threshold_px;
  const Scalar t3 = options.depth_inlier_threshold * options.depth_inlier_threshold;
  int count = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const Eigen::Matrix<Scalar, 3, 1> p = cam_T_obj.R * sel.points.col(i) + cam_T_obj.t;
    const bool in2d = p.z() > 0 && (camera.project(p) - sel.pixels.col(i)).squaredNorm() < t2;
    const bool in3d = lifted.depth_weights[s] > 0 && (p - lifted.measured[s]).squaredNorm() < t3;
    in_2d[s] = in2d;
    weights[s] = in2d ? (options.use_scores ? sel.scores[s] : Scalar(1)) : Scalar(0);
    depth_weights[s] = in3d ? lifted.depth_weights[s] : Scalar(0);
    count += in2d ? 1 : 0;
  }
  return count;
}

/// Depth enters as a range constraint: each lifted point is re-measured along the ray of the
/// keypoint's projection under the current pose (projective association, as in projective
/// ICP), so its lateral part repeats no 2D information and the depth residual is the range
/// error.
template <typename Scalar, typename D>
void pipeline_reassociate(const Pose<Scalar>& cam_T_obj, const SelectedKeypoints<Scalar>& sel,
                          const TensorView<D, 2>& depth, const PinholeCamera<Scalar>& camera,
                          const PipelineOptions<Scalar>& options, std::vector<float>& depth_samples,
                          LiftedKeypoints<Scalar>& lifted) {
  for (Eigen::Index i = 0; i < sel.size(); ++i) {
    const auto s = static_cast<std::size_t>(i);
    if (!(lifted.depth_weights[s] > 0)) continue;  // never had depth
    const Eigen::Matrix<Scalar, 3, 1> p = cam_T_obj.R * sel.points.col(i) + cam_T_obj.t;
    if (!(p.z() > 0)) continue;
    const Eigen::Matrix<Scalar, 2, 1> uv = camera.project(p);
    const float z = pipeline_depth_at(depth, uv, options.depth_window, depth_samples);
    if (z > 0) lifted.measured[s] = camera.unproject(uv, static_cast<Scalar>(z) * options.depth_scale);
  }
}

/// Stage 3: two rounds of associate, classify, refine on reprojection and range together.
template <typename Scalar, typename D>
Pose<Scalar> pipeline_joint_refinement(Pose<Scalar> cam_T_obj, const SelectedKeypoints<Scalar>& sel,
                                       const TensorView<D, 2>& depth, const PinholeCamera<Scalar>& camera,
                                       const PipelineOptions<Scalar>& options, Scalar threshold_px,
                                       PipelineWorkspace<Scalar>& ws, LiftedKeypoints<Scalar>& lifted) {
  PointTerms<Scalar> terms;
  if (options.use_covariance) terms.information = sel.information.data();
  terms.depth_points = lifted.measured.data();
  for (int round = 0; round < 2; ++round) {
    pipeline_reassociate(cam_T_obj, sel, depth, camera, options, ws.depth_samples, lifted);
    pipeline_classify(cam_T_obj, sel, lifted, camera, options, threshold_px, ws.joint_weights, ws.joint_depth_weights,
                      ws.joint_in_2d);
    terms.weights = ws.joint_weights.data();
    terms.depth_weights = ws.joint_depth_weights.data();
    const auto refined = refine_pose(sel.points, sel.pixels, camera, cam_T_obj, options.joint_refine, terms);
    if (refined) cam_T_obj = refined->pose;
  }
  return cam_T_obj;
}

/// Stage 4: the flags, counts and inlier RMS of the returned pose.
template <typename Scalar>
void pipeline_rgbd_flags(const Pose<Scalar>& cam_T_obj, const SelectedKeypoints<Scalar>& sel,
                         const LiftedKeypoints<Scalar>& lifted, const PinholeCamera<Scalar>& camera,
                         const PipelineOptions<Scalar>& options, PipelineWorkspace<Scalar>& ws,
                         PipelineResult<Scalar>& result) {
  result.pose = cam_T_obj;
  result.num_inliers = pipeline_classify(cam_T_obj, sel, lifted, camera, options, result.threshold_px, ws.joint_weights,
                                         ws.joint_depth_weights, ws.joint_in_2d);
  result.inliers = InlierMask::Constant(static_cast<Eigen::Index>(result.keypoints.size()), false);
  double sum_sq = 0;
  for (Eigen::Index i = 0; i < sel.size(); ++i) {
    const auto s = static_cast<std::size_t>(i);
    const Eigen::Index k = sel.keypoint_index[s];
    result.inliers[k] = ws.joint_in_2d[s];
    result.depth_inliers[k] = ws.joint_depth_weights[s] > 0;
    if (result.inliers[k]) {
      const Eigen::Matrix<Scalar, 3, 1> p = cam_T_obj.R * sel.points.col(i) + cam_T_obj.t;
      sum_sq += static_cast<double>((camera.project(p) - sel.pixels.col(i)).squaredNorm());
    }
  }
  result.inlier_rms_px = result.num_inliers > 0 ? static_cast<Scalar>(std::sqrt(sum_sq / result.num_inliers)) : Scalar(0);
}

}  // namespace detail

/// RGB-D: as the RGB form, plus a depth map [H, W] registered to the image (elements float,
/// double, Float16, BFloat16 or integer such as a uint16 map in mm; `options.depth_scale`
/// converts to model units; 0 or non-finite = no measurement). Stages: the RGB pipeline;
/// lift the selected keypoints with the depth map; choose between the RGB pose and a 3D-3D
/// RANSAC pose by a joint robust cost; refine on reprojection and range residuals together;
/// flags.
template <typename Scalar, typename T, typename D, typename D3>
PipelineResult<Scalar> estimate_pose(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop,
                                   const PinholeCamera<Scalar>& camera, const Eigen::MatrixBase<D3>& keypoints_3d,
                                   const TensorView<D, 2>& depth, const PipelineOptions<Scalar>& options,
                                   PipelineWorkspace<Scalar>& ws) {
  const auto t0 = std::chrono::steady_clock::now();
  PipelineResult<Scalar> result = estimate_pose(heatmaps, crop, camera, keypoints_3d, options, ws);
  if (!result.status && result.status.error().code != ErrorCode::NoConsensus) return result;  // bad input
  if (Status s = validate_view(depth, "estimate_pose: depth"); !s) {
    result.status = s;
    return result;
  }
  const auto t1 = std::chrono::steady_clock::now();
  result.depth_inliers = InlierMask::Constant(static_cast<Eigen::Index>(result.keypoints.size()), false);
  const detail::SelectedKeypoints<Scalar> sel{ws.selected, ws.points, ws.image_points, ws.weights, ws.information};
  detail::LiftedKeypoints<Scalar> lifted{ws.depth_points, ws.depth_weights, ws.lifted_src, ws.lifted_dst,
                                         ws.lifted_scores};
  const auto n = static_cast<Eigen::Index>(ws.selected.size());
  Pose<Scalar> cam_T_obj;
  bool ok = n >= options.min_keypoints && ws.points.cols() == n;  // the RGB stage selected enough keypoints
  if (ok) {
    detail::pipeline_lift_keypoints(sel, depth, camera, options, ws.depth_samples, lifted);
    ok = detail::pipeline_choose_hypothesis(result, lifted, camera, options, ws, cam_T_obj);
  }
  if (ok) {
    cam_T_obj = detail::pipeline_joint_refinement(cam_T_obj, sel, depth, camera, options, result.threshold_px, ws, lifted);
    detail::pipeline_rgbd_flags(cam_T_obj, sel, lifted, camera, options, ws, result);
    result.status = Status::ok();
    result.rejection = GateFailure::None;
    detail::pipeline_apply_gate(keypoints_3d, camera, options.gate, result);
    result.timings.total_us = detail::pipeline_elapsed_us(t0);
  }
  result.timings.depth_us = detail::pipeline_elapsed_us(t1);  // failures keep the RGB status
  return result;
}

template <typename Scalar, typename T, typename D, typename D3>
PipelineResult<Scalar> estimate_pose(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop,
                                   const PinholeCamera<Scalar>& camera, const Eigen::MatrixBase<D3>& keypoints_3d,
                                   const TensorView<D, 2>& depth, const PipelineOptions<Scalar>& options = {}) {
  PipelineWorkspace<Scalar> workspace;
  return estimate_pose(heatmaps, crop, camera, keypoints_3d, depth, options, workspace);
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_PIPELINE(EXTERN, S) \
  EXTERN template PipelineResult<S> estimate_pose(const TensorView<const float, 3>&, const CropTransform<S>&, const PinholeCamera<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const PipelineOptions<S>&, PipelineWorkspace<S>&); \
  EXTERN template PipelineResult<S> estimate_pose(const TensorView<const float, 3>&, const CropTransform<S>&, const PinholeCamera<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const PipelineOptions<S>&); \
  EXTERN template std::vector<PipelineResult<S>> estimate_pose(const TensorView<const float, 4>&, const std::vector<CropTransform<S>>&, const PinholeCamera<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const PipelineOptions<S>&); \
  EXTERN template PipelineResult<S> estimate_pose(const TensorView<const float, 3>&, const CropTransform<S>&, const PinholeCamera<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const TensorView<const float, 2>&, const PipelineOptions<S>&, PipelineWorkspace<S>&); \
  EXTERN template PipelineResult<S> estimate_pose(const TensorView<const float, 3>&, const CropTransform<S>&, const PinholeCamera<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const TensorView<const float, 2>&, const PipelineOptions<S>&); \
  EXTERN template PipelineResult<S> estimate_pose(const TensorView<const float, 3>&, const CropTransform<S>&, const PinholeCamera<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const TensorView<const std::uint16_t, 2>&, const PipelineOptions<S>&, PipelineWorkspace<S>&); \
  EXTERN template PipelineResult<S> estimate_pose(const TensorView<const float, 3>&, const CropTransform<S>&, const PinholeCamera<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const TensorView<const std::uint16_t, 2>&, const PipelineOptions<S>&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_PIPELINE(extern, float)
HEATPOSE_INSTANTIATE_PIPELINE(extern, double)
#endif

}  // namespace heatpose
