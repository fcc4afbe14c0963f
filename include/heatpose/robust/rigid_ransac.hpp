// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file robust/rigid_ransac.hpp
/// `solve_rigid_ransac`: robust 3D-3D alignment dst ~= R src + t (e.g. object keypoints vs
/// keypoints lifted with a depth map: the result is cam_T_obj) through the generic engine of
/// robust/ransac.hpp. Hypotheses from Kabsch on 3 points; MSAC on the Euclidean residual
/// ||R src_i + t - dst_i|| (model units); local optimisation and the final refinement are
/// the weighted Kabsch fit on the inliers (weights = the optional per-point scores, which
/// also order PROSAC sampling).
#pragma once

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/core/detail/correspondences.hpp"
#include "heatpose/robust/estimators/rigid_transform.hpp"
#include "heatpose/robust/ransac.hpp"

namespace heatpose {

/// Robust rigid alignment's options: the engine's (shared by every estimator) and the
/// inlier threshold in model units.
template <typename Scalar>
struct RigidRansacOptions {
  RansacOptions<Scalar> ransac;
  /// Inlier threshold on ||R src + t - dst|| in model units. LINEMOD depth noise is a few mm
  /// at 1 m, so 10 mm keeps good lifted keypoints while rejecting ones off the object.
  Scalar threshold = Scalar(10);

  /// InvalidArgument naming the option (prefixed by `who`) when one is out of range.
  Status validate(const char* who) const {
    if (const Status s = ransac.validate(who); !s) return s;
    if (!(threshold > 0) || !std::isfinite(static_cast<double>(threshold)))
      return Status(ErrorCode::InvalidArgument, std::string(who) + ": threshold must be finite and > 0");
    return Status::ok();
  }
};
using RigidRansacOptionsF = RigidRansacOptions<float>;
using RigidRansacOptionsD = RigidRansacOptions<double>;

template <typename Scalar>
struct RigidRansacResult : RansacStatus<RigidRansacResult<Scalar>> {
  Pose<Scalar> pose;   ///< dst_T_src: dst = R src + t
  InlierMask inliers;  ///< per pair: residual < threshold for `pose`
  int num_inliers = 0;
  int iterations = 0;
  Scalar inlier_rms = 0;  ///< RMS residual over the inliers, model units
};
using RigidRansacResultF = RigidRansacResult<float>;
using RigidRansacResultD = RigidRansacResult<double>;

/// Robust rigid alignment of 3xN `points_src` onto 3xN `points_dst` (N >= 4).
/// `scores` (nullable, N values >= 0): PROSAC order and refinement weights.
template <typename DS, typename DD, typename Scalar = typename DS::Scalar>
RigidRansacResult<Scalar> solve_rigid_ransac(const Eigen::MatrixBase<DS>& points_src,
                                             const Eigen::MatrixBase<DD>& points_dst,
                                             const RigidRansacOptions<Scalar>& options = {},
                                             const Scalar* scores = nullptr) {
  RigidRansacResult<Scalar> result;
  const Eigen::Index n = points_src.cols();
  result.inliers = InlierMask::Constant(n, false);
  if (Status s = options.validate("solve_rigid_ransac"); !s) return result.fail(std::move(s));
  if (points_src.rows() != 3 || points_dst.rows() != 3 || points_dst.cols() != n)
    return result.fail(
        Status(ErrorCode::InvalidArgument, "solve_rigid_ransac: points_src and points_dst must both be 3xN"));
  if (n < 4)
    return result.fail(Status(ErrorCode::InvalidArgument,
                              "solve_rigid_ransac: needs at least 4 point pairs, got " + std::to_string(n)));
  if (const Eigen::Index bad = detail::first_nonfinite_column(points_src); bad >= 0)
    return result.fail(
        Status(ErrorCode::InvalidArgument, "solve_rigid_ransac: src point " + std::to_string(bad) + " is not finite"));
  if (const Eigen::Index bad = detail::first_nonfinite_column(points_dst); bad >= 0)
    return result.fail(
        Status(ErrorCode::InvalidArgument, "solve_rigid_ransac: dst point " + std::to_string(bad) + " is not finite"));
  const detail::Matrix3Xd_ src = points_src.template cast<double>();
  const detail::Matrix3Xd_ dst = points_dst.template cast<double>();
  std::vector<double> w;
  if (scores) {
    w.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      w[static_cast<std::size_t>(i)] = static_cast<double>(scores[i]);
      if (!(w[static_cast<std::size_t>(i)] >= 0) || !std::isfinite(w[static_cast<std::size_t>(i)]))
        return result.fail(Status(ErrorCode::InvalidArgument,
                                  "solve_rigid_ransac: score " + std::to_string(i) + " is negative or not finite"));
    }
  }
  RigidTransformEstimator est;
  est.src = src.data();
  est.dst = dst.data();
  est.weights = scores ? w.data() : nullptr;
  est.n = static_cast<int>(n);
  const double threshold = static_cast<double>(options.threshold);
  const RansacResult<Pose<double>> best = ransac_scored(est, options.ransac, threshold, est.weights);
  result.iterations = best.iterations;
  const int min_inliers = options.ransac.min_inliers > 0 ? options.ransac.min_inliers : 4;
  InlierStats stats;
  const Status accepted =
      ransac_accept(est, best, threshold, min_inliers,
                    {"solve_rigid_ransac", "transform", "(model units)", "coincident or collinear points?"},
                    result.pose, result.inliers, stats);
  result.num_inliers = stats.count;
  result.inlier_rms = static_cast<Scalar>(stats.rms);
  if (!accepted) return result.fail(accepted);
  result.status = Status::ok();
  return result;
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_RIGID_RANSAC(EXTERN, S)                 \
  EXTERN template RigidRansacResult<S> solve_rigid_ransac(           \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const RigidRansacOptions<S>&, const S*);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_RIGID_RANSAC(extern, float)
HEATPOSE_INSTANTIATE_RIGID_RANSAC(extern, double)
#endif

}  // namespace heatpose
