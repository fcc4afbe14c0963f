// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file pipeline/detail/gate_checks.hpp
/// The gate's two competing hypotheses (pipeline/gate.hpp): the object's mirror image, and
/// the pose seen through a uniformly rescaled image. Both are least-squares fits of the
/// inlier keypoints, cost C = 1/2 sum w r^T Lambda r, with 6 (mirror) or 7 (pose + log s)
/// parameters. A first Gauss-Newton model at the starting point predicts each competitor's
/// cost; only when the prediction comes near a rejection are the fits iterated (so a true
/// detection costs two evaluations of the normal equations, ~2% of estimate_pose).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/core/detail/correspondences.hpp"
#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/detail/so3.hpp"
#include "heatpose/pipeline/keypoints.hpp"
#include "heatpose/robust/ransac.hpp"

namespace heatpose {
namespace detail {
namespace gate {

using Matrix7 = Eigen::Matrix<double, 7, 7>;
using Vector7 = Eigen::Matrix<double, 7, 1>;

/// The inlier keypoints packed for the fits, in double: object points, their mirror image
/// (z -> -z, object frame), pixels, weights (scores), information matrices (identity when
/// none), and the pixels' centroid (the centre of the rescaling).
struct Inliers {
  Eigen::Matrix<double, 3, Eigen::Dynamic> object, mirror;
  Eigen::Matrix<double, 2, Eigen::Dynamic> pixels;
  std::vector<double> weights;
  std::vector<Eigen::Matrix2d> information;
  double centre[2] = {0, 0};
  Eigen::Index size() const { return object.cols(); }
};

/// At most kMaxInliers inliers, evenly spread over the keypoint order (the tests' power
/// grows with m, their cost too; 16 keep both transposed maps and corner boxes past the
/// thresholds on the demo, benchmarks/README.md).
constexpr Eigen::Index kMaxInliers = 16;

template <typename Scalar, typename D3>
void pack_inliers(const ImageKeypoints<Scalar>& keypoints, const Eigen::MatrixBase<D3>& keypoints_3d,
                  const InlierMask& inliers, Inliers& out) {
  Eigen::Index total = 0;
  for (Eigen::Index k = 0; k < inliers.size(); ++k) total += inliers[k] ? 1 : 0;
  const Eigen::Index m = std::min(total, kMaxInliers);
  out.object.resize(3, m);
  out.pixels.resize(2, m);
  out.weights.resize(static_cast<std::size_t>(m));
  out.information.resize(static_cast<std::size_t>(m));
  out.centre[0] = out.centre[1] = 0;
  for (Eigen::Index k = 0, seen = 0, i = 0; k < inliers.size() && i < m; ++k) {
    if (!inliers[k]) continue;
    const Eigen::Index rank = seen++;
    if (rank != i * total / m) continue;  // the i-th of m evenly spaced inliers
    for (int r = 0; r < 3; ++r) out.object(r, i) = static_cast<double>(keypoints_3d(r, k));
    for (int r = 0; r < 2; ++r) out.pixels(r, i) = static_cast<double>(keypoints.xy(r, k));
    out.weights[static_cast<std::size_t>(i)] = static_cast<double>(keypoints.score(k));
    Eigen::Matrix2d& l = out.information[static_cast<std::size_t>(i)];
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        l(a, b) = keypoints.information.empty()
                      ? (a == b ? 1.0 : 0.0)
                      : static_cast<double>(keypoints.information[static_cast<std::size_t>(k)](a, b));
    for (int r = 0; r < 2; ++r) out.centre[r] += out.pixels(r, i) / static_cast<double>(m);
    ++i;
  }
  out.mirror = out.object;
  for (Eigen::Index i = 0; i < m; ++i) out.mirror(2, i) = -out.mirror(2, i);
}

/// A distorted camera's packed inliers in ideal px (core/detail/correspondences.hpp): pixel
/// u -> K undistort(u), information L -> B^T L B, so that the fits below, on the pinhole of
/// the same intrinsics, weigh the image-px error to first order. Inliers the model cannot
/// undistort are dropped.
template <typename Camera>
void inliers_to_ideal(const Camera& camera, Inliers& in) {
  using Scalar = typename Camera::scalar_type;
  Eigen::Index kept = 0;
  in.centre[0] = in.centre[1] = 0;
  Eigen::Matrix<double, 2, 1> col;
  for (Eigen::Index i = 0; i < in.size(); ++i) {
    Eigen::Matrix<Scalar, 2, 1> xn = Eigen::Matrix<Scalar, 2, 1>::Zero();
    Eigen::Matrix2d b = Eigen::Matrix2d::Identity();
    if (!camera.undistort_point(
            Eigen::Matrix<Scalar, 2, 1>(static_cast<Scalar>(in.pixels(0, i)), static_cast<Scalar>(in.pixels(1, i))),
            xn) ||
        !lens::ideal_point(camera, xn, col, 0, b))
      continue;
    const Eigen::Matrix2d& l = in.information[static_cast<std::size_t>(i)];
    Eigen::Matrix2d lb, btlb;  // B^T L B, by elements
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) lb(r, c) = l(r, 0) * b(0, c) + l(r, 1) * b(1, c);
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) btlb(r, c) = b(0, r) * lb(0, c) + b(1, r) * lb(1, c);
    btlb(0, 1) = btlb(1, 0) = 0.5 * (btlb(0, 1) + btlb(1, 0));
    in.object.col(kept) = in.object.col(i);
    in.mirror.col(kept) = in.mirror.col(i);
    in.pixels.col(kept) = col;
    in.weights[static_cast<std::size_t>(kept)] = in.weights[static_cast<std::size_t>(i)];
    in.information[static_cast<std::size_t>(kept)] = btlb;
    ++kept;
  }
  in.object.conservativeResize(3, kept);
  in.mirror.conservativeResize(3, kept);
  in.pixels.conservativeResize(2, kept);
  in.weights.resize(static_cast<std::size_t>(kept));
  in.information.resize(static_cast<std::size_t>(kept));
  for (Eigen::Index i = 0; i < kept; ++i)
    for (int r = 0; r < 2; ++r) in.centre[r] += in.pixels(r, i) / static_cast<double>(kept);
}

/// C at (pose, log s) for `points` (the object or its mirror), and, when h is given, the
/// Gauss-Newton normal equations in (w, dt, log s): steps rotate about the camera-frame
/// centroid q of the points, p' = exp([w]x)(p - q) + q + dt. Infinity when a point is not in
/// front of the camera.
HEATPOSE_COMPILE_ON_USE
double evaluate(const Pose<double>& pose, double log_s, const Eigen::Matrix<double, 3, Eigen::Dynamic>& points,
                const Inliers& in, const PinholeCamera<double>& camera, const Eigen::Vector3d& q, Matrix7* h,
                Vector7* g) {
  const double s = std::exp(log_s);
  double cost = 0;
  double hs[28] = {}, gs[7] = {};  // the upper triangle of H, row by row; g
  double r_[9], t_[3], q_[3];
  for (int a = 0; a < 3; ++a) {
    t_[a] = pose.t(a), q_[a] = q(a);
    for (int b = 0; b < 3; ++b) r_[3 * a + b] = pose.R(a, b);
  }
  const double fx = camera.fx, fy = camera.fy, cx = camera.cx, cy = camera.cy;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const double* xo = points.data() + 3 * i;
    double x[3];
    for (int r = 0; r < 3; ++r) x[r] = r_[3 * r] * xo[0] + r_[3 * r + 1] * xo[1] + r_[3 * r + 2] * xo[2] + t_[r];
    if (!(x[2] > 0)) return std::numeric_limits<double>::infinity();
    const double iz = 1.0 / x[2];
    const double u = x[0] * iz, v = x[1] * iz;
    const double proj[2] = {fx * u + cx, fy * v + cy};
    const double res[2] = {in.centre[0] + s * (proj[0] - in.centre[0]) - in.pixels(0, i),
                           in.centre[1] + s * (proj[1] - in.centre[1]) - in.pixels(1, i)};
    const Eigen::Matrix2d& l = in.information[static_cast<std::size_t>(i)];
    const double w = in.weights[static_cast<std::size_t>(i)];
    const double l00 = w * l(0, 0), l01 = w * 0.5 * (l(0, 1) + l(1, 0)), l11 = w * l(1, 1);
    const double lr0 = l00 * res[0] + l01 * res[1], lr1 = l01 * res[0] + l11 * res[1];
    cost += 0.5 * (res[0] * lr0 + res[1] * lr1);
    if (!h) continue;
    // J = s du/dp [-[x - q]x, I] | s (proj - centre): du/dp = [fx/z, 0, -fx u/z; 0, fy/z, -fy v/z].
    const double qx = x[0] - q_[0], qy = x[1] - q_[1], qz = x[2] - q_[2];
    const double ax = s * fx * iz, ay = s * fy * iz;  // scaled rows of du/dp: (1, 0, -u) and (0, 1, -v)
    const double j0[7] = {ax * (-u * qy), ax * (qz + u * qx), ax * (-qy), ax, 0, -ax * u, s * (proj[0] - in.centre[0])};
    const double j1[7] = {ay * (-qz - v * qy), ay * (v * qx), ay * qx, 0, ay, -ay * v, s * (proj[1] - in.centre[1])};
    double m0[7], m1[7];  // Lambda J
    for (int b = 0; b < 7; ++b) {
      m0[b] = l00 * j0[b] + l01 * j1[b];
      m1[b] = l01 * j0[b] + l11 * j1[b];
      gs[b] += m0[b] * res[0] + m1[b] * res[1];
    }
    for (int a = 0, k = 0; a < 7; ++a)
      for (int b = a; b < 7; ++b, ++k) hs[k] += m0[a] * j0[b] + m1[a] * j1[b];
  }
  if (h) {
    for (int a = 0, k = 0; a < 7; ++a) {
      (*g)(a) = gs[a];
      for (int b = a; b < 7; ++b, ++k) (*h)(a, b) = (*h)(b, a) = hs[k];
    }
  }
  return cost;
}

HEATPOSE_COMPILE_ON_USE
Eigen::Vector3d centroid(const Pose<double>& pose, const Eigen::Matrix<double, 3, Eigen::Dynamic>& points) {
  // Element loops: no Eigen expression in these non-template-dependent bodies, which every
  // translation unit including this header would instantiate.
  double q[3] = {0, 0, 0};
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    for (int r = 0; r < 3; ++r)
      q[r] += pose.R(r, 0) * points(0, i) + pose.R(r, 1) * points(1, i) + pose.R(r, 2) * points(2, i) + pose.t(r);
  const double n = static_cast<double>(std::max<Eigen::Index>(1, points.cols()));
  return Eigen::Vector3d(q[0] / n, q[1] / n, q[2] / n);
}

/// The decrease 1/2 g^T H^-1 g a Gauss-Newton step predicts, over the first `n` parameters
/// (6: the pose, 7: with the scale); -1 when H is not positive definite. `step` receives it.
HEATPOSE_COMPILE_ON_USE
double predicted_decrease(const Matrix7& h, const Vector7& g, int n, Vector7* step = nullptr) {
  Matrix7 a = h;
  Vector7 x;
  for (int d = 0; d < 7; ++d) x(d) = -g(d);
  if (n < 7) {
    for (int d = 0; d < 7; ++d) a(6, d) = a(d, 6) = 0;
    a(6, 6) = 1, x(6) = 0;
  }
  if (!linalg::cholesky(a)) return -1;
  linalg::cholesky_solve(a, x);
  if (step) *step = x;
  double gx = 0;
  for (int d = 0; d < 7; ++d) gx += g(d) * x(d);
  return std::max(0.0, -0.5 * gx);
}

/// Levenberg-Marquardt on (pose, log s) from (pose, log_s), the scale held when !free_scale:
/// the cost at the optimum; pose and log_s receive it.
HEATPOSE_COMPILE_ON_USE
double fit(Pose<double>& pose, double& log_s, const Eigen::Matrix<double, 3, Eigen::Dynamic>& points, const Inliers& in,
           const PinholeCamera<double>& camera, bool free_scale) {
  Matrix7 h;
  Vector7 g;
  Eigen::Vector3d q = gate::centroid(pose, points);
  double cost = gate::evaluate(pose, log_s, points, in, camera, q, &h, &g);
  double lambda = 1e-4;
  for (int iteration = 0; iteration < 20 && std::isfinite(cost); ++iteration) {
    Matrix7 a = h;
    for (int d = 0; d < 7; ++d) a(d, d) += lambda * (h(d, d) + 1e-12);
    Vector7 step;
    linalg::set_zero(step);
    const double decrease = gate::predicted_decrease(a, g, free_scale ? 7 : 6, &step);
    if (decrease < 0) {
      lambda *= 10;
      if (lambda > 1e8) break;
      continue;
    }
    if (decrease <= 1e-12 * cost) break;
    const Eigen::Matrix3d rot = so3_exp(Eigen::Vector3d(step(0), step(1), step(2)), 1e-8);
    Pose<double> trial;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        trial.R(r, c) = rot(r, 0) * pose.R(0, c) + rot(r, 1) * pose.R(1, c) + rot(r, 2) * pose.R(2, c);
      trial.t(r) = rot(r, 0) * (pose.t(0) - q(0)) + rot(r, 1) * (pose.t(1) - q(1)) + rot(r, 2) * (pose.t(2) - q(2)) +
                   q(r) + step(3 + r);
    }
    const double trial_log_s = log_s + step(6);
    const double trial_cost = gate::evaluate(trial, trial_log_s, points, in, camera, q, nullptr, nullptr);
    if (trial_cost < cost) {
      const bool small = cost - trial_cost < 1e-8 * cost;
      pose = trial, log_s = trial_log_s;
      q = gate::centroid(pose, points);
      cost = gate::evaluate(pose, log_s, points, in, camera, q, &h, &g);
      lambda = std::max(lambda / 10, 1e-12);
      if (small) break;
    } else {
      lambda *= 10;
      if (lambda > 1e8) break;
    }
  }
  return cost;
}

/// The pose's depth-reversed twin for the mirrored points: R_m = D R S, t_m = D (t - c) + c
/// (D, S: z reflections in the camera and object frames, c the inliers' camera-frame
/// centroid); it projects the mirror like the pose projects the object under weak perspective.
HEATPOSE_COMPILE_ON_USE
Pose<double> mirror_twin(const Pose<double>& pose, const Eigen::Matrix<double, 3, Eigen::Dynamic>& object) {
  const Eigen::Vector3d c = gate::centroid(pose, object);
  Pose<double> twin = pose;
  for (int i = 0; i < 3; ++i) twin.R(2, i) = -twin.R(2, i);  // D R
  for (int i = 0; i < 3; ++i) twin.R(i, 2) = -twin.R(i, 2);  // (D R) S
  twin.t.z() = 2 * c.z() - pose.t.z();
  return twin;
}

/// The upper tail of F(1, dof) at the tail probability of z^2 = f under F(1, infinity): the
/// square of Student's t quantile by its Cornish-Fisher expansion in z (Abramowitz & Stegun
/// 26.7.5; a slight overestimate for small dof, so never more rejections than the tail says).
HEATPOSE_COMPILE_ON_USE
double f_threshold(double f, double dof) {
  const double z = std::sqrt(f), z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  const double t = z + (z3 + z) / (4 * dof) + (5 * z5 + 16 * z3 + 3 * z) / (96 * dof * dof) +
                   (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * dof * dof * dof);
  return t * t;
}

/// What the two hypotheses found (GateReport's numbers and the decisions).
struct Competitors {
  double mirror_ratio = 0, scale_ratio = 0, scale = 0;
  bool mirrored = false, rescaled = false;
};

/// Both tests on a pose and its packed inliers (m >= 6). `f` is the large-sample F threshold,
/// `max_scale` the tolerated scale error.
HEATPOSE_COMPILE_ON_USE
Competitors competitors(const Pose<double>& pose, const Inliers& in, const PinholeCamera<double>& camera,
                        bool check_mirror, bool check_scale, double f, double max_scale) {
  Competitors out;
  const auto m = static_cast<double>(in.size());
  const double thr6 = gate::f_threshold(f, 2 * m - 6), thr7 = gate::f_threshold(f, 2 * m - 7);
  // The predictions at the pose: the null (6 parameters) and the rescaled image (7).
  Matrix7 h;
  Vector7 g, step;
  const double c0 = gate::evaluate(pose, 0.0, in.object, in, camera, gate::centroid(pose, in.object), &h, &g);
  if (!(std::isfinite(c0) && c0 > 0)) return out;
  linalg::set_zero(step);
  const double d6 = std::max(0.0, gate::predicted_decrease(h, g, 6));
  const double d7 = std::max(d6, gate::predicted_decrease(h, g, 7, &step));
  double null_cost = std::max(c0 - d6, 1e-300);
  bool null_fitted = false;
  Pose<double> null_pose = pose;
  auto fit_null = [&] {
    if (null_fitted) return;
    double log_s = 0;
    null_cost = std::max(gate::fit(null_pose, log_s, in.object, in, camera, false), 1e-300);
    null_fitted = true;
  };
  if (check_mirror) {
    Pose<double> twin = gate::mirror_twin(pose, in.object);
    Matrix7 hm;
    Vector7 gm;
    // One Gauss-Newton step's prediction from the twin (its raw cost alone is no guide: on
    // transposed maps it can exceed 25x the pose's and still refine to a tenth of it).
    const double cm0 = gate::evaluate(twin, 0.0, in.mirror, in, camera, gate::centroid(twin, in.mirror), &hm, &gm);
    double mirror = std::isfinite(cm0) ? std::max(0.0, cm0 - std::max(0.0, gate::predicted_decrease(hm, gm, 6))) : cm0;
    if (mirror < null_cost) {  // the mirror might explain the keypoints better: fit both
      fit_null();
      twin = gate::mirror_twin(null_pose, in.object);
      double log_s = 0;
      mirror = gate::fit(twin, log_s, in.mirror, in, camera, false);
      out.mirrored = null_cost - mirror > thr6 * mirror / (2 * m - 6);
    }
    out.mirror_ratio = mirror / null_cost;
  }
  if (check_scale && !out.mirrored) {
    const double alt = std::max(c0 - d7, 1e-300);
    out.scale_ratio = std::min(1.0, alt / null_cost);
    out.scale = std::exp(step(6));
    if (d7 - d6 > 0.7 * thr7 * alt / (2 * m - 7)) {  // near a rejection: fit both
      fit_null();
      Pose<double> rescaled = null_pose;
      double log_s = 0;
      const double fitted = gate::fit(rescaled, log_s, in.object, in, camera, true);
      out.scale_ratio = std::min(1.0, fitted / null_cost);
      out.scale = std::exp(log_s);
      out.rescaled =
          null_cost - fitted > thr7 * fitted / (2 * m - 7) && (out.scale > max_scale || out.scale * max_scale < 1);
    }
  }
  return out;
}

}  // namespace gate
}  // namespace detail
}  // namespace heatpose
