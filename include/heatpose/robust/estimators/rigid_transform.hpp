// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file robust/estimators/rigid_transform.hpp
/// `RigidTransformEstimator`: 3D-3D point pairs as an Estimator of the RANSAC engine
/// (robust/ransac.hpp). Hypotheses from Kabsch on 3 pairs; residuals are squared Euclidean
/// distances ||R src_i + t - dst_i||^2; local optimisation and the final refinement are the
/// (optionally weighted) Kabsch fit. A view over the caller's double arrays; owns nothing.
#pragma once

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/solvers/rigid.hpp"

namespace heatpose {

template <typename Unused = void>  // a template so that its members compile only when used
struct RigidTransformEstimatorT {
  using Model = Pose<double>;  ///< dst_T_src
  static constexpr int kMaxSampleSize = 3;
  static constexpr int kMaxModels = 1;
  const double* src = nullptr;      ///< 3xN
  const double* dst = nullptr;      ///< 3xN
  const double* weights = nullptr;  ///< N per-pair weights >= 0, or null
  int n = 0;

  int num_data() const { return n; }
  int sample_size() const { return 3; }
  int solve_minimal(const int* sample, Model* models) const {
    return kabsch_fit(src, dst, nullptr, sample, 3, models[0]) ? 1 : 0;
  }
  double residual_squared(const Model& pose, int i) const {
    double d2 = 0;
    for (int r = 0; r < 3; ++r) {
      const double e = pose.R(r, 0) * src[3 * i] + pose.R(r, 1) * src[3 * i + 1] + pose.R(r, 2) * src[3 * i + 2] +
                       pose.t(r) - dst[3 * i + r];
      d2 += e * e;
    }
    return d2;
  }
  bool refine(const int* indices, int count, Model& pose) const {
    return kabsch_fit(src, dst, weights, indices, count, pose);
  }
};
using RigidTransformEstimator = RigidTransformEstimatorT<>;

}  // namespace heatpose
