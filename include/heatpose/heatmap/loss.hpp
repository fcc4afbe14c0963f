// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file heatmap/loss.hpp
/// `focal_heatmap_loss`: the penalty-reduced pixel-wise focal loss of CenterNet (Zhou et al.,
/// "Objects as Points", 2019, eq. 1), which the HeatNet paper trains with. For predictions
/// p in [0, 1] and targets y in [0, 1], with N the number of positives (pixels with y == 1):
///
///     L = -1/N sum_{y = 1} (1 - p)^alpha log(p)
///         -1/N sum_{y < 1} (1 - y)^beta p^alpha log(1 - p)
///
/// and, when N == 0, the negative sum alone (not divided), as the reference implementation
/// does. CenterNet clamps its sigmoid output to [1e-4, 1 - 1e-4] before the loss; `clamp`
/// does the same here (0 evaluates the formula on raw p). Accumulated in double.
/// Use it to check a training loop's loss against an independent implementation.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "heatpose/core/expected.hpp"
#include "heatpose/core/half.hpp"
#include "heatpose/core/tensor_view.hpp"

namespace heatpose {

/// Loss over two views of the same extents (any rank, any strides; pred may be float,
/// Float16 or BFloat16). Fails on an empty/null view, different extents, a NaN or a value
/// outside [0, 1], alpha or beta negative or non-finite, clamp outside [0, 0.5), and when the
/// loss is infinite (p == 0 at a positive or p == 1 at a negative with clamp == 0).
template <typename P, typename T, int Rank>
Expected<double> focal_heatmap_loss(const TensorView<P, Rank>& pred, const TensorView<T, Rank>& target,
                                    double alpha = 2, double beta = 4, double clamp = 1e-4) {
  Status status = validate_view(pred, "focal_heatmap_loss: pred");
  if (!status) return status.error();
  status = validate_view(target, "focal_heatmap_loss: target");
  if (!status) return status.error();
  for (int d = 0; d < Rank; ++d)
    if (pred.extent(d) != target.extent(d))
      return Error{ErrorCode::InvalidArgument,
                   "focal_heatmap_loss: pred and target extents differ in dimension " + std::to_string(d)};
  if (!(std::isfinite(alpha) && alpha >= 0 && std::isfinite(beta) && beta >= 0))
    return Error{ErrorCode::InvalidArgument, "focal_heatmap_loss: alpha and beta must be finite and >= 0"};
  if (!(clamp >= 0 && clamp < 0.5))
    return Error{ErrorCode::InvalidArgument, "focal_heatmap_loss: clamp must be in [0, 0.5)"};

  double positive_sum = 0, negative_sum = 0;
  long long num_positive = 0;
  const TensorIndex total = pred.size();
  for (TensorIndex flat = 0; flat < total; ++flat) {
    TensorIndex rest = flat, offset_p = 0, offset_t = 0;
    for (int d = Rank - 1; d >= 0; --d) {
      const TensorIndex i = rest % pred.extent(d);
      rest /= pred.extent(d);
      offset_p += i * pred.stride(d);
      offset_t += i * target.stride(d);
    }
    const double p_raw = static_cast<double>(load_as_float(pred.data()[offset_p]));
    const double y = static_cast<double>(load_as_float(target.data()[offset_t]));
    if (!(p_raw >= 0 && p_raw <= 1))
      return Error{ErrorCode::InvalidArgument,
                   "focal_heatmap_loss: pred element " + std::to_string(flat) + " is outside [0, 1] or NaN"};
    if (!(y >= 0 && y <= 1))
      return Error{ErrorCode::InvalidArgument,
                   "focal_heatmap_loss: target element " + std::to_string(flat) + " is outside [0, 1] or NaN"};
    const double p = std::clamp(p_raw, clamp, 1 - clamp);
    if (y == 1) {
      ++num_positive;
      positive_sum += std::pow(1 - p, alpha) * std::log(p);
    } else {
      negative_sum += std::pow(1 - y, beta) * std::pow(p, alpha) * std::log1p(-p);
    }
  }
  const double loss =
      num_positive == 0 ? -negative_sum : -(positive_sum + negative_sum) / static_cast<double>(num_positive);
  if (!std::isfinite(loss))
    return Error{ErrorCode::Degenerate,
                 "focal_heatmap_loss: infinite loss (p = 0 at a positive or p = 1 at a negative); use clamp > 0"};
  return loss;
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// float predictions against float targets, [K, H, W] and [N, K, H, W], compiled once into
/// heatpose_compiled (src/); user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_LOSS_RANK(EXTERN, R)                                                                     \
  EXTERN template Expected<double> focal_heatmap_loss(const TensorView<const float, R>&, const TensorView<float, R>&, \
                                                      double, double, double);                                        \
  EXTERN template Expected<double> focal_heatmap_loss(const TensorView<const float, R>&,                              \
                                                      const TensorView<const float, R>&, double, double, double);
#define HEATPOSE_INSTANTIATE_LOSS(EXTERN)   \
  HEATPOSE_INSTANTIATE_LOSS_RANK(EXTERN, 3) \
  HEATPOSE_INSTANTIATE_LOSS_RANK(EXTERN, 4)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_LOSS(extern)
#endif

}  // namespace heatpose
