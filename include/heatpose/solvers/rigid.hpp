// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file solvers/rigid.hpp
/// Weighted 3D-3D alignment: the rigid (Kabsch) or similarity (Umeyama) transform that best
/// maps src onto dst in the weighted least-squares sense,
///
///     min_{R, t, s} sum_i w_i || dst_i - (s R src_i + t) ||^2,   R in SO(3), s > 0
///
/// solved in closed form from the SVD of the weighted cross-covariance
/// H = sum_i w_i (dst_i - dst_bar)(src_i - src_bar)^T = U S V^T: R = U diag(1, 1, d) V^T with
/// d = sign(det(U V^T)) (Umeyama, "Least-squares estimation of transformation parameters
/// between two point patterns", PAMI 1991), s = tr(S diag(1, 1, d)) / sum_i w_i ||src_i -
/// src_bar||^2. For keypoints lifted with a depth map (src = object, dst = camera) the result
/// is cam_T_obj. Computed in double.
#pragma once

#include <string>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/solvers/detail/common.hpp"

namespace heatpose {

/// dst = scale * R * src + t.
template <typename Scalar>
struct SimilarityTransform {
  Pose<Scalar> pose;
  Scalar scale = 1;
};

namespace detail {
namespace solver {

template <typename DS, typename DD, typename DW>
Expected<SimilarityTransform<double>> align(const char* who, const Eigen::MatrixBase<DS>& src,
                                            const Eigen::MatrixBase<DD>& dst, const DW* weights, bool with_scale) {
  const std::string name(who);
  if (src.rows() != 3 || dst.rows() != 3) return Error{ErrorCode::InvalidArgument, name + ": src and dst must be 3xN"};
  if (src.cols() != dst.cols())
    return Error{ErrorCode::InvalidArgument, name + ": " + std::to_string(src.cols()) + " src points but " +
                                                 std::to_string(dst.cols()) + " dst points"};
  if (src.cols() < 3)
    return Error{ErrorCode::InvalidArgument,
                 name + ": needs at least 3 point pairs, got " + std::to_string(src.cols())};
  if (const Eigen::Index bad = first_nonfinite_column(src); bad >= 0)
    return Error{ErrorCode::InvalidArgument, name + ": src point " + std::to_string(bad) + " is not finite"};
  if (const Eigen::Index bad = first_nonfinite_column(dst); bad >= 0)
    return Error{ErrorCode::InvalidArgument, name + ": dst point " + std::to_string(bad) + " is not finite"};
  const Matrix3Xd_ s = src.template cast<double>();
  const Matrix3Xd_ d = dst.template cast<double>();
  Eigen::VectorXd w;
  if (weights) {
    if (weights->size() != src.cols())
      return Error{ErrorCode::InvalidArgument, name + ": " + std::to_string(weights->size()) + " weights for " +
                                                   std::to_string(src.cols()) + " point pairs"};
    w = weights->template cast<double>();
    if (!w.allFinite() || (w.array() < 0).any())
      return Error{ErrorCode::InvalidArgument, name + ": weights must be finite and >= 0"};
  }
  SimilarityTransform<double> out;
  const RigidFitFailure f = solver::rigid_fit(s.data(), d.data(), weights ? w.data() : nullptr, nullptr,
                                              static_cast<int>(s.cols()), with_scale, out.pose, &out.scale);
  if (f == RigidFitFailure::NonPositiveWeights) return Error{ErrorCode::InvalidArgument, name + ": " + to_string(f)};
  if (f != RigidFitFailure::None) return Error{ErrorCode::Degenerate, name + ": " + to_string(f)};
  return out;
}

}  // namespace solver
}  // namespace detail

/// The weighted rigid fit on raw doubles, the form RANSAC's hypotheses and refits use (no
/// checks, no allocation): min sum_k w_i ||dst_i - (R src_i + t)||^2 over the `count` pairs
/// i = indices[k] (null: the first `count`) of 3xN column-major `src`, `dst`; `weights`
/// (null: all 1) are indexed by pair. False, with `pose` untouched, for fewer than 3 pairs,
/// coincident or collinear points, or weights that are negative or sum to 0.
HEATPOSE_COMPILE_ON_USE
bool kabsch_fit(const double* src, const double* dst, const double* weights, const int* indices, int count,
                Pose<double>& pose) {
  Pose<double> fit;
  if (detail::solver::rigid_fit(src, dst, weights, indices, count, false, fit, nullptr) !=
      detail::solver::RigidFitFailure::None)
    return false;
  pose = fit;
  return true;
}

/// Rigid alignment dst ~= R src + t (3xN each, N >= 3, not collinear). Degenerate for
/// coincident or collinear points; InvalidArgument for non-finite input.
template <typename DS, typename DD>
Expected<Pose<typename DS::Scalar>> kabsch(const Eigen::MatrixBase<DS>& points_src,
                                           const Eigen::MatrixBase<DD>& points_dst) {
  using Scalar = typename DS::Scalar;
  const auto r = detail::solver::align<DS, DD, Eigen::VectorXd>("kabsch", points_src, points_dst, nullptr, false);
  if (!r) return r.error();
  return r->pose.template cast<Scalar>();
}

/// Weighted rigid alignment; `weights`: N values >= 0 with a positive sum.
template <typename DS, typename DD, typename DW>
Expected<Pose<typename DS::Scalar>> kabsch(const Eigen::MatrixBase<DS>& points_src,
                                           const Eigen::MatrixBase<DD>& points_dst,
                                           const Eigen::MatrixBase<DW>& weights) {
  using Scalar = typename DS::Scalar;
  Eigen::VectorXd w(weights.size());
  for (Eigen::Index i = 0; i < weights.size(); ++i) w(i) = static_cast<double>(weights(i));
  const auto r = detail::solver::align("kabsch", points_src, points_dst, &w, false);
  if (!r) return r.error();
  return r->pose.template cast<Scalar>();
}

/// Similarity (with_scale = true) or rigid alignment dst ~= s R src + t, optionally weighted
/// (`weights` null = all 1). Call it qualified (`heatpose::umeyama`): on Eigen arguments,
/// argument-dependent lookup also finds `Eigen::umeyama`.
template <typename DS, typename DD>
Expected<SimilarityTransform<typename DS::Scalar>> umeyama(
    const Eigen::MatrixBase<DS>& points_src, const Eigen::MatrixBase<DD>& points_dst, bool with_scale = true,
    const Eigen::Matrix<typename DS::Scalar, Eigen::Dynamic, 1>* weights = nullptr) {
  using Scalar = typename DS::Scalar;
  Eigen::VectorXd w;
  if (weights) w = weights->template cast<double>();
  const auto r = detail::solver::align("umeyama", points_src, points_dst, weights ? &w : nullptr, with_scale);
  if (!r) return r.error();
  SimilarityTransform<Scalar> out;
  out.pose = r->pose.template cast<Scalar>();
  out.scale = static_cast<Scalar>(r->scale);
  return out;
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_RIGID(EXTERN, S)                                                              \
  EXTERN template Expected<Pose<S>> kabsch(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&,  \
                                           const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&); \
  EXTERN template Expected<Pose<S>> kabsch(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&,  \
                                           const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&,  \
                                           const Eigen::MatrixBase<Eigen::Matrix<S, Eigen::Dynamic, 1>>&); \
  EXTERN template Expected<SimilarityTransform<S>> umeyama(                                                \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&,                                       \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, bool,                                 \
      const Eigen::Matrix<S, Eigen::Dynamic, 1>*);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_RIGID(extern, float)
HEATPOSE_INSTANTIATE_RIGID(extern, double)
#endif

}  // namespace heatpose
