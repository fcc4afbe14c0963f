// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/recall.hpp
/// From per-pose errors to scores: accuracy at a threshold, recall curves over thresholds,
/// BOP's average recall, and the area under the accuracy-threshold curve as PoseCNN /
/// YCB-Video compute it (VOCap).
///
/// Every function takes the errors of all evaluated instances. A missing or failed
/// estimate should be passed as +infinity (it then counts as wrong everywhere); NaN is
/// treated the same way. Negative errors are an InvalidArgument error.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "heatpose/core/expected.hpp"

namespace heatpose {

namespace detail {

/// Checks the errors and returns them sorted ascending with NaN replaced by +inf.
template <typename Scalar>
Expected<std::vector<Scalar>> sorted_metric_errors(const std::vector<Scalar>& errors, const char* function) {
  if (errors.empty()) return Error{ErrorCode::InvalidArgument, std::string(function) + ": no errors given"};
  std::vector<Scalar> sorted(errors);
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (std::isnan(sorted[i])) sorted[i] = std::numeric_limits<Scalar>::infinity();
    if (sorted[i] < Scalar(0))
      return Error{ErrorCode::InvalidArgument, std::string(function) + ": error " + std::to_string(i) +
                                                   " is negative (" + std::to_string(errors[i]) + ")"};
  }
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

}  // namespace detail

/// The fraction of errors strictly below `threshold` (the LINEMOD / BOP convention:
/// ADD < 0.1 d, proj < 5 px, MSSD < th). Errors (InvalidArgument): no errors, a negative
/// error, a NaN threshold.
template <typename Scalar>
Expected<double> accuracy(const std::vector<Scalar>& errors, Scalar threshold) {
  if (std::isnan(threshold)) return Error{ErrorCode::InvalidArgument, "accuracy: the threshold is NaN"};
  std::size_t correct = 0;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (errors[i] < Scalar(0))
      return Error{ErrorCode::InvalidArgument, "accuracy: error " + std::to_string(i) + " is negative"};
    correct += errors[i] < threshold ? 1u : 0u;  // NaN compares false: wrong
  }
  if (errors.empty()) return Error{ErrorCode::InvalidArgument, "accuracy: no errors given"};
  return static_cast<double>(correct) / static_cast<double>(errors.size());
}

/// One point of a recall curve.
template <typename Scalar>
struct RecallPoint {
  Scalar threshold;
  double recall;  ///< fraction of errors < threshold
};

/// The recall (fraction of errors < threshold) at each threshold, in the order given; the
/// thresholds need not be sorted. O((N + T) log N). Errors: as accuracy().
template <typename Scalar>
Expected<std::vector<RecallPoint<Scalar>>> recall_curve(const std::vector<Scalar>& errors,
                                                        const std::vector<Scalar>& thresholds) {
  auto sorted = detail::sorted_metric_errors(errors, "recall_curve");
  if (!sorted) return sorted.error();
  std::vector<RecallPoint<Scalar>> curve;
  curve.reserve(thresholds.size());
  const double n = static_cast<double>(sorted->size());
  for (Scalar th : thresholds) {
    if (std::isnan(th)) return Error{ErrorCode::InvalidArgument, "recall_curve: a threshold is NaN"};
    const auto below = std::lower_bound(sorted->begin(), sorted->end(), th) - sorted->begin();
    curve.push_back({th, static_cast<double>(below) / n});
  }
  return curve;
}

/// `count` thresholds evenly spaced over [first, last] (both included; count >= 2, or 1
/// giving {first}).
template <typename Scalar>
std::vector<Scalar> linear_thresholds(Scalar first, Scalar last, int count) {
  std::vector<Scalar> th;
  for (int k = 0; k < count; ++k)
    th.push_back(count == 1 ? first : first + (last - first) * static_cast<Scalar>(k) / static_cast<Scalar>(count - 1));
  return th;
}

/// The mean recall over `thresholds` (BOP19's AR_MSSD / AR_MSPD for one error type:
/// the thresholds from bop_mssd_thresholds / bop_mspd_thresholds). Errors: as
/// recall_curve, and no thresholds.
template <typename Scalar>
Expected<double> average_recall(const std::vector<Scalar>& errors, const std::vector<Scalar>& thresholds) {
  if (thresholds.empty()) return Error{ErrorCode::InvalidArgument, "average_recall: no thresholds given"};
  auto curve = recall_curve(errors, thresholds);
  if (!curve) return curve.error();
  double sum = 0;
  for (const RecallPoint<Scalar>& p : *curve) sum += p.recall;
  return sum / static_cast<double>(curve->size());
}

/// The area under the accuracy-threshold curve over [0, max_threshold], normalised to
/// [0, 1], exactly as PoseCNN's YCB_Video_toolbox (VOCap, also used by DenseFusion, PVN3D,
/// FFB6D) computes the "ADD(-S) AUC": errors > max_threshold are dropped, the rest sorted
/// d_1 <= ... <= d_m with accuracy a_k = k / n (n counts ALL errors), and
///
///     AUC = 1/max_threshold * [ sum_k (d_k - d_{k-1}) a_k + (max_threshold - d_m) a_m ],
///
/// d_0 = 0, skipping zero-width steps. Note the step a_k is credited from d_{k-1} on (not
/// from d_k, as the exact area under the empirical curve would), so VOCap exceeds the exact
/// area by up to 1/n; we keep PoseCNN's formula so numbers match published tables. The
/// YCB-Video setting is max_threshold = 0.1 m; in millimetres pass 100.
/// Errors (InvalidArgument): no errors, a negative error, max_threshold not > 0.
template <typename Scalar>
Expected<double> vocap_auc(const std::vector<Scalar>& errors, Scalar max_threshold) {
  if (!(max_threshold > Scalar(0)) || !std::isfinite(max_threshold))
    return Error{ErrorCode::InvalidArgument, "vocap_auc: max_threshold must be finite and > 0"};
  auto sorted = detail::sorted_metric_errors(errors, "vocap_auc");
  if (!sorted) return sorted.error();
  const double n = static_cast<double>(sorted->size());
  const double top = static_cast<double>(max_threshold);
  double area = 0, previous = 0, last_accuracy = 0;
  std::size_t k = 0;
  for (; k < sorted->size(); ++k) {
    const double d = static_cast<double>((*sorted)[k]);
    if (d > top) break;  // PoseCNN: D(D > max) = inf, then dropped
    const double a = static_cast<double>(k + 1) / n;
    area += (d - previous) * a;  // zero-width steps add nothing, as skipping them does
    previous = d;
    last_accuracy = a;
  }
  area += (top - previous) * last_accuracy;
  return area / top;
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_RECALL(EXTERN, S)                                                                      \
  EXTERN template Expected<double> accuracy(const std::vector<S>&, S);                                              \
  EXTERN template Expected<std::vector<RecallPoint<S>>> recall_curve(const std::vector<S>&, const std::vector<S>&); \
  EXTERN template std::vector<S> linear_thresholds(S, S, int);                                                      \
  EXTERN template Expected<double> average_recall(const std::vector<S>&, const std::vector<S>&);                    \
  EXTERN template Expected<double> vocap_auc(const std::vector<S>&, S);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_RECALL(extern, float)
HEATPOSE_INSTANTIATE_RECALL(extern, double)
#endif

}  // namespace heatpose
