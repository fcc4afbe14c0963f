// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/bop_evaluation.hpp
/// Dataset-level BOP19 scoring, the rules of bop_toolkit's eval_calc_errors /
/// eval_calc_scores / eval_bop19_pose reproduced exactly (per-pose errors: metrics/bop.hpp,
/// metrics/vsd.hpp):
///
///  1. **Targets** (test_targets_bop19.json): (scene, image, object, inst_count). Per target
///     only the inst_count highest-scored estimates count (stable sort: equal scores keep file
///     order), each scored against every ground truth of its object in the image.
///  2. **Valid ground truths** per image: with visib_gt_min < 0 (BOP19's default) the
///     inst_count most visible instances of each target object (visib_fract descending,
///     ties to the lower gt_id); with visib_gt_min >= 0 the target objects' instances with
///     visib_fract >= visib_gt_min. Others are neither matched nor counted.
///  3. **Normalised errors**, compared with `e < th` (strict): MSSD e / diameter, MSPD
///     e * 640 / image_width, VSD as is (its taus already apply to distances / diameter),
///     ADD(-S) e / diameter.
///  4. **Matching** per (image, object), estimates in score order: each takes the unmatched
///     valid ground truth with the lowest error strictly below th (ties: lower gt_id).
///     Localisation has no false positives.
///  5. **Recall** per (tau, th), pooled over the dataset: matched valid ground truths / valid
///     ground truths. AR_type = numpy.mean of the recalls (VSD: 10 taus x 10 thresholds,
///     tau-major; MSSD, MSPD: 10), BOP19 AR = mean(AR_VSD, AR_MSSD, AR_MSPD). Means use
///     numpy's pairwise summation, so the numbers are bop_toolkit's to the last bit.
/// Thresholds: bop19_correct_thresholds() = numpy.arange(0.05, 0.51, 0.05) (0.3, not 0.05 * 6),
/// bop19_mspd_thresholds() = 5, 10, ..., 50 px.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "heatpose/core/expected.hpp"
#include "heatpose/metrics/vsd.hpp"
#if HEATPOSE_COMPILED_LIBRARY  // the estimates compiled mode instantiates the selection for
#include "heatpose/metrics/bop_results.hpp"
#endif

namespace heatpose {

/// BOP19's correctness thresholds for MSSD and VSD (fractions of the diameter, resp. VSD
/// values): numpy.arange(0.05, 0.51, 0.05), bit for bit.
inline std::vector<double> bop19_correct_thresholds() { return numpy_arange(0.05, 0.51, 0.05); }

/// BOP19's MSPD thresholds, px at a 640 px wide image: numpy.arange(5, 51, 5).
inline std::vector<double> bop19_mspd_thresholds() { return numpy_arange(5.0, 51.0, 5.0); }

/// numpy.mean of a float64 vector: numpy's pairwise summation (blocks of 8 up to 128
/// values, halves rounded to a multiple of 8 above), divided by n. NaN for an empty vector.
inline double numpy_mean(const std::vector<double>& values);

namespace detail {
inline double numpy_pairwise_sum(const double* a, std::size_t n) {
  if (n < 8) {
    double s = 0;  // numpy starts from -0.0; the sign of a zero sum does not matter for a mean
    for (std::size_t i = 0; i < n; ++i) s += a[i];
    return s;
  }
  if (n <= 128) {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    std::size_t i = 8;
    for (; i < n - n % 8; i += 8)
      for (int j = 0; j < 8; ++j) r[j] += a[i + static_cast<std::size_t>(j)];
    double s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) s += a[i];
    return s;
  }
  std::size_t half = n / 2;
  half -= half % 8;
  return numpy_pairwise_sum(a, half) + numpy_pairwise_sum(a + half, n - half);
}
}  // namespace detail

inline double numpy_mean(const std::vector<double>& values) {
  if (values.empty()) return std::nan("");
  return detail::numpy_pairwise_sum(values.data(), values.size()) / static_cast<double>(values.size());
}

/// One entry of test_targets_bop19.json.
struct BopTarget {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  int inst_count = 1;
};

/// One ground-truth instance of an image (scene_gt.json + scene_gt_info.json); its gt_id is
/// its index in the image's list.
struct BopGroundTruth {
  int obj_id = 0;
  double visib_fract = 1;
};

/// The ground truths of every image: (scene_id, im_id) -> instances in gt_id order.
using BopGroundTruths = std::map<std::pair<int, int>, std::vector<BopGroundTruth>>;

/// One kept estimate's normalised errors against the ground truths of its object in its
/// image: errors[i] = (gt_id, values); values has one entry per tau for VSD, one otherwise.
struct BopErrorRecord {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  int est_id = 0;  ///< index among the estimates of (scene, image, object), file order
  double score = 0;
  std::vector<std::pair<int, std::vector<double>>> errors;
};

/// Which estimates a BOP19 evaluation scores: for each target, the indices into `estimates`
/// (each any type with scene_id, im_id, obj_id and score, e.g. BopEstimate) of its
/// inst_count best-scored estimates, best first (stable), with their est_id.
template <typename Estimate>
std::vector<std::pair<std::size_t, int>> bop_select_estimates(const std::vector<BopTarget>& targets,
                                                              const std::vector<Estimate>& estimates) {
  std::map<std::tuple<int, int, int>, std::vector<std::pair<std::size_t, int>>> groups;  // (index, est_id)
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    auto& g = groups[{estimates[i].scene_id, estimates[i].im_id, estimates[i].obj_id}];
    g.emplace_back(i, static_cast<int>(g.size()));
  }
  std::vector<std::pair<std::size_t, int>> kept;
  for (const BopTarget& t : targets) {
    auto it = groups.find({t.scene_id, t.im_id, t.obj_id});
    if (it == groups.end()) continue;
    std::vector<std::pair<std::size_t, int>> g = it->second;
    std::stable_sort(g.begin(), g.end(),
                     [&](const auto& a, const auto& b) { return estimates[a.first].score > estimates[b.first].score; });
    const std::size_t n = std::min(g.size(), static_cast<std::size_t>(std::max(t.inst_count, 0)));
    kept.insert(kept.end(), g.begin(), g.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return kept;
}

/// The valid ground truths of one image (step 2 of the file comment): `targets` are the
/// image's (object, inst_count) pairs.
inline std::vector<bool> bop_valid_ground_truths(const std::vector<BopGroundTruth>& gts,
                                                 const std::map<int, int>& inst_count_by_object, double visib_gt_min) {
  std::vector<bool> valid(gts.size(), false);
  if (visib_gt_min >= 0) {
    for (std::size_t i = 0; i < gts.size(); ++i)
      valid[i] = inst_count_by_object.count(gts[i].obj_id) > 0 && gts[i].visib_fract >= visib_gt_min;
    return valid;
  }
  std::vector<std::size_t> order(gts.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return gts[a].visib_fract > gts[b].visib_fract; });
  std::map<int, int> to_add = inst_count_by_object;
  for (const std::size_t i : order) {
    auto it = to_add.find(gts[i].obj_id);
    if (it != to_add.end() && it->second > 0) {
      valid[i] = true;
      --it->second;
    }
  }
  return valid;
}

/// Recalls of one error type: recalls[v][k] for error value v (VSD: tau index; else 0) and
/// threshold k, with the AR over all of them.
struct BopRecalls {
  std::vector<std::vector<double>> recalls;
  int num_targets = 0;  ///< valid ground truths counted
  double average_recall = 0;
};

/// Valid ground truths and score-sorted record groups, checked: what matching needs.
struct BopMatchingInput {
  std::map<std::pair<int, int>, std::vector<bool>> valid;  ///< per image, per gt_id
  std::map<std::tuple<int, int, int>, std::vector<std::size_t>>
      groups;  ///< (scene, im, obj) -> record indices, best score first
  int num_targets = 0;
};

namespace detail {

template <typename Records>
Expected<BopMatchingInput> bop_prepare(const std::vector<BopTarget>& targets, const BopGroundTruths& ground_truths,
                                       const Records& records, int values_per_error, double visib_gt_min,
                                       const char* who) {
  const std::string name(who);
  if (values_per_error < 1) return Error{ErrorCode::InvalidArgument, name + ": values_per_error must be >= 1"};
  if (std::isnan(visib_gt_min)) return Error{ErrorCode::InvalidArgument, name + ": visib_gt_min is NaN"};
  std::map<std::pair<int, int>, std::map<int, int>> image_targets;
  for (const BopTarget& t : targets) image_targets[{t.scene_id, t.im_id}][t.obj_id] = t.inst_count;  // last wins
  BopMatchingInput in;
  static const std::vector<BopGroundTruth> no_gts;
  for (const auto& [image, objects] : image_targets) {
    const auto gts_it = ground_truths.find(image);
    std::vector<bool> v =
        bop_valid_ground_truths(gts_it != ground_truths.end() ? gts_it->second : no_gts, objects, visib_gt_min);
    for (const bool b : v) in.num_targets += b ? 1 : 0;
    in.valid.emplace(image, std::move(v));
  }
  for (std::size_t i = 0; i < records.size(); ++i) {
    const BopErrorRecord& r = records[i];
    const auto image = std::make_pair(r.scene_id, r.im_id);
    const auto it = image_targets.find(image);
    if (it == image_targets.end() || it->second.count(r.obj_id) == 0)
      return Error{ErrorCode::InvalidArgument, name + ": a record of scene " + std::to_string(r.scene_id) + " image " +
                                                   std::to_string(r.im_id) + " object " + std::to_string(r.obj_id) +
                                                   " has no target"};
    const std::size_t gt_count = in.valid[image].size();
    int previous = -1;
    for (const auto& [gt_id, values] : r.errors) {
      if (gt_id <= previous || static_cast<std::size_t>(gt_id) >= gt_count)
        return Error{ErrorCode::InvalidArgument,
                     name + ": gt_id " + std::to_string(gt_id) + " out of range or not ascending in a record"};
      previous = gt_id;
      if (static_cast<int>(values.size()) != values_per_error)
        return Error{ErrorCode::InvalidArgument, name + ": an error has " + std::to_string(values.size()) +
                                                     " values, expected " + std::to_string(values_per_error)};
    }
    in.groups[{r.scene_id, r.im_id, r.obj_id}].push_back(i);
  }
  for (auto& kv : in.groups)
    std::stable_sort(kv.second.begin(), kv.second.end(),
                     [&](std::size_t a, std::size_t b) { return records[a].score > records[b].score; });
  return in;
}

/// Step 4 for one threshold and value index: matched[record index] = gt_id or -1.
template <typename Records>
void bop_match(const BopMatchingInput& in, const Records& records, int value, double threshold,
               std::vector<int>& matched) {
  matched.assign(records.size(), -1);
  for (const auto& [key, group] : in.groups) {
    const std::vector<bool>& ok = in.valid.at({std::get<0>(key), std::get<1>(key)});
    std::vector<bool> taken(ok.size(), false);
    for (const std::size_t i : group) {
      int best = -1;
      double best_error = threshold;
      for (const auto& [gt_id, values] : records[i].errors) {  // ascending gt_id: ties keep the lower
        const auto g = static_cast<std::size_t>(gt_id);
        const double e = values[static_cast<std::size_t>(value)];
        if (ok[g] && !taken[g] && e < best_error) {
          best = gt_id;
          best_error = e;
        }
      }
      if (best >= 0) taken[static_cast<std::size_t>(best)] = true;
      matched[i] = best;
    }
  }
}

}  // namespace detail

/// Step 4 alone: which ground truth each record matches (gt_id, or -1) at `threshold` on
/// error value `value`. With threshold +inf every estimate takes its closest free valid
/// ground truth: a one-to-one assignment for per-instance statistics (AUC, cm-degree).
template <typename Records>
Expected<std::vector<int>> bop_assign(const std::vector<BopTarget>& targets, const BopGroundTruths& ground_truths,
                                      const Records& records, double threshold, int value = 0, int values_per_error = 1,
                                      double visib_gt_min = -1) {
  auto in = detail::bop_prepare(targets, ground_truths, records, values_per_error, visib_gt_min, "bop_assign");
  if (!in) return in.error();
  if (value < 0 || value >= values_per_error)
    return Error{ErrorCode::InvalidArgument, "bop_assign: value out of range"};
  std::vector<int> matched;
  detail::bop_match(*in, records, value, threshold, matched);
  return matched;
}

/// Steps 2, 4 and 5 of the file comment for one error type. `records` (a container of
/// BopErrorRecord) hold normalised errors, each with `values_per_error` values (10 for VSD,
/// else 1), in ascending gt_id. Errors (InvalidArgument): no thresholds, values_per_error
/// < 1, an error with another number of values, gt_ids out of range or not ascending, a
/// record of an image or object without targets.
template <typename Records>
Expected<BopRecalls> bop_recalls(const std::vector<BopTarget>& targets, const BopGroundTruths& ground_truths,
                                 const Records& records, const std::vector<double>& thresholds, int values_per_error,
                                 double visib_gt_min = -1) {
  if (thresholds.empty()) return Error{ErrorCode::InvalidArgument, "bop_recalls: no thresholds"};
  auto in = detail::bop_prepare(targets, ground_truths, records, values_per_error, visib_gt_min, "bop_recalls");
  if (!in) return in.error();
  BopRecalls out;
  out.num_targets = in->num_targets;
  out.recalls.assign(static_cast<std::size_t>(values_per_error), std::vector<double>(thresholds.size(), 0.0));
  std::vector<double> flat;
  std::vector<int> matched;
  for (int v = 0; v < values_per_error; ++v) {
    for (std::size_t k = 0; k < thresholds.size(); ++k) {
      detail::bop_match(*in, records, v, thresholds[k], matched);
      int tp = 0;
      for (const int m : matched) tp += m >= 0 ? 1 : 0;
      const double recall = out.num_targets > 0 ? static_cast<double>(tp) / static_cast<double>(out.num_targets) : 0.0;
      out.recalls[static_cast<std::size_t>(v)][k] = recall;
      flat.push_back(recall);
    }
  }
  out.average_recall = numpy_mean(flat);
  return out;
}

/// The symmetric objects that LINEMOD-style ADD(-S) scores with ADD-S, per BOP dataset
/// (bop_toolkit dataset_params: lm bowl, cup, eggbox, glue; lmo eggbox, glue; ...). Empty
/// for an unknown dataset name.
inline std::vector<int> bop_symmetric_object_ids(const std::string& dataset) {
  if (dataset == "lm") return {3, 7, 10, 11};
  if (dataset == "lmo") return {10, 11};
  if (dataset == "tless") {
    std::vector<int> all;
    for (int i = 1; i <= 30; ++i) all.push_back(i);
    return all;
  }
  if (dataset == "ycbv") return {1, 13, 14, 16, 18, 19, 20, 21};
  if (dataset == "icbin") return {1};
  if (dataset == "hb") return {6, 10, 11, 12, 13, 14, 18, 24, 29};
  if (dataset == "itodd") return {2, 3, 4, 5, 7, 8, 9, 11, 12, 14, 17, 18, 19, 23, 24, 25, 27, 28};
  return {};
}

/// The test image width of a BOP dataset (bop_toolkit dataset_params), which scales the
/// MSPD thresholds by 640 / width; 0 for an unknown name.
inline int bop_test_image_width(const std::string& dataset) {
  if (dataset == "lm" || dataset == "lmo" || dataset == "tudl" || dataset == "tyol" || dataset == "ruapc" ||
      dataset == "icmi" || dataset == "icbin" || dataset == "ycbv" || dataset == "hb")
    return 640;
  if (dataset == "tless") return 720;
  if (dataset == "itodd") return 1280;
  if (dataset == "hope") return 1920;
  return 0;
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations (a results file's estimates in float or double, the error records in a
/// std::vector) are compiled once into heatpose_compiled (src/), and user translation units only
/// declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_BOP_EVALUATION(EXTERN)                                                                    \
  EXTERN template std::vector<std::pair<std::size_t, int>> bop_select_estimates(                                       \
      const std::vector<BopTarget>&, const std::vector<BopEstimate<float>>&);                                          \
  EXTERN template std::vector<std::pair<std::size_t, int>> bop_select_estimates(                                       \
      const std::vector<BopTarget>&, const std::vector<BopEstimate<double>>&);                                         \
  EXTERN template Expected<std::vector<int>> bop_assign(const std::vector<BopTarget>&, const BopGroundTruths&,         \
                                                        const std::vector<BopErrorRecord>&, double, int, int, double); \
  EXTERN template Expected<BopRecalls> bop_recalls(const std::vector<BopTarget>&, const BopGroundTruths&,              \
                                                   const std::vector<BopErrorRecord>&, const std::vector<double>&,     \
                                                   int, double);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_BOP_EVALUATION(extern)
#endif

}  // namespace heatpose
