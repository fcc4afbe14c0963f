// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file pipeline/gate.hpp
/// `gate_pose`: the pose-validity gate, on any pose and its keypoints. A success of
/// estimate_pose or pose_from_keypoints has passed it; call it on a pose from elsewhere to
/// ask the same question: is this pose supported by the data?
///
/// With K 3D keypoints (object frame), U of them usable (passed to the solver) and I of them
/// reprojection inliers of the pose, the gate accepts when
///  - I >= min_inliers and I / U >= min_inlier_fraction;
///  - the inliers' spread over the object (RMS distance from their centroid, object frame)
///    is at least min_spread_fraction of the spread of all K keypoints;
///  - the keypoints' centroid is in front of the camera and projects inside the image grown
///    by view_margin of its size on every side;
///  - the pose explains the inlier keypoints better than the object's MIRROR image does
///    (its 3D keypoints reflected, refined from the pose's depth-reversed twin): maps read
///    transposed ((W, H) as (H, W)) or flipped show the mirror of the object, which a
///    rigid pose explains only up to perspective (the depth-reversal ambiguity of weak
///    perspective), so it is rejected when the mirror's weighted cost is significantly lower
///    (competitor_f; measured: the mirror's cost 11-63x the pose's on true detections,
///    0.06-0.33x on transposed maps; benchmarks/README.md, "Convention mismatches");
///  - the pose explains the inlier keypoints about as well as the pose seen through a
///    uniformly rescaled image does (7 parameters: the pose and a scale s about the keypoints'
///    centroid): a crop made from the wrong box (corners read as width and height), a crop or
///    padding other than the network's, or intrinsics of another resolution scale the
///    keypoint pattern, which a pose absorbs only up to perspective (depth trades for scale).
///    Rejected when the rescaled fit's cost is significantly lower (competitor_f) and s is
///    off by more than max_scale_error (measured on the demo: cost ratio 0.81-0.99 at s in
///    0.88-1.18 on true crops, 0.10-0.66 at s 1.5-3.8 on corner boxes);
///  - when a covariance is given: the rotation's standard deviation about every camera axis is
///    within max_rotation_std_deg (default 30 deg) and the depth's, relative to the object's
///    depth, within max_relative_depth_std (default 0.25); with the caller's absolute limit,
///    every translation axis within max_translation_std. The defaults reject only poses the
///    keypoints do not determine: maps of a barely trained network decoded to keypoints that a
///    pose 3-10x too far explains within the threshold, with rotation std 60-380 deg and depth
///    std 1.3-6x the depth, passed every other check (examples/python/train_loop.py after 300
///    steps: 56-63 of 64 accepted, median ADD 2-8 m), while true poses from noisy target maps
///    stay within 12 deg and 9% with 8 keypoints, 5 deg and 4% with 50 (32x32 maps, noise 0.05,
///    200 training crops of the demo drill).
/// A network that failed, a false detection or a crop that does not hold the object gives
/// peaks that no pose explains together, so only a few keypoints agree: the fraction is
/// what separates them; a crop far from where the maps were made shifts a pattern that only
/// a grazing, out-of-view pose explains: the view check rejects those (calibration:
/// benchmarks/README.md, "Pose-validity gate").
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/camera_list.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/pipeline/detail/gate_checks.hpp"
#include "heatpose/pipeline/keypoints.hpp"
#include "heatpose/refine/covariance.hpp"
#include "heatpose/robust/ransac.hpp"

namespace heatpose {

/// Why the pose-validity gate rejected a pose.
enum class GateFailure {
  None,            ///< accepted
  FewInliers,      ///< fewer reprojection inliers than PoseGateOptions::min_inliers
  InlierFraction,  ///< inliers are too small a fraction of the usable keypoints
  Clustered,       ///< the inliers cover too little of the object (e.g. 4 keypoints in a corner)
  BehindCamera,    ///< the object's centre is not in front of the camera
  OutOfView,       ///< the object's centre projects far outside the image
  Mirrored,        ///< the object's mirror image explains the keypoints better (transposed or flipped maps)
  ScaleMismatch,   ///< a rescaled image explains the keypoints far better (wrong box, crop or camera)
  Uncertain,       ///< a standard deviation of the pose is above the caller's limit
};

inline constexpr const char* to_string(GateFailure f) noexcept {
  switch (f) {
    case GateFailure::None: return "accepted";
    case GateFailure::FewInliers: return "too few inliers";
    case GateFailure::InlierFraction: return "too small an inlier fraction";
    case GateFailure::Clustered: return "the inliers cover too little of the object";
    case GateFailure::BehindCamera: return "the object is not in front of the camera";
    case GateFailure::OutOfView: return "the object projects far outside the image";
    case GateFailure::Mirrored:
      return "the object's mirror image explains the keypoints better (transposed or flipped heatmaps?)";
    case GateFailure::ScaleMismatch:
      return "the keypoints fit a rescaled image far better (a box given as corners, a crop or padding other than the "
             "network's, or intrinsics of another resolution?)";
    case GateFailure::Uncertain: return "the pose is more uncertain than allowed";
  }
  return "unknown";
}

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
  /// Largest accepted standard deviation of the rotation about any camera axis, degrees
  /// (0: no limit); of the depth along the camera z axis relative to the object centre's
  /// depth (0: no limit); of the translation along any camera axis, model units (0: no
  /// limit). Need the pose's covariance. The first two are scale-free sanity limits on by
  /// default (see the file comment); the third is the caller's accuracy requirement.
  Scalar max_rotation_std_deg = Scalar(30);
  Scalar max_relative_depth_std = Scalar(0.25);
  Scalar max_translation_std = 0;
  /// The two competing explanations (see the file comment): the pose is rejected when one
  /// lowers the weighted cost C by more than `competitor_f` residual variances,
  ///     (C_pose - C_other) > competitor_f * C_other / (2 m - p)   (m inliers, p parameters),
  /// an F test with one degree of freedom: competitor_f is the threshold for many keypoints
  /// (10: a tail of ~1.6e-3 for Gaussian noise), raised for few to the F(1, 2m - p) quantile of
  /// the same tail, so that a few noisy keypoints do not reject a true pose by chance; C_pose
  /// is the pose refitted to its inliers in 2D (an RGB-D pose is not the 2D optimum). The
  /// rescaled image also needs its
  /// scale off by more than max_scale_error. Each check costs a short refinement (~5 us at
  /// 20 keypoints).
  bool check_mirror = true;
  bool check_scale = true;
  Scalar competitor_f = Scalar(10);
  Scalar max_scale_error = Scalar(1.33);

  /// InvalidArgument naming the field (prefixed by `who` and "gate.").
  Status validate(const char* who) const {
    const auto name = [who] { return std::string(who) + ": gate."; };
    const auto finite = [](Scalar v) { return std::isfinite(static_cast<double>(v)); };
    if (min_inliers < 4) return Status(ErrorCode::InvalidArgument, name() + "min_inliers must be >= 4");
    if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1))
      return Status(ErrorCode::InvalidArgument, name() + "min_inlier_fraction must be in [0, 1]");
    if (!(min_spread_fraction >= 0 && min_spread_fraction <= 1))
      return Status(ErrorCode::InvalidArgument, name() + "min_spread_fraction must be in [0, 1]");
    if (!finite(view_margin))
      return Status(ErrorCode::InvalidArgument, name() + "view_margin must be finite (negative: no view check)");
    if (image_width < 0 || image_height < 0)
      return Status(ErrorCode::InvalidArgument,
                    name() + "image_width and image_height must be >= 0 (0: from the camera)");
    if (!(finite(max_rotation_std_deg) && max_rotation_std_deg >= 0))
      return Status(ErrorCode::InvalidArgument, name() + "max_rotation_std_deg must be finite and >= 0 (0: no limit)");
    if (!(finite(competitor_f) && competitor_f >= 1))
      return Status(ErrorCode::InvalidArgument, name() + "competitor_f must be finite and >= 1");
    if (!(finite(max_scale_error) && max_scale_error >= 1))
      return Status(ErrorCode::InvalidArgument, name() + "max_scale_error must be finite and >= 1");
    if (!(finite(max_relative_depth_std) && max_relative_depth_std >= 0))
      return Status(ErrorCode::InvalidArgument,
                    name() + "max_relative_depth_std must be finite and >= 0 (0: no limit)");
    if (!(finite(max_translation_std) && max_translation_std >= 0))
      return Status(ErrorCode::InvalidArgument, name() + "max_translation_std must be finite and >= 0 (0: no limit)");
    return Status::ok();
  }
};
using PoseGateOptionsF = PoseGateOptions<float>;
using PoseGateOptionsD = PoseGateOptions<double>;

/// The gate's verdict on one pose.
template <typename Scalar>
struct GateReport {
  GateFailure rejection = GateFailure::None;
  /// inlier fraction x min(1, spread ratio), in [0, 1]
  Scalar quality = 0;
  Scalar inlier_fraction = 0;  ///< I / U
  Scalar spread_ratio = 0;     ///< inlier spread / spread of all K keypoints
  /// The mirror hypothesis's cost over the pose's (> 1: the pose explains the keypoints
  /// better); 0 when not evaluated (no keypoints given, the check off, too few inliers).
  Scalar mirror_ratio = 0;
  /// The rescaled fit's cost over the pose's (<= 1) and its scale; 0 when not evaluated.
  Scalar scale_ratio = 0;
  Scalar image_scale = 0;
  explicit operator bool() const { return rejection == GateFailure::None; }
  /// "pose rejected by the validity gate: <why> (<numbers>)", prefixed by `who`.
  std::string message(const char* who, int num_inliers, int num_used) const;
};

template <typename Scalar>
auto GateReport<Scalar>::message(const char* who, int num_inliers, int num_used) const -> std::string {
  return std::string(who) + ": pose rejected by the validity gate: " + to_string(rejection) + " (" +
         std::to_string(num_inliers) + " inliers of " + std::to_string(num_used) + " usable keypoints, fraction " +
         std::to_string(static_cast<double>(inlier_fraction)) + ", spread ratio " +
         std::to_string(static_cast<double>(spread_ratio)) +
         (mirror_ratio > 0 ? ", mirror cost ratio " + std::to_string(static_cast<double>(mirror_ratio))
                           : std::string()) +
         (image_scale > 0 ? ", rescaled fit " + std::to_string(static_cast<double>(scale_ratio)) + " at scale " +
                                std::to_string(static_cast<double>(image_scale))
                          : std::string()) +
         ")";
}

namespace detail {
namespace gate {

/// RMS distance of the keypoints (object frame) from their centroid `c`: of the inliers
/// only, or of all K.
template <typename D3>
double spread(const Eigen::MatrixBase<D3>& keypoints_3d, const InlierMask& inliers, bool inliers_only, double (&c)[3]) {
  double n = 0;
  c[0] = c[1] = c[2] = 0;
  for (Eigen::Index k = 0; k < keypoints_3d.cols(); ++k) {
    if (inliers_only && !inliers[k]) continue;
    for (int r = 0; r < 3; ++r) c[r] += static_cast<double>(keypoints_3d(r, k));
    n += 1;
  }
  if (n == 0) return 0.0;
  for (double& v : c) v /= n;
  double s = 0;
  for (Eigen::Index k = 0; k < keypoints_3d.cols(); ++k) {
    if (inliers_only && !inliers[k]) continue;
    for (int r = 0; r < 3; ++r) {
      const double d = static_cast<double>(keypoints_3d(r, k)) - c[r];
      s += d * d;
    }
  }
  return std::sqrt(s / n);
}

/// Whether the object centre `centre_cam` (camera frame, z > 0) projects, through the lens,
/// within the image grown by view_margin on each side.
template <typename Scalar, template <typename> class CameraT>
bool centre_in_view(const CameraT<Scalar>& lens_camera, const double (&centre_cam)[3],
                    const PoseGateOptions<Scalar>& options) {
  const PinholeCamera<Scalar>& camera = lens_camera.pinhole();
  const double z = centre_cam[2];
  const double width = options.image_width > 0 ? options.image_width : 2.0 * static_cast<double>(camera.cx);
  const double height = options.image_height > 0 ? options.image_height : 2.0 * static_cast<double>(camera.cy);
  double u = 0, v = 0;
  if constexpr (CameraT<Scalar>::is_distorted) {  // where the lens puts the centre
    const Eigen::Matrix<Scalar, 2, 1> uv = lens_camera.project_normalized(
        Eigen::Matrix<Scalar, 2, 1>(static_cast<Scalar>(centre_cam[0] / z), static_cast<Scalar>(centre_cam[1] / z)));
    u = static_cast<double>(uv.x());
    v = static_cast<double>(uv.y());
  } else {
    u = static_cast<double>(camera.fx) * centre_cam[0] / z + static_cast<double>(camera.cx);
    v = static_cast<double>(camera.fy) * centre_cam[1] / z + static_cast<double>(camera.cy);
  }
  const double m = static_cast<double>(options.view_margin);
  bool in_view = true;
  if (width > 0) in_view = in_view && u >= -m * width && u <= (1 + m) * width;
  if (height > 0) in_view = in_view && v >= -m * height && v <= (1 + m) * height;
  return in_view;
}

/// Whether the covariance is within the uncertainty limits (depth relative to `z`).
template <typename Scalar>
bool certain(const PoseCovariance<Scalar>& covariance, const PoseGateOptions<Scalar>& options, double z) {
  const PoseStdDev<Scalar> sd = pose_std_dev(covariance);
  bool ok = true;
  if (options.max_rotation_std_deg > 0) ok = ok && sd.rotation_deg.maxCoeff() <= options.max_rotation_std_deg;
  if (options.max_translation_std > 0) ok = ok && sd.translation.maxCoeff() <= options.max_translation_std;
  if (options.max_relative_depth_std > 0)
    ok = ok && z > 0 &&
         static_cast<double>(sd.translation.z()) <= static_cast<double>(options.max_relative_depth_std) * z;
  return ok;
}

/// The mirror and rescaled-image hypotheses on the inliers (>= 6 needed): fills the report's
/// ratios and returns Mirrored / ScaleMismatch / None.
template <typename Scalar, typename D3, template <typename> class CameraT>
GateFailure competitor_check(const Pose<Scalar>& cam_T_obj, const Eigen::MatrixBase<D3>& keypoints_3d,
                             const InlierMask& inliers, const CameraT<Scalar>& lens_camera,
                             const PoseGateOptions<Scalar>& options, const ImageKeypoints<Scalar>& keypoints,
                             GateReport<Scalar>& report) {
  Inliers in;
  pack_inliers(keypoints, keypoints_3d, inliers, in);
  if constexpr (CameraT<Scalar>::is_distorted) inliers_to_ideal(lens_camera, in);
  if (in.size() < 6) return GateFailure::None;
  const PinholeCamera<Scalar>& camera = lens_camera.pinhole();
  const PinholeCamera<double> cam{static_cast<double>(camera.fx), static_cast<double>(camera.fy),
                                  static_cast<double>(camera.cx), static_cast<double>(camera.cy)};
  const Competitors c =
      competitors(cam_T_obj.template cast<double>(), in, cam, options.check_mirror, options.check_scale,
                  static_cast<double>(options.competitor_f), static_cast<double>(options.max_scale_error));
  report.mirror_ratio = static_cast<Scalar>(c.mirror_ratio);
  report.scale_ratio = static_cast<Scalar>(c.scale_ratio);
  report.image_scale = static_cast<Scalar>(c.scale);
  if (c.mirrored) return GateFailure::Mirrored;
  if (c.rescaled) return GateFailure::ScaleMismatch;
  return GateFailure::None;
}

}  // namespace gate
}  // namespace detail

/// The gate on `cam_T_obj` (object -> camera) and its keypoints: 3xK `keypoints_3d` (object
/// frame), `inliers` (K flags: reprojection inlier of the pose), `num_used` (U, the keypoints
/// the pose was solved from), the image's camera, and optionally the pose's covariance
/// (pose_covariance's parameterisation) for the uncertainty limits, and optionally the K
/// image keypoints (validated) for the mirror check. Preconditions (checked by the callers
/// that take user input): options valid, inliers.size() == K == keypoints->size().
template <typename Scalar, typename D3, template <typename> class CameraT>
GateReport<Scalar> gate_pose(const Pose<Scalar>& cam_T_obj, const Eigen::MatrixBase<D3>& keypoints_3d,
                             const InlierMask& inliers, int num_used, const CameraT<Scalar>& lens_camera,
                             const PoseGateOptions<Scalar>& options,
                             typename detail::NonDeduced<const PoseCovariance<Scalar>*>::type covariance = nullptr,
                             typename detail::NonDeduced<const ImageKeypoints<Scalar>*>::type keypoints = nullptr) {
  const Eigen::Index k_count = keypoints_3d.cols();
  HEATPOSE_ASSERT(inliers.size() == k_count, "gate_pose: one inlier flag per keypoint");
  int num_inliers = 0;
  for (Eigen::Index k = 0; k < k_count; ++k) num_inliers += inliers[k] ? 1 : 0;
  double all_c[3], in_c[3];
  const double all_spread = detail::gate::spread(keypoints_3d, inliers, false, all_c);
  const double in_spread = detail::gate::spread(keypoints_3d, inliers, true, in_c);
  const double spread_ratio = all_spread > 0 ? in_spread / all_spread : 0.0;
  const double fraction = num_used > 0 ? static_cast<double>(num_inliers) / num_used : 0.0;
  GateReport<Scalar> report;
  report.quality = static_cast<Scalar>(fraction * std::min(1.0, spread_ratio));
  report.inlier_fraction = static_cast<Scalar>(fraction);
  report.spread_ratio = static_cast<Scalar>(spread_ratio);
  double centre_cam[3];
  for (int row = 0; row < 3; ++row) {
    centre_cam[row] = static_cast<double>(cam_T_obj.t(row));
    for (int r = 0; r < 3; ++r) centre_cam[row] += static_cast<double>(cam_T_obj.R(row, r)) * all_c[r];
  }
  const double z = centre_cam[2];
  const bool in_view =
      !(options.view_margin >= 0 && z > 0) || detail::gate::centre_in_view(lens_camera, centre_cam, options);
  GateFailure why = GateFailure::None;
  if (num_inliers < options.min_inliers)
    why = GateFailure::FewInliers;
  else if (fraction < static_cast<double>(options.min_inlier_fraction))
    why = GateFailure::InlierFraction;
  else if (spread_ratio < static_cast<double>(options.min_spread_fraction))
    why = GateFailure::Clustered;
  else if (!(z > 0))
    why = GateFailure::BehindCamera;
  else if (!in_view)
    why = GateFailure::OutOfView;
  if (why == GateFailure::None && keypoints && (options.check_mirror || options.check_scale)) {
    HEATPOSE_ASSERT(keypoints->size() == k_count, "gate_pose: one image keypoint per 3D keypoint");
    why = detail::gate::competitor_check(cam_T_obj, keypoints_3d, inliers, lens_camera, options, *keypoints, report);
  }
  if (why == GateFailure::None && covariance && !detail::gate::certain(*covariance, options, z))
    why = GateFailure::Uncertain;
  report.rejection = why;
  return report;
}

/// Compiled mode: see HEATPOSE_INSTANTIATE_GATE; the camera overloads, per camera model.
#define HEATPOSE_INSTANTIATE_GATE_CAMERA(EXTERN, S, C)                                                       \
  EXTERN template GateReport<S> gate_pose(                                                                   \
      const Pose<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const InlierMask&, int, \
      const C<S>&, const PoseGateOptions<S>&, const PoseCovariance<S>*, const ImageKeypoints<S>*);
/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_GATE(EXTERN, S)                                       \
  EXTERN template std::string GateReport<S>::message(const char*, int, int) const; \
  HEATPOSE_FOR_EACH_CAMERA(HEATPOSE_INSTANTIATE_GATE_CAMERA, EXTERN, S)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_GATE(extern, float)
HEATPOSE_INSTANTIATE_GATE(extern, double)
#endif

}  // namespace heatpose
