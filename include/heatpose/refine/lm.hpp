// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file refine/lm.hpp
/// `refine_lm`: Levenberg-Marquardt over SE(3) on a `RefineProblem`, a view of raw double
/// arrays, so that refine_pose, EPnP's polishing (solvers/epnp.hpp) and RANSAC's local
/// optimisation (robust/estimators/absolute_pose.hpp) share one engine and can run it on an
/// index subset without copies or allocation. `RefineOptions` / `RefineResult` are the one
/// option and result pair of every refinement.
///
/// Parameterisation: a step (w, dt) rotates the camera-frame points p = R X + t about a pivot
/// c (the centroid of the refined points, fixed per solve) and then translates them:
/// p' = exp([w]x) (p - c) + c + dt, so (R, t) -> (exp([w]x) R, exp([w]x) (t - c) + c + dt) and
/// d p / d(w, dt) = [-[q]x, I] with q = p - c. Pivoting at the object rather than the camera
/// origin decouples rotation from translation: J^T J is far better conditioned for an object
/// a metre away, and LM reaches the optimum in a few iterations.
/// Residual blocks (each weighted and robustified, cost = 1/2 sum_i w_i rho(s_i)):
///   reprojection  r = pi(R X_i + t) - u_i   (px),     s = r^T Lambda_i r
///   depth         r = R X_i + t - P_i        (model units), s = ||r||^2, weight wd_i
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/detail/so3.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/refine/robust_loss.hpp"

namespace heatpose {

/// The refinement's options: iterations, the robust losses of both residual blocks, and the
/// stopping tolerances.
template <typename Scalar>
struct RefineOptions {
  int max_iterations = 25;
  LossType loss = LossType::Trivial;
  Scalar loss_scale = Scalar(2);  ///< c of the reprojection loss, px (after Lambda)
  LossType depth_loss = LossType::Trivial;
  Scalar depth_loss_scale = Scalar(10);   ///< c of the depth loss, model units
  Scalar step_tolerance = Scalar(1e-10);  ///< |dw| (rad) and |dt| / (1 + |t|)
  Scalar cost_tolerance = Scalar(1e-12);  ///< relative cost decrease

  /// InvalidArgument naming the field, prefixed by `who`.
  Status validate(const char* who) const {
    const auto name = [who] { return std::string(who); };
    const auto finite_positive = [](Scalar v) { return std::isfinite(static_cast<double>(v)) && v > 0; };
    if (max_iterations < 0) return Status(ErrorCode::InvalidArgument, name() + ": max_iterations must be >= 0");
    if (!finite_positive(loss_scale) || !finite_positive(depth_loss_scale))
      return Status(ErrorCode::InvalidArgument, name() + ": loss_scale and depth_loss_scale must be finite and > 0");
    if (!(step_tolerance >= 0) || !(cost_tolerance >= 0))
      return Status(ErrorCode::InvalidArgument, name() + ": step_tolerance and cost_tolerance must be >= 0");
    return Status::ok();
  }

  /// The same options in another precision (the LM runs in double).
  template <typename Other>
  RefineOptions<Other> cast() const {
    RefineOptions<Other> o;
    o.max_iterations = max_iterations;
    o.loss = loss;
    o.loss_scale = static_cast<Other>(loss_scale);
    o.depth_loss = depth_loss;
    o.depth_loss_scale = static_cast<Other>(depth_loss_scale);
    o.step_tolerance = static_cast<Other>(step_tolerance);
    o.cost_tolerance = static_cast<Other>(cost_tolerance);
    return o;
  }
};
using RefineOptionsF = RefineOptions<float>;
using RefineOptionsD = RefineOptions<double>;

template <typename Scalar>
struct RefineResult {
  Pose<Scalar> pose;
  int iterations = 0;
  Scalar initial_cost = 0;  ///< C at the initial pose
  Scalar final_cost = 0;    ///< C at the returned pose (never above initial_cost)
  bool converged = false;   ///< a step or cost tolerance was met before max_iterations

  /// The same result in another precision.
  template <typename Other>
  RefineResult<Other> cast() const {
    RefineResult<Other> r;
    r.pose = pose.template cast<Other>();
    r.iterations = iterations;
    r.initial_cost = static_cast<Other>(initial_cost);
    r.final_cost = static_cast<Other>(final_cost);
    r.converged = converged;
    return r;
  }
};
using RefineResultF = RefineResult<float>;
using RefineResultD = RefineResult<double>;

/// The problem refine_lm solves, as views of the caller's double arrays (nothing owned).
struct RefineProblem {
  const double* x = nullptr;   ///< 3xN object points (column-major)
  const double* uv = nullptr;  ///< 2xN pixels (column-major); null = no reprojection terms
  double fx = 1, fy = 1, cx = 0, cy = 0;
  int n = 0;
  const int* indices = nullptr;  ///< optional subset (by point index); count entries
  int count = 0;
  const double* weights = nullptr;               ///< N, >= 0
  const Eigen::Matrix2d* information = nullptr;  ///< N, symmetric positive semi-definite
  /// N per-point lens Jacobians B = d(image px) / d(ideal px), or null (a pinhole camera):
  /// with a distorted camera `uv` holds ideal (undistorted) px and the residual is
  /// B (pi(p) - u), the reprojection error in image px to first order.
  const Eigen::Matrix2d* distortion = nullptr;
  const double* depth_points = nullptr;   ///< 3xN measured camera-frame points
  const double* depth_weights = nullptr;  ///< N, 0 = no measurement
  /// Cost charged for a point at or behind the camera plane (no gradient): makes LM reject
  /// steps that push points behind the camera.
  double behind_penalty = 1e8;

  /// The reprojection problem on n points (3xN object points `x`, 2xN pixels `uv`) under the
  /// pinhole `camera`; the optional terms stay null.
  template <typename Scalar>
  static RefineProblem reprojection(const double* x, const double* uv, int n, const PinholeCamera<Scalar>& camera) {
    RefineProblem pb;
    pb.x = x;
    pb.uv = uv;
    pb.n = n;
    pb.fx = static_cast<double>(camera.fx);
    pb.fy = static_cast<double>(camera.fy);
    pb.cx = static_cast<double>(camera.cx);
    pb.cy = static_cast<double>(camera.cy);
    return pb;
  }
};

namespace detail {
namespace refine {

using Matrix6d_ = Eigen::Matrix<double, 6, 6>;
using Vector6d_ = Eigen::Matrix<double, 6, 1>;

/// The chain rule through a lens: d(image px)/dp = B d(ideal px)/dp for the 2x3 Jacobian `j`
/// of the ideal pixel, B = d(image px)/d(ideal px) (RefineProblem::distortion).
inline void through_lens(const Eigen::Matrix2d& b, double (&j)[2][3]) {
  for (int c = 0; c < 3; ++c) {
    const double j0 = j[0][c], j1 = j[1][c];
    j[0][c] = b(0, 0) * j0 + b(0, 1) * j1;
    j[1][c] = b(1, 0) * j0 + b(1, 1) * j1;
  }
}

/// 1/2 sum w rho(s); fills the IRLS normal equations (steps about `pivot`, camera frame)
/// when h and g are non-null.
HEATPOSE_COMPILE_ON_USE
double evaluate(const RefineProblem& pb, const RobustLoss& loss, const RobustLoss& depth_loss, const Pose<double>& pose,
                Matrix6d_* h, Vector6d_* g, const Eigen::Vector3d& pivot) {
  double cost = 0;
  for (int a = 0; a < 6; ++a) {
    if (g) (*g)(a) = 0;
    for (int b = 0; b < 6 && h; ++b) (*h)(a, b) = 0;
  }
  const int count = pb.indices ? pb.count : pb.n;
  // Written as loops on the 2x6 / 3x6 Jacobians: every Eigen product expression here would
  // be one more set of templates compiled in each translation unit that refines.
  for (int k = 0; k < count; ++k) {
    const int i = pb.indices ? pb.indices[k] : k;
    const double w = pb.weights ? pb.weights[i] : 1.0;
    const double* xi = pb.x + 3 * i;
    double p[3], q[3];
    for (int r = 0; r < 3; ++r) {
      p[r] = pose.R(r, 0) * xi[0] + pose.R(r, 1) * xi[1] + pose.R(r, 2) * xi[2] + pose.t(r);
      q[r] = p[r] - pivot(r);
    }
    // d p / d w = -[q]x: its column a is e_a x q (shared by both residual blocks).
    const double eq[3][3] = {{0, -q[2], q[1]}, {q[2], 0, -q[0]}, {-q[1], q[0], 0}};
    if (pb.uv && w > 0) {
      if (!(p[2] > 0)) {
        cost += 0.5 * w * pb.behind_penalty;
      } else {
        const double iz = 1.0 / p[2];
        double res[2] = {pb.fx * p[0] * iz + pb.cx - pb.uv[2 * i], pb.fy * p[1] * iz + pb.cy - pb.uv[2 * i + 1]};
        if (pb.distortion) {
          const Eigen::Matrix2d& b = pb.distortion[i];
          const double r0 = res[0], r1 = res[1];
          res[0] = b(0, 0) * r0 + b(0, 1) * r1;
          res[1] = b(1, 0) * r0 + b(1, 1) * r1;
        }
        double lam[2][2] = {{1, 0}, {0, 1}};
        if (pb.information)
          for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b) lam[a][b] = pb.information[i](a, b);
        const double lr[2] = {lam[0][0] * res[0] + lam[0][1] * res[1], lam[1][0] * res[0] + lam[1][1] * res[1]};
        const double s = res[0] * lr[0] + res[1] * lr[1];
        cost += 0.5 * w * loss.cost(s);
        if (h) {
          const double rw = w * loss.weight(s);
          if (rw > 0) {
            // d pi / d p (2x3), then J = [-jp [q]x, jp]: column a of -jp [q]x is jp (e_a x q).
            double jp[2][3] = {{pb.fx * iz, 0, -pb.fx * p[0] * iz * iz}, {0, pb.fy * iz, -pb.fy * p[1] * iz * iz}};
            if (pb.distortion) refine::through_lens(pb.distortion[i], jp);
            double jac[2][6];
            for (int r = 0; r < 2; ++r)
              for (int a = 0; a < 3; ++a) {
                jac[r][a] = jp[r][0] * eq[a][0] + jp[r][1] * eq[a][1] + jp[r][2] * eq[a][2];
                jac[r][a + 3] = jp[r][a];
              }
            double lj[2][6];  // Lambda J
            for (int r = 0; r < 2; ++r)
              for (int a = 0; a < 6; ++a) lj[r][a] = lam[r][0] * jac[0][a] + lam[r][1] * jac[1][a];
            for (int a = 0; a < 6; ++a) {
              for (int b = 0; b < 6; ++b) (*h)(a, b) += rw * (jac[0][a] * lj[0][b] + jac[1][a] * lj[1][b]);
              (*g)(a) += rw * (jac[0][a] * lr[0] + jac[1][a] * lr[1]);
            }
          }
        }
      }
    }
    if (pb.depth_points) {
      const double wd = pb.depth_weights ? pb.depth_weights[i] : 1.0;
      if (wd > 0) {
        const double* di = pb.depth_points + 3 * i;
        const double res[3] = {p[0] - di[0], p[1] - di[1], p[2] - di[2]};
        const double s = res[0] * res[0] + res[1] * res[1] + res[2] * res[2];
        cost += 0.5 * wd * depth_loss.cost(s);
        if (h) {
          const double rw = wd * depth_loss.weight(s);
          if (rw > 0) {
            // J = [-[q]x, I] (3x6), so J^T J = [E^T E, E^T; E, I] and J^T r = [E^T r; r] with
            // E's column a = eq[a].
            for (int a = 0; a < 3; ++a) {
              for (int b = 0; b < 3; ++b) {
                (*h)(a, b) += rw * (eq[a][0] * eq[b][0] + eq[a][1] * eq[b][1] + eq[a][2] * eq[b][2]);
                (*h)(a, b + 3) += rw * eq[a][b];
                (*h)(a + 3, b) += rw * eq[b][a];
              }
              (*h)(a + 3, a + 3) += rw;
              (*g)(a) += rw * (eq[a][0] * res[0] + eq[a][1] * res[1] + eq[a][2] * res[2]);
              (*g)(a + 3) += rw * res[a];
            }
          }
        }
      }
    }
  }
  return cost;
}

/// The pose after a step (w, dt) about `pivot` (see the file comment).
HEATPOSE_COMPILE_ON_USE
Pose<double> retract(const Pose<double>& pose, const Vector6d_& step, const Eigen::Vector3d& pivot) {
  const Eigen::Vector3d w(step(0), step(1), step(2));
  const Eigen::Matrix3d dr = so3_exp(w, 1e-16);
  Pose<double> out;
  out.R = linalg::mul(dr, pose.R);
  const Eigen::Vector3d shifted(pose.t(0) - pivot(0), pose.t(1) - pivot(1), pose.t(2) - pivot(2));
  const Eigen::Vector3d moved = linalg::rotate3(dr, shifted.data());
  for (int r = 0; r < 3; ++r) out.t(r) = moved(r) + pivot(r) + step(3 + r);
  return out;
}

/// Centroid of the camera-frame points the problem refines (the step pivot).
HEATPOSE_COMPILE_ON_USE
Eigen::Vector3d pivot(const RefineProblem& pb, const Pose<double>& pose) {
  const int count = pb.indices ? pb.count : pb.n;
  double sum[3] = {0, 0, 0};
  for (int k = 0; k < count; ++k) {
    const double* xi = pb.x + 3 * (pb.indices ? pb.indices[k] : k);
    for (int r = 0; r < 3; ++r) sum[r] += xi[r];
  }
  if (count > 0)
    for (int r = 0; r < 3; ++r) sum[r] /= count;
  const Eigen::Vector3d c = linalg::affine3(pose.R, sum, pose.t);
  if (std::isfinite(c(0)) && std::isfinite(c(1)) && std::isfinite(c(2))) return c;
  return Eigen::Vector3d(0, 0, 0);
}

/// Marquardt's initial damping, relative to diag(H).
constexpr double kLmInitialLambda = 1e-4;

}  // namespace refine
}  // namespace detail

/// Minimises the problem's cost over the pose from `initial` (object -> camera) with
/// Levenberg-Marquardt, the losses, iterations and tolerances being the options'. Never makes
/// the cost worse: without a step that lowers it the result's pose is `initial`. No checks
/// and no allocation: the caller validates the inputs (refine_pose does).
HEATPOSE_COMPILE_ON_USE
RefineResult<double> refine_lm(const RefineProblem& pb, const Pose<double>& initial,
                               const RefineOptions<double>& options) {
  RefineResult<double> report;
  report.pose = initial;
  Pose<double>& pose = report.pose;
  const RobustLoss loss{options.loss, options.loss_scale};
  const RobustLoss depth_loss{options.depth_loss, options.depth_loss_scale};
  detail::refine::Matrix6d_ h;
  detail::refine::Vector6d_ g;
  const Eigen::Vector3d pivot = detail::refine::pivot(pb, pose);
  double cost = detail::refine::evaluate(pb, loss, depth_loss, pose, &h, &g, pivot);
  report.initial_cost = report.final_cost = cost;
  if (!std::isfinite(cost)) return report;
  double lambda = detail::refine::kLmInitialLambda;
  for (int it = 0; it < options.max_iterations; ++it) {
    report.iterations = it + 1;
    bool zero_gradient = true, finite_step = true;
    for (int d = 0; d < 6; ++d) zero_gradient = zero_gradient && g(d) == 0;
    if (zero_gradient) {
      report.converged = true;
      break;
    }
    double diag_max = 1.0;
    for (int d = 0; d < 6; ++d) diag_max = std::max(diag_max, h(d, d));
    const double diag_floor = 1e-12 * diag_max;
    detail::refine::Matrix6d_ a = h;
    for (int d = 0; d < 6; ++d) a(d, d) += lambda * std::max(h(d, d), diag_floor) + diag_floor;
    // a = H + damping is positive definite unless H is rank-deficient in a direction the
    // damping does not reach; a failed factorisation is a rejected step (more damping).
    detail::refine::Vector6d_ step;
    for (int d = 0; d < 6; ++d) step(d) = -g(d);
    if (!detail::linalg::cholesky(a)) {
      lambda *= 8.0;
      if (lambda > 1e12) break;
      continue;
    }
    detail::linalg::cholesky_solve(a, step);
    double rot2 = 0, trans2 = 0, t2 = 0;
    for (int d = 0; d < 3; ++d) {
      rot2 += step(d) * step(d);
      trans2 += step(d + 3) * step(d + 3);
      t2 += pose.t(d) * pose.t(d);
    }
    for (int d = 0; d < 6; ++d) finite_step = finite_step && std::isfinite(step(d));
    if (!finite_step) break;
    if (std::sqrt(rot2) < options.step_tolerance &&
        std::sqrt(trans2) < options.step_tolerance * (1.0 + std::sqrt(t2))) {
      report.converged = true;
      break;
    }
    // Gauss-Newton's predicted decrease; once negligible, further steps only chase round-off.
    double predicted = 0;
    for (int r = 0; r < 6; ++r) {
      double hs = 0;
      for (int c = 0; c < 6; ++c) hs += h(r, c) * step(c);
      predicted -= step(r) * (g(r) + 0.5 * hs);
    }
    if (predicted <= options.cost_tolerance * cost) {
      report.converged = true;
      break;
    }
    const Pose<double> candidate = detail::refine::retract(pose, step, pivot);
    const double new_cost = detail::refine::evaluate(pb, loss, depth_loss, candidate, nullptr, nullptr, pivot);
    if (std::isfinite(new_cost) && new_cost <= cost) {
      const double decrease = cost - new_cost;
      pose = candidate;
      cost = detail::refine::evaluate(pb, loss, depth_loss, pose, &h, &g, pivot);
      lambda = std::max(lambda * 0.2, 1e-12);
      if (decrease <= options.cost_tolerance * cost) {
        report.converged = true;
        break;
      }
    } else {
      lambda *= 8.0;
      if (lambda > 1e12) break;
    }
  }
  report.final_cost = cost;
  return report;
}

}  // namespace heatpose
