// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file robust/estimators/absolute_pose.hpp
/// `AbsolutePoseEstimator`: 2D-3D correspondences as an Estimator of the RANSAC engine
/// (robust/ransac.hpp). Hypotheses from Ding et al.'s P3P or EPnP on 4-5 points; residuals are
/// squared reprojection errors in px; local optimisation and the final refinement are LM on
/// the given points (weighted by the optional per-point scores and 2x2 information
/// matrices); for planar objects the mirror pose of the planar ambiguity is the alternative
/// the engine also tries. A view: it points into the caller's double arrays and owns nothing.
#pragma once

#include <algorithm>
#include <limits>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/refine/lm.hpp"
#include "heatpose/solvers/epnp.hpp"
#include "heatpose/solvers/p3p.hpp"

namespace heatpose {

template <typename Unused = void>  // a template so that its members compile only when used
struct AbsolutePoseEstimatorT {
  using Model = Pose<double>;  ///< object -> camera
  static constexpr int kMaxSampleSize = 5;
  static constexpr int kMaxModels = 4;
  static constexpr int kMaxAlternatives = 1;

  /// The reprojection problem over all N points: 3xN object points `x`, 2xN pixels `uv`, the
  /// pinhole intrinsics, and optionally per-point weights, 2x2 information matrices and lens
  /// Jacobians (d(image px)/d(ideal px) when `uv` holds ideal px of a distorted camera:
  /// residuals are then image px to first order). Residuals read it; the refinements run it
  /// on index subsets (its own indices stay null).
  RefineProblem problem;
  const double* xn = nullptr;             ///< 2xN normalised image points
  const double* bearings = nullptr;       ///< 3xN unit rays
  int minimal_size = 3;                   ///< 3 = P3P, 4 or 5 = EPnP on that many points
  int local_optimization_iterations = 8;  ///< LM iterations of a local optimisation
  /// The final refinement's LM (iterations, loss, tolerances).
  RefineOptions<double> final_refine = [] {
    RefineOptions<double> r;
    r.max_iterations = 20;
    return r;
  }();
  bool planar = false;                      ///< the object points lie on a plane:
  Eigen::Vector3d plane_centroid{0, 0, 0};  ///< through this point,
  Eigen::Vector3d plane_normal{0, 0, 1};    ///< with this unit normal (object frame)

  int num_data() const { return problem.n; }
  int sample_size() const { return minimal_size; }

  int solve_minimal(const int* sample, Model* models) const {
    const double* x = problem.x;
    if (minimal_size == 3) {
      Eigen::Vector3d xs[3], ys[3];
      for (int k = 0; k < 3; ++k)
        for (int r = 0; r < 3; ++r) {
          xs[k](r) = x[3 * sample[k] + r];
          ys[k](r) = bearings[3 * sample[k] + r];
        }
      return p3p_ding(xs, ys, models);
    }
    double xs[3 * kMaxSampleSize], us[2 * kMaxSampleSize];
    for (int k = 0; k < minimal_size; ++k) {
      for (int r = 0; r < 3; ++r) xs[3 * k + r] = x[3 * sample[k] + r];
      for (int r = 0; r < 2; ++r) us[2 * k + r] = xn[2 * sample[k] + r];
    }
    return epnp_normalized(xs, us, minimal_size, 1e-3, models[0]) ? 1 : 0;
  }

  /// Squared reprojection error of point i, px^2 (+inf at or behind the camera).
  double residual_squared(const Model& pose, int i) const {
    const Eigen::Vector3d p = detail::linalg::affine3(pose.R, problem.x + 3 * i, pose.t);
    if (!(p(2) > 0)) return std::numeric_limits<double>::infinity();
    const double iz = 1.0 / p(2);
    const double du = problem.fx * p(0) * iz + problem.cx - problem.uv[2 * i];
    const double dv = problem.fy * p(1) * iz + problem.cy - problem.uv[2 * i + 1];
    if (problem.distortion) {
      const Eigen::Matrix2d& b = problem.distortion[i];
      const double eu = b(0, 0) * du + b(0, 1) * dv, ev = b(1, 0) * du + b(1, 1) * dv;
      return eu * eu + ev * ev;
    }
    return du * du + dv * dv;
  }

  /// RANSAC's scoring (see ransac.hpp's msac_score): residual_squared's arithmetic for every
  /// point, without its branches (a point at or behind the camera selects +inf, then t2), the
  /// bound tested once per 8 points. The cost only grows, so the result equals the per-point
  /// loop's.
  double msac_score(const Model& pose, double t2, double bound, int& num_inliers) const {
    return problem.distortion ? msac_score_impl<true>(pose, t2, bound, num_inliers)
                              : msac_score_impl<false>(pose, t2, bound, num_inliers);
  }

  /// Local optimisation: a few LM iterations on the given points.
  bool refine(const int* indices, int count, Model& pose) const {
    RefineOptions<double> lm;
    lm.max_iterations = local_optimization_iterations;
    lm.cost_tolerance = 1e-10;
    return run_lm(indices, count, pose, lm);
  }

  /// The final refinement: LM with `final_refine` on the given points.
  bool refine_final(const int* indices, int count, Model& pose) const {
    return run_lm(indices, count, pose, final_refine);
  }

  /// Planar objects: the other pose of the two-fold planar ambiguity.
  int alternatives(const Model& pose, Model* out) const {
    if (!planar) return 0;
    out[0] = planar_mirror_pose(pose, plane_normal, plane_centroid);
    return 1;
  }

 private:
  template <bool kLens>
  double msac_score_impl(const Model& pose, double t2, double bound, int& num_inliers) const {
    const Eigen::Matrix3d& R = pose.R;
    const double r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1), r12 = R(1, 2);
    const double r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2), t0 = pose.t(0), t1 = pose.t(1), t2z = pose.t(2);
    const double fx = problem.fx, fy = problem.fy, cx = problem.cx, cy = problem.cy;
    const double inf = std::numeric_limits<double>::infinity();
    const double* x = problem.x;
    const double* uv = problem.uv;
    const int n = problem.n;
    double score = 0;
    int inliers = 0;
    for (int i = 0; i < n;) {
      const int stop = std::min(n, i + 8);
      for (; i < stop; ++i) {
        const double* p = x + 3 * i;
        const double px = r00 * p[0] + r01 * p[1] + r02 * p[2] + t0;
        const double py = r10 * p[0] + r11 * p[1] + r12 * p[2] + t1;
        const double pz = r20 * p[0] + r21 * p[1] + r22 * p[2] + t2z;
        const double iz = 1.0 / pz;
        const double du = fx * px * iz + cx - uv[2 * i];
        const double dv = fy * py * iz + cy - uv[2 * i + 1];
        double r2;
        if constexpr (kLens) {
          const Eigen::Matrix2d& b = problem.distortion[i];
          const double eu = b(0, 0) * du + b(0, 1) * dv, ev = b(1, 0) * du + b(1, 1) * dv;
          r2 = eu * eu + ev * ev;
        } else {
          r2 = du * du + dv * dv;
        }
        r2 = pz > 0 ? r2 : inf;
        const bool inlier = r2 < t2;
        score += inlier ? r2 : t2;
        inliers += inlier ? 1 : 0;
      }
      if (score > bound) return inf;
    }
    num_inliers = inliers;
    return score;
  }

  bool run_lm(const int* indices, int count, Model& pose, const RefineOptions<double>& options) const {
    RefineProblem subset = problem;
    subset.indices = indices;
    subset.count = count;
    pose = refine_lm(subset, pose, options).pose;
    return pose.is_finite();
  }
};
using AbsolutePoseEstimator = AbsolutePoseEstimatorT<>;

}  // namespace heatpose
