// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file robust/estimators/absolute_pose.hpp
/// `AbsolutePoseEstimator`: 2D-3D correspondences as an Estimator of the RANSAC engine
/// (robust/ransac.hpp). Hypotheses from Ding et al.'s P3P or EPnP on 4-5 points; residuals are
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
