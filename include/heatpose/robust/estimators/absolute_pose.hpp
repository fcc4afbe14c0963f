// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file robust/estimators/absolute_pose.hpp
/// `AbsolutePoseEstimator`: 2D-3D correspondences as an Estimator of the RANSAC engine
/// (robust/ransac.hpp). Hypotheses from Lambda Twist P3P or EPnP on 4-5 points; residuals are
/// squared reprojection errors in px; local optimisation and the final refinement are LM on
/// the given points (weighted by the optional per-point scores and 2x2 information
/// matrices); for planar objects the mirror pose of the planar ambiguity is the alternative
/// the engine also tries. A view: it points into the caller's double arrays and owns nothing.
#pragma once

#include <limits>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/refine/detail/lm.hpp"
#include "heatpose/solvers/detail/common.hpp"
#include "heatpose/solvers/detail/epnp.hpp"
#include "heatpose/solvers/detail/p3p.hpp"

namespace heatpose {

template <typename Unused = void>  // a template so that its members compile only when used
struct AbsolutePoseEstimatorT {
  using Model = Pose<double>;  ///< object -> camera
  static constexpr int kMaxSampleSize = 5;
  static constexpr int kMaxModels = 4;
  static constexpr int kMaxAlternatives = 1;

  const double* x = nullptr;         ///< 3xN object points
  const double* uv = nullptr;        ///< 2xN pixels
  const double* xn = nullptr;        ///< 2xN normalised image points
  const double* bearings = nullptr;  ///< 3xN unit rays
  double fx = 1, fy = 1, cx = 0, cy = 0;
  int n = 0;
  int minimal_size = 3;  ///< 3 = P3P, 4 or 5 = EPnP on that many points
  const double* weights = nullptr;               ///< N per-point weights, or null
  const Eigen::Matrix2d* information = nullptr;  ///< N 2x2 information matrices, or null
  /// N lens Jacobians d(image px)/d(ideal px) when `uv` holds undistorted (ideal) px of a
  /// distorted camera, or null: residuals are then image px to first order.
  const Eigen::Matrix2d* distortion = nullptr;
  int local_optimization_iterations = 8;         ///< LM iterations of a local optimisation
  detail::LmOptions final_lm;                    ///< the final refinement's LM
  RobustLoss final_loss;                         ///< and its loss
  bool planar = false;                           ///< the object points lie on a plane:
  Eigen::Vector3d plane_centroid{0, 0, 0};       ///< through this point,
  Eigen::Vector3d plane_normal{0, 0, 1};         ///< with this unit normal (object frame)

  int num_data() const { return n; }
  int sample_size() const { return minimal_size; }

  int solve_minimal(const int* sample, Model* models) const {
    if (minimal_size == 3) {
      Eigen::Vector3d xs[3], ys[3];
      for (int k = 0; k < 3; ++k)
        for (int r = 0; r < 3; ++r) {
          xs[k](r) = x[3 * sample[k] + r];
          ys[k](r) = bearings[3 * sample[k] + r];
        }
      return detail::solver_p3p_lambda_twist(xs, ys, models);
    }
    double xs[3 * kMaxSampleSize], us[2 * kMaxSampleSize];
    for (int k = 0; k < minimal_size; ++k) {
      for (int r = 0; r < 3; ++r) xs[3 * k + r] = x[3 * sample[k] + r];
      for (int r = 0; r < 2; ++r) us[2 * k + r] = xn[2 * sample[k] + r];
    }
    return detail::solver_epnp(xs, us, minimal_size, 1e-3, models[0]) == detail::EpnpFailure::None ? 1 : 0;
  }

  /// Squared reprojection error of point i, px^2 (+inf at or behind the camera).
  double residual_squared(const Model& pose, int i) const {
    const Eigen::Vector3d p = detail::linalg_affine3(pose.R, x + 3 * i, pose.t);
    if (!(p(2) > 0)) return std::numeric_limits<double>::infinity();
    const double iz = 1.0 / p(2);
    const double du = fx * p(0) * iz + cx - uv[2 * i], dv = fy * p(1) * iz + cy - uv[2 * i + 1];
    if (distortion) {
      const Eigen::Matrix2d& b = distortion[i];
      const double eu = b(0, 0) * du + b(0, 1) * dv, ev = b(1, 0) * du + b(1, 1) * dv;
      return eu * eu + ev * ev;
    }
    return du * du + dv * dv;
  }

  /// Local optimisation: a few LM iterations on the given points.
  bool refine(const int* indices, int count, Model& pose) const {
    detail::LmOptions lm;
    lm.max_iterations = local_optimization_iterations;
    lm.cost_tolerance = 1e-10;
    return run_lm(indices, count, pose, lm, RobustLoss{});
  }

  /// The final refinement: LM with `final_lm` and `final_loss` on the given points.
  bool refine_final(const int* indices, int count, Model& pose) const {
    return run_lm(indices, count, pose, final_lm, final_loss);
  }

  /// Planar objects: the other pose of the two-fold planar ambiguity.
  int alternatives(const Model& pose, Model* out) const {
    if (!planar) return 0;
    out[0] = detail::solver_planar_mirror(pose, plane_normal, plane_centroid);
    return 1;
  }

 private:
  bool run_lm(const int* indices, int count, Model& pose, const detail::LmOptions& lm, const RobustLoss& loss) const {
    detail::RefineProblem pb;
    pb.x = x;
    pb.uv = uv;
    pb.fx = fx;
    pb.fy = fy;
    pb.cx = cx;
    pb.cy = cy;
    pb.n = n;
    pb.indices = indices;
    pb.count = count;
    pb.weights = weights;
    pb.information = information;
    pb.distortion = distortion;
    pb.loss = loss;
    (void)detail::refine_lm(pb, pose, lm);
    return pose.is_finite();
  }
};
using AbsolutePoseEstimator = AbsolutePoseEstimatorT<>;

namespace detail {
using PnpEstimator = AbsolutePoseEstimator;  // the name inside heatpose before it was public
}  // namespace detail

}  // namespace heatpose
