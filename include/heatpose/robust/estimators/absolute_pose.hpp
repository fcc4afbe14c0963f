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
    const Projection projection(pose, problem);
    return problem.distortion ? projection.template squared_error<true>(problem, i)
                              : projection.template squared_error<false>(problem, i);
  }

  /// RANSAC's scoring (see ransac.hpp's msac_score): residual_squared for every point, with
  /// the pose's terms read once and the lens test out of the loop, the inlier test branch-free
  /// and the bound tested once per 8 points. The cost only grows, so the result equals the
  /// per-point loop's.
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
  // The pose and intrinsics as scalars, and the squared reprojection error of one point (+inf
  // at or behind the camera, selected without a branch): the one expression residual_squared
  // and msac_score share.
  struct Projection {
    double r00, r01, r02, r10, r11, r12, r20, r21, r22, t0, t1, t2, fx, fy, cx, cy;
    Projection(const Model& pose, const RefineProblem& p)
        : r00(pose.R(0, 0)),
          r01(pose.R(0, 1)),
          r02(pose.R(0, 2)),
          r10(pose.R(1, 0)),
          r11(pose.R(1, 1)),
          r12(pose.R(1, 2)),
          r20(pose.R(2, 0)),
          r21(pose.R(2, 1)),
          r22(pose.R(2, 2)),
          t0(pose.t(0)),
          t1(pose.t(1)),
          t2(pose.t(2)),
          fx(p.fx),
          fy(p.fy),
          cx(p.cx),
          cy(p.cy) {}
    template <bool kLens>
    double squared_error(const RefineProblem& p, int i) const {
      const double* x = p.x + 3 * i;
      const double px = r00 * x[0] + r01 * x[1] + r02 * x[2] + t0;
      const double py = r10 * x[0] + r11 * x[1] + r12 * x[2] + t1;
      const double pz = r20 * x[0] + r21 * x[1] + r22 * x[2] + t2;
      const double iz = 1.0 / pz;
      const double du = fx * px * iz + cx - p.uv[2 * i];
      const double dv = fy * py * iz + cy - p.uv[2 * i + 1];
      double r2;
      if constexpr (kLens) {
        const Eigen::Matrix2d& b = p.distortion[i];
        const double eu = b(0, 0) * du + b(0, 1) * dv, ev = b(1, 0) * du + b(1, 1) * dv;
        r2 = eu * eu + ev * ev;
      } else {
        r2 = du * du + dv * dv;
      }
      return pz > 0 ? r2 : std::numeric_limits<double>::infinity();
    }
  };

  template <bool kLens>
  double msac_score_impl(const Model& pose, double t2, double bound, int& num_inliers) const {
    const Projection projection(pose, problem);
    const int n = problem.n;
    double score = 0;
    int inliers = 0;
    for (int i = 0; i < n;) {
      const int stop = std::min(n, i + 8);
      for (; i < stop; ++i) {
        const double r2 = projection.template squared_error<kLens>(problem, i);
        const bool inlier = r2 < t2;
        score += inlier ? r2 : t2;
        inliers += inlier ? 1 : 0;
      }
      if (score > bound) return std::numeric_limits<double>::infinity();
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
