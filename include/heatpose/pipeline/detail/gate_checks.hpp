// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file pipeline/detail/gate_checks.hpp
/// The gate's two competing hypotheses (pipeline/gate.hpp): the object's mirror image, and
/// the pose seen through a wrongly scaled image. Each refits the inlier keypoints under the
/// competitor and returns its weighted reprojection cost over the pose's own.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/detail/so3.hpp"
#include "heatpose/pipeline/keypoints.hpp"
#include "heatpose/refine/refine_pose.hpp"
#include "heatpose/robust/ransac.hpp"

namespace heatpose {
namespace detail {

/// The inlier keypoints packed for a refit: object points, pixels, weights (scores) and
/// information matrices (empty = identity).
template <typename Scalar>
struct GateInliers {
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> object;
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> pixels;
  std::vector<Scalar> weights;
  std::vector<Eigen::Matrix<Scalar, 2, 2>> information;
  PointTerms<Scalar> terms() const {
    PointTerms<Scalar> t;
    t.weights = weights.data();
    if (!information.empty()) t.information = information.data();
    return t;
  }
};

template <typename Scalar, typename D3>
Eigen::Index gate_pack_inliers(const ImageKeypoints<Scalar>& keypoints, const Eigen::MatrixBase<D3>& keypoints_3d,
                               const InlierMask& inliers, GateInliers<Scalar>& out) {
  Eigen::Index m = 0;
  for (Eigen::Index k = 0; k < inliers.size(); ++k) m += inliers[k] ? 1 : 0;
  out.object.resize(3, m);
  out.pixels.resize(2, m);
  out.weights.resize(static_cast<std::size_t>(m));
  out.information.resize(keypoints.information.empty() ? 0 : static_cast<std::size_t>(m));
  for (Eigen::Index k = 0, i = 0; k < inliers.size(); ++k) {
    if (!inliers[k]) continue;
    for (int r = 0; r < 3; ++r) out.object(r, i) = static_cast<Scalar>(keypoints_3d(r, k));
    out.pixels.col(i) = keypoints.xy.col(k);
    out.weights[static_cast<std::size_t>(i)] = keypoints.score(k);
    if (!out.information.empty())
      out.information[static_cast<std::size_t>(i)] = keypoints.information[static_cast<std::size_t>(k)];
    ++i;
  }
  return m;
}

/// Mirror: the 3D keypoints reflected (z -> -z, object frame), refined (a few LM iterations)
/// from the pose's depth-reversed twin R_m = D R S, t_m = D (t - c) + c (D, S: z reflections
/// in the camera and object frames, c the inliers' camera-frame centroid), which projects like
/// the pose under weak perspective. Returns the mirror's cost, or infinity if it fails.
template <typename Scalar>
double gate_mirror_cost(const Pose<Scalar>& cam_T_obj, const PinholeCamera<Scalar>& camera,
                        const GateInliers<Scalar>& in) {
  const Eigen::Index m = in.object.cols();
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> mirror = in.object;
  Eigen::Matrix<Scalar, 3, 1> centre = Eigen::Matrix<Scalar, 3, 1>::Zero();
  for (Eigen::Index i = 0; i < m; ++i) {
    mirror(2, i) = -mirror(2, i);
    centre += cam_T_obj.R * in.object.col(i) + cam_T_obj.t;
  }
  centre /= static_cast<Scalar>(m);
  Pose<Scalar> twin = cam_T_obj;
  twin.R.row(2) = -twin.R.row(2);  // D R
  twin.R.col(2) = -twin.R.col(2);  // (D R) S
  twin.t = Eigen::Matrix<Scalar, 3, 1>(cam_T_obj.t.x(), cam_T_obj.t.y(), Scalar(2) * centre.z() - cam_T_obj.t.z());
  RefineOptions<Scalar> fit;
  fit.max_iterations = 10;
  const auto other = refine_pose(mirror, in.pixels, camera, twin, fit, in.terms());
  return other ? static_cast<double>(other->final_cost) : std::numeric_limits<double>::infinity();
}

/// Scale: the keypoints explained by the pose seen through an image scaled by s about the
/// inliers' pixel centroid c, u ~ c + s (pi(R X + t) - c): seven parameters (the pose, log s),
/// Levenberg-Marquardt from the pose and s = 1. A crop made from a wrong box (corners read as
/// width and height), a wrong padding or crop size, or intrinsics of another resolution scale
/// the keypoint pattern, which a pose explains only up to perspective (depth trades for scale
/// under weak perspective).
/// The scale starts at `scale` and, with `free_scale` false, stays there: at 1, the pose's
/// own best fit to these inliers (the RGB-D pose, or a pose refined on more points, is not
/// quite the 2D optimum), the null hypothesis the rescaled fit is tested against. Returns
/// the cost at the optimum; `pose_out` and `scale` receive it.
template <typename Scalar>
double gate_scale_fit(const Pose<Scalar>& cam_T_obj, const PinholeCamera<Scalar>& camera,
                      const GateInliers<Scalar>& in, bool free_scale, Pose<Scalar>& pose_out, Scalar& scale) {
  const Eigen::Index m = in.object.cols();
  const double fx = static_cast<double>(camera.fx), fy = static_cast<double>(camera.fy);
  const double cx = static_cast<double>(camera.cx), cy = static_cast<double>(camera.cy);
  double c[2] = {0, 0};
  for (Eigen::Index i = 0; i < m; ++i)
    for (int r = 0; r < 2; ++r) c[r] += static_cast<double>(in.pixels(r, i)) / static_cast<double>(m);
  Pose<double> pose = cam_T_obj.template cast<double>();
  double log_s = std::log(static_cast<double>(scale));
  // One evaluation: cost, and (when h) the 7x7 normal equations; steps rotate about the
  // camera-frame centroid q of the points (as refine/detail/lm.hpp does).
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < m; ++i) q += pose.R * in.object.col(i).template cast<double>() + pose.t;
  q /= static_cast<double>(m);
  auto evaluate = [&](const Pose<double>& p, double ls, Eigen::Matrix<double, 7, 7>* h,
                      Eigen::Matrix<double, 7, 1>* g) {
    const double s = std::exp(ls);
    double cost = 0;
    if (h) h->setZero(), g->setZero();
    for (Eigen::Index i = 0; i < m; ++i) {
      const Eigen::Vector3d x = p.R * in.object.col(i).template cast<double>() + p.t;
      if (!(x.z() > 0)) return std::numeric_limits<double>::infinity();
      const double iz = 1.0 / x.z();
      const double proj[2] = {fx * x.x() * iz + cx, fy * x.y() * iz + cy};
      double r[2];
      for (int a = 0; a < 2; ++a) r[a] = c[a] + s * (proj[a] - c[a]) - static_cast<double>(in.pixels(a, i));
      double l[2][2] = {{1, 0}, {0, 1}};
      if (!in.information.empty()) {
        const auto& info = in.information[static_cast<std::size_t>(i)];
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b) l[a][b] = static_cast<double>(info(a, b));
      }
      const double w = static_cast<double>(in.weights[static_cast<std::size_t>(i)]);
      const double lr[2] = {l[0][0] * r[0] + l[0][1] * r[1], l[1][0] * r[0] + l[1][1] * r[1]};
      cost += 0.5 * w * (r[0] * lr[0] + r[1] * lr[1]);
      if (!h) continue;
      const double qi[3] = {x.x() - q.x(), x.y() - q.y(), x.z() - q.z()};
      const double dp[3][6] = {{0, qi[2], -qi[1], 1, 0, 0}, {-qi[2], 0, qi[0], 0, 1, 0}, {qi[1], -qi[0], 0, 0, 0, 1}};
      const double du[2][3] = {{fx * iz, 0, -fx * x.x() * iz * iz}, {0, fy * iz, -fy * x.y() * iz * iz}};
      double j[2][7];
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 6; ++b) j[a][b] = s * (du[a][0] * dp[0][b] + du[a][1] * dp[1][b] + du[a][2] * dp[2][b]);
        j[a][6] = s * (proj[a] - c[a]);
      }
      for (int a = 0; a < 7; ++a) {
        const double lj[2] = {l[0][0] * j[0][a] + l[0][1] * j[1][a], l[1][0] * j[0][a] + l[1][1] * j[1][a]};
        (*g)(a) += w * (lj[0] * r[0] + lj[1] * r[1]);
        for (int b = 0; b < 7; ++b) (*h)(a, b) += w * (lj[0] * j[0][b] + lj[1] * j[1][b]);
      }
    }
    return cost;
  };
  Eigen::Matrix<double, 7, 7> h;
  Eigen::Matrix<double, 7, 1> g;
  double cost = evaluate(pose, log_s, &h, &g);
  double lambda = 1e-4;
  for (int iteration = 0; iteration < 20 && std::isfinite(cost); ++iteration) {
    if (!free_scale) {
      for (int d = 0; d < 7; ++d) h(6, d) = h(d, 6) = 0;
      h(6, 6) = 1, g(6) = 0;
    }
    Eigen::Matrix<double, 7, 7> a = h;
    for (int d = 0; d < 7; ++d) a(d, d) += lambda * (h(d, d) + 1e-12);
    Eigen::Matrix<double, 7, 1> step = -g;
    if (!linalg_cholesky(a)) {
      lambda *= 10;
      continue;
    }
    linalg_cholesky_solve(a, step);
    const Eigen::Vector3d w(step(0), step(1), step(2));
    const Eigen::Matrix3d rot = so3_exp(w, 1e-8);
    Pose<double> trial(rot * pose.R, rot * (pose.t - q) + q + Eigen::Vector3d(step(3), step(4), step(5)));
    const double trial_log_s = log_s + step(6);
    const double trial_cost = evaluate(trial, trial_log_s, nullptr, nullptr);
    if (trial_cost < cost) {
      const bool small = cost - trial_cost < 1e-8 * cost;
      pose = trial, log_s = trial_log_s;
      q = Eigen::Vector3d::Zero();
      for (Eigen::Index i = 0; i < m; ++i) q += pose.R * in.object.col(i).template cast<double>() + pose.t;
      q /= static_cast<double>(m);
      cost = evaluate(pose, log_s, &h, &g);
      lambda = std::max(lambda / 10, 1e-12);
      if (small) break;
    } else {
      lambda *= 10;
      if (lambda > 1e8) break;
    }
  }
  scale = static_cast<Scalar>(std::exp(log_s));
  pose_out = pose.template cast<Scalar>();
  return cost;
}

/// The upper tail of F(1, dof) at the tail probability of z^2 = f under F(1, infinity): the
/// square of Student's t quantile by its Cornish-Fisher expansion in z (Abramowitz & Stegun
/// 26.7.5; a slight overestimate for small dof, so never more rejections than the tail says).
inline double gate_f_threshold(double f, double dof) {
  const double z = std::sqrt(f), z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  const double t = z + (z3 + z) / (4 * dof) + (5 * z5 + 16 * z3 + 3 * z) / (96 * dof * dof) +
                   (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * dof * dof * dof);
  return t * t;
}

}  // namespace detail
}  // namespace heatpose
