// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file pipeline/detail/rgbd.hpp
/// The RGB-D stages behind pipeline/estimate_pose_rgbd.hpp: depth sampling, lifting, the
/// choice between the RGB pose and a 3D-3D RANSAC pose, and the joint refinement.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/half.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/core/tensor_view.hpp"
#include "heatpose/pipeline/pose_from_keypoints.hpp"
#include "heatpose/refine/refine_pose.hpp"
#include "heatpose/robust/rigid_ransac.hpp"

namespace heatpose {
namespace detail {
namespace rgbd {

/// What the RGB-D stages read of the options, flattened.
template <typename Scalar>
struct Params {
  Scalar depth_scale = 1;
  int window = 1;
  Scalar depth_weight = 1;  ///< 1 / depth_sigma^2
  Scalar threshold_3d = 15;
  bool use_scores = true;
  bool use_covariance = true;
};

/// Per selected keypoint, the measured camera-frame point and its depth weight (0 = no
/// measurement); `lifted_*` hold the m lifted keypoints packed for the 3D-3D RANSAC; the
/// joint refinement's per-point terms.
template <typename Scalar>
struct Buffers {
  std::vector<Eigen::Matrix<Scalar, 3, 1>> measured;
  std::vector<Scalar> depth_weights;
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> lifted_src, lifted_dst;
  std::vector<Scalar> lifted_scores;
  Eigen::Index lifted = 0;
  std::vector<float> samples;
  std::vector<Scalar> joint_weights, joint_depth_weights;
  std::vector<bool> joint_in_2d;
};

/// A depth element as float: float, double, 16-bit floats, or integer depth (e.g. a
/// Kinect/RealSense uint16 map in millimetres).
template <typename D>
float depth_value(D value) {
  if constexpr (std::is_integral<D>::value) {
    return static_cast<float>(value);
  } else {
    return load_as_float(value);
  }
}

/// Median of the valid (> 0, finite) depth values within `radius` of pixel (u, v), or 0.
template <typename D>
float depth_median(const TensorView<D, 2>& depth, long u, long v, int radius, std::vector<float>& samples) {
  samples.clear();
  for (long dv = -radius; dv <= radius; ++dv)
    for (long du = -radius; du <= radius; ++du) {
      const long uu = u + du, vv = v + dv;
      if (uu < 0 || vv < 0 || uu >= depth.extent(1) || vv >= depth.extent(0)) continue;
      const float z = rgbd::depth_value(depth(vv, uu));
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
float depth_at(const TensorView<D, 2>& depth, const Eigen::Matrix<Scalar, 2, 1>& uv, int radius,
               std::vector<float>& samples) {
  const double u = static_cast<double>(uv.x()), v = static_cast<double>(uv.y());
  const double margin = static_cast<double>(radius) + 1.0;
  if (!(u > -margin && v > -margin && u < static_cast<double>(depth.extent(1)) + margin &&
        v < static_cast<double>(depth.extent(0)) + margin))
    return 0.f;
  return rgbd::depth_median(depth, std::lround(u), std::lround(v), radius, samples);
}

/// Squared reprojection error of selected keypoint i at camera-frame point p (z > 0), image
/// px^2: through its lens Jacobian when the keypoints are ideal px of a distorted camera.
template <typename Scalar>
Scalar error_sq(const KeypointPoseWorkspace<Scalar>& sel, Eigen::Index i, const PinholeCamera<Scalar>& camera,
                const Eigen::Matrix<Scalar, 3, 1>& p) {
  const Eigen::Matrix<Scalar, 2, 1> r = camera.project(p) - sel.image_points.col(i);
  if (sel.distortion.empty()) return r.squaredNorm();
  const Eigen::Matrix2d& b = sel.distortion[static_cast<std::size_t>(i)];
  const double r0 = static_cast<double>(r.x()), r1 = static_cast<double>(r.y());
  const double e0 = b(0, 0) * r0 + b(0, 1) * r1, e1 = b(1, 0) * r0 + b(1, 1) * r1;
  return static_cast<Scalar>(e0 * e0 + e1 * e1);
}

/// Stage 1: lift each selected keypoint with the median depth around its pixel.
/// (A distorted camera: the depth is read at the keypoint's image px, the point lifted
/// along its undistorted ray.)
template <typename Scalar, typename D>
void lift(const KeypointPoseWorkspace<Scalar>& sel, const TensorView<D, 2>& depth, const PinholeCamera<Scalar>& camera,
          const Params<Scalar>& params, Buffers<Scalar>& out) {
  const Eigen::Index n = sel.points.cols();
  out.measured.assign(static_cast<std::size_t>(n), Eigen::Matrix<Scalar, 3, 1>(0, 0, 0));
  out.depth_weights.assign(static_cast<std::size_t>(n), Scalar(0));
  out.lifted_src.resize(3, n);
  out.lifted_dst.resize(3, n);
  out.lifted_scores.clear();
  out.lifted = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Matrix<Scalar, 2, 1> uv = sel.image_points.col(i);
    const float z =
        rgbd::depth_at(depth, sel.distortion.empty() ? uv : Eigen::Matrix<Scalar, 2, 1>(sel.raw_image_points.col(i)),
                       params.window, out.samples);
    if (!(z > 0)) continue;
    const Eigen::Matrix<Scalar, 3, 1> p = camera.unproject(uv, static_cast<Scalar>(z) * params.depth_scale);
    out.measured[static_cast<std::size_t>(i)] = p;
    out.depth_weights[static_cast<std::size_t>(i)] = params.depth_weight;
    out.lifted_src.col(out.lifted) = sel.points.col(i);
    out.lifted_dst.col(out.lifted) = p;
    out.lifted_scores.push_back(sel.weights[static_cast<std::size_t>(i)]);
    ++out.lifted;
  }
}

/// Robust (MSAC-like) joint cost of a pose, each term in units of its own threshold so an
/// outlier costs 1 in either: sum_i min(1, ||pi(R X_i + t) - u_i||^2 / T_px^2)
///                          + sum_{i lifted} min(1, ||R X_i + t - P_i||^2 / T_3d^2).
template <typename Scalar>
double joint_cost(const Pose<Scalar>& pose, const PinholeCamera<Scalar>& camera,
                  const KeypointPoseWorkspace<Scalar>& sel, const Buffers<Scalar>& buf, Scalar threshold_px,
                  Scalar threshold_3d) {
  double cost = 0;
  for (Eigen::Index i = 0; i < sel.points.cols(); ++i) {
    const Eigen::Matrix<Scalar, 3, 1> p = pose.R * sel.points.col(i) + pose.t;
    double r2 = 1.0;
    if (p.z() > 0)
      r2 = std::min(1.0, static_cast<double>(rgbd::error_sq(sel, i, camera, p) / (threshold_px * threshold_px)));
    cost += r2;
    if (buf.depth_weights[static_cast<std::size_t>(i)] > 0)
      cost += std::min(1.0, static_cast<double>((p - buf.measured[static_cast<std::size_t>(i)]).squaredNorm() /
                                                (threshold_3d * threshold_3d)));
  }
  return cost;
}

/// Stage 2: the RGB pose (when `have_rgb`) against the 3D-3D RANSAC pose (if 4 or more
/// keypoints were lifted), by the joint robust cost; false when there is neither.
template <typename Scalar>
bool choose(bool have_rgb, const Pose<Scalar>& rgb_pose, const KeypointPoseWorkspace<Scalar>& sel,
            const Buffers<Scalar>& buf, const PinholeCamera<Scalar>& camera, const Params<Scalar>& params,
            const RigidRansacOptions<Scalar>& rigid, Scalar threshold_px, Pose<Scalar>& cam_T_obj) {
  bool have = have_rgb;
  cam_T_obj = rgb_pose;
  double best_cost = have ? rgbd::joint_cost(cam_T_obj, camera, sel, buf, threshold_px, params.threshold_3d)
                          : std::numeric_limits<double>::infinity();
  if (buf.lifted < 4) return have;
  const auto r = solve_rigid_ransac(buf.lifted_src.leftCols(buf.lifted), buf.lifted_dst.leftCols(buf.lifted), rigid,
                                    params.use_scores ? buf.lifted_scores.data() : nullptr);
  if (!r) return have;
  const double cost = rgbd::joint_cost(r.pose, camera, sel, buf, threshold_px, params.threshold_3d);
  if (cost < best_cost) {
    cam_T_obj = r.pose;
    have = true;
  }
  return have;
}

/// Which selected keypoints a pose explains: reprojection error below threshold_px (2D) and
/// distance to the measured point below threshold_3d (3D); the joint refinement's weights
/// follow (a weight 0 switches a term off). Returns the 2D inlier count.
template <typename Scalar>
int classify(const Pose<Scalar>& cam_T_obj, const KeypointPoseWorkspace<Scalar>& sel,
             const PinholeCamera<Scalar>& camera, const Params<Scalar>& params, Scalar threshold_px,
             Buffers<Scalar>& buf) {
  const Eigen::Index n = sel.points.cols();
  buf.joint_weights.assign(static_cast<std::size_t>(n), Scalar(0));
  buf.joint_depth_weights.assign(static_cast<std::size_t>(n), Scalar(0));
  buf.joint_in_2d.assign(static_cast<std::size_t>(n), false);
  const Scalar t2 = threshold_px * threshold_px;
  const Scalar t3 = params.threshold_3d * params.threshold_3d;
  int count = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const Eigen::Matrix<Scalar, 3, 1> p = cam_T_obj.R * sel.points.col(i) + cam_T_obj.t;
    const bool in2d = p.z() > 0 && rgbd::error_sq(sel, i, camera, p) < t2;
    const bool in3d = buf.depth_weights[s] > 0 && (p - buf.measured[s]).squaredNorm() < t3;
    buf.joint_in_2d[s] = in2d;
    buf.joint_weights[s] = in2d ? (params.use_scores ? sel.weights[s] : Scalar(1)) : Scalar(0);
    buf.joint_depth_weights[s] = in3d ? buf.depth_weights[s] : Scalar(0);
    count += in2d ? 1 : 0;
  }
  return count;
}

/// Depth enters as a range constraint: each lifted point is re-measured along the ray of the
/// keypoint's projection under the current pose (projective association, as in projective
/// ICP), so its lateral part repeats no 2D information and the depth residual is the range
/// error.
template <typename Scalar, typename D, typename Camera>
void reassociate(const Pose<Scalar>& cam_T_obj, const KeypointPoseWorkspace<Scalar>& sel, const TensorView<D, 2>& depth,
                 const Camera& camera, const Params<Scalar>& params, Buffers<Scalar>& buf) {
  for (Eigen::Index i = 0; i < sel.points.cols(); ++i) {
    const auto s = static_cast<std::size_t>(i);
    if (!(buf.depth_weights[s] > 0)) continue;  // never had depth
    const Eigen::Matrix<Scalar, 3, 1> p = cam_T_obj.R * sel.points.col(i) + cam_T_obj.t;
    if (!(p.z() > 0)) continue;
    const Eigen::Matrix<Scalar, 2, 1> uv = camera.project(p);
    const float z = rgbd::depth_at(depth, uv, params.window, buf.samples);
    if (!(z > 0)) continue;
    if constexpr (Camera::is_distorted)
      buf.measured[s] = p * (static_cast<Scalar>(z) * params.depth_scale / p.z());
    else
      buf.measured[s] = camera.unproject(uv, static_cast<Scalar>(z) * params.depth_scale);
  }
}

/// Stage 3: two rounds of associate, classify, refine on reprojection and range together;
/// then the final classification (buf.joint_* describe the returned pose).
template <typename Scalar, typename D, typename Camera>
Pose<Scalar> joint_refinement(Pose<Scalar> cam_T_obj, const KeypointPoseWorkspace<Scalar>& sel,
                              const TensorView<D, 2>& depth, const Camera& lens_camera, const Params<Scalar>& params,
                              const RefineOptions<Scalar>& refine, bool have_information, Scalar threshold_px,
                              Buffers<Scalar>& buf) {
  const PinholeCamera<Scalar>& camera = lens_camera.pinhole();
  PointTerms<Scalar> terms;
  if (params.use_covariance && have_information) terms.information = sel.information.data();
  terms.depth_points = buf.measured.data();
  for (int round = 0; round < 2; ++round) {
    rgbd::reassociate(cam_T_obj, sel, depth, lens_camera, params, buf);
    rgbd::classify(cam_T_obj, sel, camera, params, threshold_px, buf);
    terms.weights = buf.joint_weights.data();
    terms.depth_weights = buf.joint_depth_weights.data();
    const auto refined = refine::pose_solve(sel.points, sel.image_points, camera, cam_T_obj, refine, terms,
                                            sel.distortion.empty() ? nullptr : sel.distortion.data());
    if (refined) cam_T_obj = refined->pose;
  }
  rgbd::classify(cam_T_obj, sel, camera, params, threshold_px, buf);
  return cam_T_obj;
}

}  // namespace rgbd
}  // namespace detail
}  // namespace heatpose
