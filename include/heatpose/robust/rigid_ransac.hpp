// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file robust/rigid_ransac.hpp
/// `solve_rigid_ransac`: robust 3D-3D alignment dst ~= R src + t (e.g. object keypoints vs
/// keypoints lifted with a depth map: the result is cam_T_obj) through the generic engine of
/// robust/ransac.hpp. Hypotheses from Kabsch on 3 points; MSAC on the Euclidean residual
/// ||R src_i + t - dst_i|| (model units); local optimisation and the final refinement are
/// the weighted Kabsch fit on the inliers (weights = the optional per-point scores, which
/// also order PROSAC sampling).
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/detail/solver_common.hpp"
#include "heatpose/robust/ransac.hpp"

namespace heatpose {

template <typename Scalar>
struct RigidRansacOptions {
  /// Inlier threshold on ||R src + t - dst|| in model units. LINEMOD depth noise is a few mm
  /// at 1 m, so 10 mm keeps good lifted keypoints while rejecting ones off the object.
  Scalar threshold = Scalar(10);
  Scalar confidence = Scalar(0.999);
  int min_iterations = 10;
  int max_iterations = 10000;
  std::uint64_t seed = 0x2545F4914F6CDD1Dull;
  bool local_optimization = true;
  bool final_refinement = true;
  Sampling sampling = Sampling::Auto;
  int min_inliers = 0;  ///< 0 = 4
};

template <typename Scalar>
struct RigidRansacResult {
  Pose<Scalar> pose;                              ///< dst = R src + t
  Eigen::Array<bool, 1, Eigen::Dynamic> inliers;  ///< for `pose`
  int num_inliers = 0;
  int iterations = 0;
  Scalar inlier_rms = 0;  ///< RMS residual over the inliers, model units
  Status status;

  explicit operator bool() const { return static_cast<bool>(status); }
  const Error& error() const { return status.error(); }
};

namespace detail {

template <typename Unused = void>  // a template so that its members compile only when used
struct RigidEstimatorT {
  using Model = Pose<double>;
  static constexpr int kMaxSampleSize = 3;
  static constexpr int kMaxModels = 1;
  const double* src = nullptr;
  const double* dst = nullptr;
  const double* weights = nullptr;
  int n = 0;

  int num_data() const { return n; }
  int sample_size() const { return 3; }
  int solve_minimal(const int* sample, Model* models) const {
    return solver_rigid_fit(src, dst, nullptr, sample, 3, false, models[0], nullptr) == RigidFitFailure::None ? 1 : 0;
  }
  double residual_squared(const Model& pose, int i) const {
    return (pose.R * Eigen::Map<const Eigen::Vector3d>(src + 3 * i) + pose.t - Eigen::Map<const Eigen::Vector3d>(dst + 3 * i))
        .squaredNorm();
  }
  bool refine(const int* indices, int count, Model& pose) const {
    Pose<double> fit;
    if (solver_rigid_fit(src, dst, weights, indices, count, false, fit, nullptr) != RigidFitFailure::None) return false;
    pose = fit;
    return true;
  }
};
using RigidEstimator = RigidEstimatorT<>;

}  // namespace detail

/// Robust rigid alignment of 3xN `points_src` onto 3xN `points_dst` (N >= 4).
/// `scores` (nullable, N values >= 0): PROSAC order and refinement weights.
template <typename DS, typename DD, typename Scalar = typename DS::Scalar>
RigidRansacResult<Scalar> solve_rigid_ransac(const Eigen::MatrixBase<DS>& points_src, const Eigen::MatrixBase<DD>& points_dst,
                                             const RigidRansacOptions<Scalar>& options = {},
                                             const Scalar* scores = nullptr) {
  HEATPOSE_ASSERT(points_src.rows() == 3 && points_dst.rows() == 3, "solve_rigid_ransac: points must be 3xN");
  HEATPOSE_ASSERT(points_src.cols() == points_dst.cols(), "solve_rigid_ransac: src and dst differ in N");
  HEATPOSE_ASSERT(options.threshold > 0, "solve_rigid_ransac: threshold must be > 0");
  RigidRansacResult<Scalar> result;
  const Eigen::Index n = points_src.cols();
  result.inliers = Eigen::Array<bool, 1, Eigen::Dynamic>::Constant(n, false);
  if (n < 4) {
    result.status = Status(ErrorCode::InvalidArgument,
                           "solve_rigid_ransac: needs at least 4 point pairs, got " + std::to_string(n));
    return result;
  }
  if (const Eigen::Index bad = detail::solver_first_nonfinite_column(points_src); bad >= 0) {
    result.status = Status(ErrorCode::InvalidArgument, "solve_rigid_ransac: src point " + std::to_string(bad) + " is not finite");
    return result;
  }
  if (const Eigen::Index bad = detail::solver_first_nonfinite_column(points_dst); bad >= 0) {
    result.status = Status(ErrorCode::InvalidArgument, "solve_rigid_ransac: dst point " + std::to_string(bad) + " is not finite");
    return result;
  }
  const detail::Matrix3Xd_ src = points_src.template cast<double>();
  const detail::Matrix3Xd_ dst = points_dst.template cast<double>();
  Eigen::VectorXd w;
  if (scores) {
    w.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      w(i) = static_cast<double>(scores[i]);
      if (!(w(i) >= 0) || !std::isfinite(w(i))) {
        result.status = Status(ErrorCode::InvalidArgument,
                               "solve_rigid_ransac: score " + std::to_string(i) + " is negative or not finite");
        return result;
      }
    }
  }
  detail::RigidEstimator est;
  est.src = src.data();
  est.dst = dst.data();
  est.weights = scores ? w.data() : nullptr;
  est.n = static_cast<int>(n);
  RansacSettings settings;
  settings.threshold = static_cast<double>(options.threshold);
  settings.confidence = static_cast<double>(options.confidence);
  settings.min_iterations = options.min_iterations;
  settings.max_iterations = options.max_iterations;
  settings.seed = options.seed;
  settings.local_optimization = options.local_optimization;
  settings.final_refinement = options.final_refinement;
  std::vector<int> ranking;
  const bool prosac = scores && options.sampling != Sampling::Uniform;
  if (prosac) {
    ranking.resize(static_cast<std::size_t>(n));
    std::iota(ranking.begin(), ranking.end(), 0);
    std::stable_sort(ranking.begin(), ranking.end(), [&w](int a, int b) { return w(a) > w(b); });
  }
  const RansacEstimate<Pose<double>> best = ransac(est, settings, prosac ? ranking.data() : nullptr);
  result.iterations = best.iterations;
  if (!best.found) {
    result.status = Status(ErrorCode::NoConsensus, "solve_rigid_ransac: no sample gave a transform in " +
                                                       std::to_string(best.iterations) +
                                                       " iterations (coincident or collinear points?)");
    return result;
  }
  const double t2 = settings.threshold * settings.threshold;
  double sum_sq = 0;
  int count = 0;
  for (int i = 0; i < est.n; ++i) {
    const double r2 = est.residual_squared(best.model, i);
    result.inliers(i) = r2 < t2;
    if (r2 < t2) {
      ++count;
      sum_sq += r2;
    }
  }
  result.pose = best.model.template cast<Scalar>();
  result.num_inliers = count;
  result.inlier_rms = static_cast<Scalar>(count > 0 ? std::sqrt(sum_sq / count) : 0.0);
  const int min_inliers = options.min_inliers > 0 ? options.min_inliers : 4;
  if (count < min_inliers) {
    result.status = Status(ErrorCode::NoConsensus, "solve_rigid_ransac: best transform has " + std::to_string(count) +
                                                       " inliers, fewer than the " + std::to_string(min_inliers) +
                                                       " required");
    return result;
  }
  result.status = Status::ok();
  return result;
}

}  // namespace heatpose
