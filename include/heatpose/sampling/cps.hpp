// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file sampling/cps.hpp
/// Curvature point sampling (CPS): keypoints where the surface bends, as proposed by the
/// heatmap paper ("6D Pose Estimation via Keypoint Heatmap Regression with RGB-D Residual
/// Neural Networks"). Three documented modes (`CpsMode`):
///
///  - `TopK` (the paper's text): score_i = sigma_i * ||p_i - centroid||, the k highest
///    (ties by index). Tends to pile keypoints on one sharp edge, the weakness the paper reports.
///  - `Separated`: the same score, greedily accepted in descending order only if at least
///    `min_separation` away from every accepted pick (non-maximum suppression). If fewer than
///    k survive, the separation is halved and the scan restarts (up to 30 times, then 0;
///    the separation used is reported in CpsResult).
///  - `WeightedFps` (what the authors' public code does): sigma min-max normalised to [0, 1],
///    histogram-equalised over 256 bins into weights w_i = CDF(bin_i) in (0, 1]; then FPS
///    where each point's distance to the picked set is multiplied by w_i, starting from
///    argmax_i ||p_i - mean|| * w_i.
///
/// sigma is the surface variation of sampling/curvature.hpp (knn nearest points).
#pragma once

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/expected.hpp"
#include "heatpose/sampling/detail/fps_kernel.hpp"
#include "heatpose/sampling/curvature.hpp"
#include "heatpose/sampling/fps.hpp"
#include "heatpose/spatial/points.hpp"

namespace heatpose {

enum class CpsMode { TopK, Separated, WeightedFps };

struct CpsOptions {
  CpsMode mode = CpsMode::WeightedFps;
  int knn = 30;  ///< neighbourhood size for the curvature
  /// Separated mode: minimum distance between picks in model units; <= 0 picks
  /// 0.5 * diameter / sqrt(k) (about the spacing of k points spread over the object).
  double min_separation = 0;
};

template <typename Scalar>
struct CpsResult {
  std::vector<Eigen::Index> indices;                   ///< in pick order
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> curvature;  ///< sigma of every point
  std::vector<Scalar> scores;                          ///< the score that selected each pick
  double min_separation_used = 0;                      ///< Separated mode only
};

namespace detail {

/// Histogram-equalised weights of min-max normalised values: w_i = CDF(bin_i), 256 bins.
/// All w_i lie in (0, 1]; constant input gives all ones.
template <typename Scalar>
Eigen::Array<Scalar, Eigen::Dynamic, 1> equalized_weights(const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& values) {
  const Eigen::Index n = values.size();
  Eigen::Array<Scalar, Eigen::Dynamic, 1> w = Eigen::Array<Scalar, Eigen::Dynamic, 1>::Ones(n);
  const double lo = static_cast<double>(values.minCoeff()), hi = static_cast<double>(values.maxCoeff());
  if (!(hi > lo)) return w;
  std::vector<int> bins(static_cast<std::size_t>(n));
  std::vector<double> cdf(256, 0.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = (static_cast<double>(values[i]) - lo) / (hi - lo);
    const int b = std::min(255, std::max(0, static_cast<int>(t * 256.0)));
    bins[static_cast<std::size_t>(i)] = b;
    cdf[static_cast<std::size_t>(b)] += 1;
  }
  for (std::size_t b = 1; b < 256; ++b) cdf[b] += cdf[b - 1];
  for (Eigen::Index i = 0; i < n; ++i)
    w[i] =
        static_cast<Scalar>(cdf[static_cast<std::size_t>(bins[static_cast<std::size_t>(i)])] / static_cast<double>(n));
  return w;
}

}  // namespace detail

/// CPS with scores and curvature (see the file comment). Errors (InvalidArgument): no
/// points, k > N, k < 0, non-finite points, knn < 3.
template <typename Derived>
Expected<CpsResult<typename Derived::Scalar>> curvature_point_sampling_with_scores(
    const Eigen::MatrixBase<Derived>& points_in, Eigen::Index k, const CpsOptions& options = CpsOptions()) {
  using Scalar = typename Derived::Scalar;
  Eigen::Matrix<Scalar, 3, 1> box_lo, box_hi;
  const Status valid = detail::validate_sampling_input(points_in, k, "curvature_point_sampling", &box_lo, &box_hi);
  if (!valid) return valid.error();
  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> points = points_in;
  const Eigen::Index n = points.cols();
  auto curvature = point_curvature<Scalar>(points, options.knn, nullptr);
  if (!curvature) return curvature.error();
  CpsResult<Scalar> result;
  result.curvature = std::move(*curvature);
  if (k == 0) return result;
  const Eigen::Matrix<Scalar, 3, 1> mean = centroid(points);

  if (options.mode == CpsMode::WeightedFps) {
    const Eigen::Array<Scalar, Eigen::Dynamic, 1> w = detail::equalized_weights(result.curvature);
    const Eigen::Array<Scalar, Eigen::Dynamic, 1> w2 = w.square();
    // Virtual seed at the mean: the first pick maximises ||p - mean|| * w.
    detail::FpsScratch<Scalar> scratch;
    detail::farthest_point_kernel<Scalar>(points, mean, &w2, -1, /*keep_seed=*/false, k, result.indices, result.scores,
                                          scratch, box_lo, box_hi);
    return result;
  }

  std::vector<Scalar> score(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    score[static_cast<std::size_t>(i)] = result.curvature[i] * (points.col(i) - mean).norm();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index(0));
  std::stable_sort(order.begin(), order.end(), [&score](Eigen::Index a, Eigen::Index b) {
    return score[static_cast<std::size_t>(a)] > score[static_cast<std::size_t>(b)];
  });
  if (options.mode == CpsMode::TopK) {
    result.indices.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k));
  } else {
    double separation = options.min_separation > 0
                            ? options.min_separation
                            : 0.5 * static_cast<double>(point_diameter(points)) / std::sqrt(static_cast<double>(k));
    for (int attempt = 0;; ++attempt) {
      result.indices.clear();
      const double sep2 = separation * separation;
      for (const Eigen::Index i : order) {
        bool far_enough = true;
        for (const Eigen::Index j : result.indices) {
          if (static_cast<double>((points.col(i) - points.col(j)).squaredNorm()) < sep2) {
            far_enough = false;
            break;
          }
        }
        if (far_enough) result.indices.push_back(i);
        if (static_cast<Eigen::Index>(result.indices.size()) == k) break;
      }
      // Terminates: at separation 0 every point is accepted and k <= N.
      if (static_cast<Eigen::Index>(result.indices.size()) == k) break;
      separation = attempt < 30 ? separation * 0.5 : 0.0;  // 30 halvings, then no constraint
    }
    result.min_separation_used = separation;
  }
  for (const Eigen::Index i : result.indices) result.scores.push_back(score[static_cast<std::size_t>(i)]);
  return result;
}

/// CPS: the indices of k points of `points` (3xN, any Eigen expression), in pick order.
template <typename Derived>
Expected<std::vector<Eigen::Index>> curvature_point_sampling(const Eigen::MatrixBase<Derived>& points, Eigen::Index k,
                                                             const CpsOptions& options = CpsOptions()) {
  auto result = curvature_point_sampling_with_scores(points, k, options);
  if (!result) return result.error();
  return std::move(result->indices);
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_CPS(EXTERN, S)                                                            \
  EXTERN template Expected<CpsResult<S>> curvature_point_sampling_with_scores(                         \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, Eigen::Index, const CpsOptions&); \
  EXTERN template Expected<std::vector<Eigen::Index>> curvature_point_sampling(                        \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, Eigen::Index, const CpsOptions&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_CPS(extern, float)
HEATPOSE_INSTANTIATE_CPS(extern, double)
#endif

}  // namespace heatpose
