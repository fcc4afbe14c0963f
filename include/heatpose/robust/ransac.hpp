// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file robust/ransac.hpp
/// A generic LO-MSAC engine, templated over a small Estimator concept so that PnP
/// (robust/pnp_ransac.hpp), rigid 3D-3D alignment (robust/rigid_ransac.hpp) and future
/// estimators share one implementation.
///
/// Scoring is MSAC (Torr and Zisserman 2000): a model's cost is sum_i min(r_i^2, T^2), with
/// T the inlier threshold. The loop stops adaptively once
///
///     k >= log(1 - confidence) / log(1 - P),   P = prod_{i<m} (I - i) / (N - i)
///
/// (I inliers of the best model among N data, m = sample size: the chance that a sample drawn
/// without replacement is all inliers)
///
/// iterations have run (clamped to [min_iterations, max_iterations]). When a sample gives a
/// new best model, local optimisation (Chum, Matas and Kittler 2003, the "inner least
/// squares" variant) refits it to its inliers and keeps the refit while the MSAC cost drops.
/// Sampling is uniform or PROSAC (Chum and Matas 2005): with data sorted by a quality score,
/// samples are drawn from a growing prefix of the best-scored data, following the growth
/// function T_n = T_N C(n, m) / C(N, m), and become uniform after T_N draws.
/// Deterministic: the generator is seeded (robust/detail/random.hpp). Besides one index
/// buffer per call, nothing is allocated inside the loop.
///
/// Estimator concept (all members const):
///
///     using Model = ...;                          // copyable
///     static constexpr int kMaxSampleSize;        // buffer size for a sample
///     static constexpr int kMaxModels;            // most models one sample yields
///     int num_data() const;
///     int sample_size() const;                    // m <= kMaxSampleSize
///     int solve_minimal(const int* sample, Model* models) const;  // count; 0 = degenerate
///     double residual_squared(const Model& model, int i) const;   // in threshold units^2
///     bool refine(const int* indices, int count, Model& model) const;  // non-minimal fit (LO)
///
/// and optionally
///
///     bool refine_final(const int* indices, int count, Model& model) const;  // final fit (else refine)
///     double msac_score(const Model& model, double t2, double bound, int& num_inliers) const;
///         // the MSAC cost sum_i min(r_i^2, t2) (+inf once it exceeds bound) and the count
///         // of r_i^2 < t2, equal to the generic loop over residual_squared; for an estimator
///         // that can score faster than one residual call per datum
///     static constexpr int kMaxAlternatives;      // with:
///     int alternatives(const Model& model, Model* out) const;  // other starts, e.g. a planar mirror
///
/// The final refinement belongs to the engine: up to `final_steps` rounds refit the model
/// with refine_final on the points within final_threshold_scale x T of it, kept unless they
/// lose both score and support, until that point set is stable; then every alternative the
/// estimator offers is refit on the same points and kept if its MSAC cost is lower.
/// Estimators for PnP and rigid alignment are in robust/estimators/.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/robust/detail/random.hpp"

namespace heatpose {

/// How RANSAC draws its minimal samples.
enum class Sampling {
  Auto,     ///< PROSAC when per-point scores are given, else uniform
  Uniform,  ///< every sample uniform over all data
  Prosac,   ///< PROSAC over the data sorted by score (uniform when no scores are given)
};

/// The engine's options, shared by every estimator (PnP, rigid alignment, ...): how many
/// samples, how they are drawn, the local optimisation and the final refinement. The inlier
/// threshold is not here: it is in the units of each problem, so it sits in the problem's
/// options (PnpRansacOptions::threshold_px, RigidRansacOptions::threshold).
template <typename Scalar>
struct RansacOptions {
  Scalar confidence = Scalar(0.999);  ///< probability of having drawn one all-inlier sample, in (0, 1)
  int min_iterations = 10;
  int max_iterations = 10000;
  std::uint64_t seed = 0x2545F4914F6CDD1Dull;
  Sampling sampling = Sampling::Auto;
  bool local_optimization = true;
  int local_optimization_steps = 3;  ///< refit-and-rescore rounds per local optimisation
  bool final_refinement = true;
  int final_steps = 3;  ///< refit rounds of the final refinement
  /// The final refinement fits the points within final_threshold_scale x the threshold of
  /// the model (>= 1; inlier flags still use the threshold itself).
  Scalar final_threshold_scale = Scalar(1);
  /// Fewer inliers than this (0 = sample size + 1) is a failure (NoConsensus).
  int min_inliers = 0;
  /// PROSAC's T_N: draws after which sampling is uniform (Chum and Matas use 200000; smaller
  /// grows the prefix faster).
  int prosac_uniform_after = 5000;

  /// InvalidArgument naming the option (prefixed by `who`) when one is out of range.
  Status validate(const char* who) const {
    const auto name = [who] { return std::string(who) + ": ransac."; };
    if (!(confidence > 0 && confidence < 1))
      return Status(ErrorCode::InvalidArgument, name() + "confidence must be in (0, 1)");
    if (min_iterations < 0 || max_iterations < 1 || min_iterations > max_iterations)
      return Status(ErrorCode::InvalidArgument,
                    name() + "iterations need 0 <= min_iterations <= max_iterations, max >= 1");
    if (local_optimization_steps < 0 || final_steps < 0)
      return Status(ErrorCode::InvalidArgument, name() + "local_optimization_steps and final_steps must be >= 0");
    if (!(final_threshold_scale >= 1) || !std::isfinite(static_cast<double>(final_threshold_scale)))
      return Status(ErrorCode::InvalidArgument, name() + "final_threshold_scale must be finite and >= 1");
    if (min_inliers < 0) return Status(ErrorCode::InvalidArgument, name() + "min_inliers must be >= 0");
    if (prosac_uniform_after < 1)
      return Status(ErrorCode::InvalidArgument, name() + "prosac_uniform_after must be >= 1");
    return Status::ok();
  }
};
using RansacOptionsF = RansacOptions<float>;
using RansacOptionsD = RansacOptions<double>;

/// What the engine found for one call.
template <typename Model>
struct RansacResult {
  Model model{};
  bool found = false;                                      ///< some sample produced a model
  int num_inliers = 0;                                     ///< residual < threshold, for `model`
  int iterations = 0;                                      ///< samples drawn
  int lo_runs = 0;                                         ///< local optimisations run
  double score = std::numeric_limits<double>::infinity();  ///< MSAC cost of `model`
};

namespace detail {

/// The number of iterations after which an all-inlier sample has been drawn with the given
/// confidence: log(1 - confidence) / log(1 - P), with P the probability that m points drawn
/// without replacement from n, k of them inliers, are all inliers, P = prod_{i<m} (k - i) /
/// (n - i) (PoseLib's rule; the binomial w^m, w = k / n, overstates P for small n: at n = 50,
/// k = 15, m = 3 it asks for 253 samples where 295 are needed).
inline int ransac_required_iterations(int num_inliers, int num_data, int sample_size, double confidence,
                                      int max_iterations) {
  if (num_inliers < sample_size || num_data < sample_size || num_data <= 0) return max_iterations;
  double p_good = 1.0;
  for (int i = 0; i < sample_size; ++i)
    p_good *= static_cast<double>(num_inliers - i) / static_cast<double>(num_data - i);
  if (p_good >= 1.0) return 0;
  const double denom = std::log1p(-p_good);
  if (!(denom < 0)) return max_iterations;
  const double k = std::log1p(-confidence) / denom;
  if (!(k < static_cast<double>(max_iterations))) return max_iterations;
  return static_cast<int>(std::ceil(k));
}

/// PROSAC's sample schedule over data ranked 0..N-1 (0 best).
class ProsacSampler {
 public:
  ProsacSampler(int num_data, int sample_size, int uniform_after)
      : n_data_(num_data), m_(sample_size), n_(sample_size) {
    // T_m = T_N * prod_{i<m} (m - i) / (N - i)
    t_n_ = static_cast<double>(std::max(uniform_after, 1));
    for (int i = 0; i < m_; ++i) t_n_ *= static_cast<double>(m_ - i) / static_cast<double>(n_data_ - i);
    t_prime_ = 1;
  }

  /// Writes m ranks (indices into the sorted order) for draw number `t` (1-based).
  void draw(int t, RansacRng& rng, int* ranks) {
    if (t > t_prime_ && n_ < n_data_) {
      const double t_next = t_n_ * static_cast<double>(n_ + 1) / static_cast<double>(n_ + 1 - m_);
      t_prime_ += static_cast<int>(std::ceil(t_next - t_n_));
      t_n_ = t_next;
      ++n_;
    }
    if (t_prime_ < t || n_ >= n_data_) {
      draw_distinct(rng, n_, m_, ranks);  // m from the first n
    } else {
      ranks[0] = n_ - 1;  // the newest point, plus m - 1 from the first n - 1
      draw_distinct(rng, n_ - 1, m_ - 1, ranks + 1);
    }
  }

  /// Uniform draw of `count` distinct values in [0, range) into out[0..count).
  static void draw_distinct(RansacRng& rng, int range, int count, int* out) {
    for (int k = 0; k < count; ++k) {
      int v;
      bool duplicate;
      do {
        v = rng.below(range);
        duplicate = false;
        for (int j = 0; j < k; ++j) duplicate = duplicate || out[j] == v;
      } while (duplicate);
      out[k] = v;
    }
  }

 private:
  int n_data_, m_, n_;
  double t_n_;
  int t_prime_;
};

template <typename E, typename = void>
struct RansacHasMsacScore : std::false_type {};
template <typename E>
struct RansacHasMsacScore<E, std::void_t<decltype(std::declval<const E&>().msac_score(
                                 std::declval<const typename E::Model&>(), 0.0, 0.0, std::declval<int&>()))>>
    : std::true_type {};

/// MSAC cost of `model`, stopping early (returning +inf) once it exceeds `bound`: the
/// estimator's msac_score when it has one, else one residual_squared call per datum.
template <typename Estimator>
double ransac_msac_score(const Estimator& est, const typename Estimator::Model& model, double t2, double bound,
                         int& num_inliers) {
  if constexpr (RansacHasMsacScore<Estimator>::value) return est.msac_score(model, t2, bound, num_inliers);
  double score = 0;
  int inliers = 0;
  const int n = est.num_data();
  for (int i = 0; i < n; ++i) {
    const double r2 = est.residual_squared(model, i);
    if (r2 < t2) {
      score += r2;
      ++inliers;
    } else {
      score += t2;
    }
    if (score > bound) return std::numeric_limits<double>::infinity();
  }
  num_inliers = inliers;
  return score;
}

/// Indices of the points with residual^2 < t2 under `model`, into `out`; returns the count.
template <typename Estimator>
int ransac_points_within(const Estimator& est, const typename Estimator::Model& model, double t2,
                         std::vector<int>& out) {
  int count = 0;
  const int n = est.num_data();
  for (int i = 0; i < n; ++i)
    if (est.residual_squared(model, i) < t2) out[static_cast<std::size_t>(count++)] = i;
  return count;
}

/// Refit-on-inliers rounds; keeps a refit only while the MSAC cost decreases.
template <typename Estimator>
void ransac_refit(const Estimator& est, double t2, int steps, std::vector<int>& buffer,
                  RansacResult<typename Estimator::Model>& best) {
  for (int s = 0; s < steps; ++s) {
    const int count = ransac_points_within(est, best.model, t2, buffer);
    if (count < est.sample_size()) return;
    typename Estimator::Model candidate = best.model;
    if (!est.refine(buffer.data(), count, candidate)) return;
    int inliers = 0;
    const double score = ransac_msac_score(est, candidate, t2, std::numeric_limits<double>::infinity(), inliers);
    if (!(score < best.score)) return;
    const bool tiny_gain = best.score - score <= 1e-9 * best.score;
    best.model = candidate;
    best.score = score;
    best.num_inliers = inliers;
    if (tiny_gain) return;
  }
}

template <typename E, typename = void>
struct RansacHasRefineFinal : std::false_type {};
template <typename E>
struct RansacHasRefineFinal<E, std::void_t<decltype(std::declval<const E&>().refine_final(
                                   static_cast<const int*>(nullptr), 0, std::declval<typename E::Model&>()))>>
    : std::true_type {};

template <typename E, typename = void>
struct RansacHasAlternatives : std::false_type {};
template <typename E>
struct RansacHasAlternatives<E,
                             std::void_t<decltype(std::declval<const E&>().alternatives(
                                 std::declval<const typename E::Model&>(), static_cast<typename E::Model*>(nullptr)))>>
    : std::true_type {};

template <typename Estimator>
bool ransac_refine_final(const Estimator& est, const int* indices, int count, typename Estimator::Model& model) {
  if constexpr (RansacHasRefineFinal<Estimator>::value) {
    return est.refine_final(indices, count, model);
  } else {
    return est.refine(indices, count, model);
  }
}

/// The final refinement (see the file comment). t2: threshold^2; wide_t2: the refit set's.
template <typename Estimator>
void ransac_final_refinement(const Estimator& est, double t2, double wide_t2, int steps, std::vector<int>& buffer,
                             RansacResult<typename Estimator::Model>& best) {
  using Model = typename Estimator::Model;
  const int m = est.sample_size();
  if (best.num_inliers < m) return;
  // Invariant: buffer[0..count) holds the points within the wide threshold of best.model.
  int count = ransac_points_within(est, best.model, wide_t2, buffer);
  for (int round = 0; round < steps; ++round) {
    if (count < m) break;
    Model refined = best.model;
    if (!ransac_refine_final(est, buffer.data(), count, refined)) break;
    int inliers = 0;
    const double score = ransac_msac_score(est, refined, t2, std::numeric_limits<double>::infinity(), inliers);
    // The refit minimises the set's squared error; keep it unless it loses score and support.
    if (!(score <= best.score * (1.0 + 1e-6)) && inliers < best.num_inliers) break;
    // The set is stable once the refit keeps the same count within the wide threshold.
    const int wide = ransac_points_within(est, refined, wide_t2, buffer);
    best.model = refined;
    best.score = score;
    best.num_inliers = inliers;
    const bool stable = wide == count;
    count = wide;
    if (stable) break;
  }
  if constexpr (RansacHasAlternatives<Estimator>::value) {
    if (best.num_inliers < m) return;
    Model alternatives[Estimator::kMaxAlternatives];
    const int num_alternatives = est.alternatives(best.model, alternatives);
    if (num_alternatives == 0) return;
    if (count < m) return;
    for (int a = 0; a < num_alternatives; ++a) {
      Model candidate = alternatives[a];
      if (!ransac_refine_final(est, buffer.data(), count, candidate)) continue;
      int inliers = 0;
      const double score = ransac_msac_score(est, candidate, t2, best.score, inliers);
      if (score < best.score) {
        best.model = candidate;
        best.score = score;
        best.num_inliers = inliers;
      }
    }
  }
}

}  // namespace detail

/// PROSAC's order: data indices by descending score, ties in index order (stable).
template <typename Weight>
std::vector<int> ransac_ranking(const Weight* scores, int n) {
  std::vector<int> ranking(static_cast<std::size_t>(n));
  std::iota(ranking.begin(), ranking.end(), 0);
  std::stable_sort(ranking.begin(), ranking.end(), [scores](int a, int b) { return scores[a] > scores[b]; });
  return ranking;
}

/// Per-datum inlier flags, as every robust entry point and the pipeline report them.
using InlierMask = Eigen::Array<bool, 1, Eigen::Dynamic>;

/// Inlier flags and their RMS residual for a model: what every robust entry point reports.
struct InlierStats {
  int count = 0;
  double rms = 0;  ///< sqrt(mean residual^2) over the inliers, residual units
};

/// Writes mask(i) = residual_i < threshold for every datum (mask: anything with operator[]
/// sized num_data()) and returns the count and RMS over them.
template <typename Estimator, typename Mask>
InlierStats ransac_inliers(const Estimator& est, const typename Estimator::Model& model, double threshold, Mask& mask) {
  InlierStats stats;
  double sum_sq = 0;
  const double t2 = threshold * threshold;
  for (int i = 0; i < est.num_data(); ++i) {
    const double r2 = est.residual_squared(model, i);
    const bool in = r2 < t2;
    mask[i] = in;
    if (in) {
      ++stats.count;
      sum_sq += r2;
    }
  }
  stats.rms = stats.count > 0 ? std::sqrt(sum_sq / stats.count) : 0.0;
  return stats;
}

/// How a robust entry point names itself in ransac_accept's messages.
struct RansacNames {
  const char* who;   ///< the call, e.g. "solve_pnp_ransac"
  const char* what;  ///< its model, e.g. "pose"
  const char* unit;  ///< the threshold's unit, e.g. "px"
  const char* hint;  ///< why no sample may give a model, e.g. "collinear points?"
};

/// The common end of a robust entry point, for a model with `cast<Scalar>()` and
/// `is_finite()` (a Pose): the inlier flags of `best.model` at `threshold` into `inliers`, their
/// count and RMS into `stats`, the model cast into `out`. NoConsensus naming the call when no
/// sample gave a model, when the cast model is not finite (`out` is then reset: a double
/// model can overflow float), or when fewer than `min_inliers` data are inliers.
template <typename Estimator, typename Out, typename Mask>
Status ransac_accept(const Estimator& est, const RansacResult<typename Estimator::Model>& best, double threshold,
                     int min_inliers, const RansacNames& names, Out& out, Mask& inliers, InlierStats& stats) {
  const std::string who = names.who;
  if (!best.found)
    return Status(ErrorCode::NoConsensus, who + ": no sample gave a " + names.what + " in " +
                                              std::to_string(best.iterations) + " iterations (" + names.hint + ")");
  stats = ransac_inliers(est, best.model, threshold, inliers);
  out = best.model.template cast<typename Out::scalar_type>();
  if (!out.is_finite()) {
    out = Out();
    return Status(ErrorCode::NoConsensus, who + ": no finite " + names.what + " in the requested precision");
  }
  if (stats.count < min_inliers)
    return Status(ErrorCode::NoConsensus, who + ": best " + names.what + " has " + std::to_string(stats.count) +
                                              " inliers of " + std::to_string(est.num_data()) + " at " +
                                              std::to_string(threshold) + " " + names.unit + ", fewer than the " +
                                              std::to_string(min_inliers) + " required");
  return Status::ok();
}

/// ransac() as every robust entry point runs it: PROSAC in the order of the per-datum
/// `scores` (num_data() values, e.g. heatmap peaks) unless options.sampling is Uniform;
/// uniform sampling when `scores` is null.
template <typename Estimator, typename Scalar, typename Weight>
RansacResult<typename Estimator::Model> ransac_scored(const Estimator& est, const RansacOptions<Scalar>& options,
                                                      double threshold, const Weight* scores) {
  std::vector<int> ranking;
  if (scores && options.sampling != Sampling::Uniform) ranking = ransac_ranking(scores, est.num_data());
  return ransac(est, options, threshold, ranking.empty() ? nullptr : ranking.data());
}

/// What every robust entry point's result shares (PnpRansacResult, RigidRansacResult): its
/// status, tested by `if (result)`, and the error when it failed. `Result` is the result type.
template <typename Result>
struct RansacStatus {
  Status status;  ///< why it failed, when it did

  explicit operator bool() const { return static_cast<bool>(status); }
  const Error& error() const { return status.error(); }
  /// This result, failed with `why`.
  Result fail(Status why) {
    status = std::move(why);
    return static_cast<const Result&>(*this);
  }
};

/// Runs LO-MSAC with `est`: inlier threshold `threshold` (residual units, finite, > 0).
/// Invalid options (RansacOptions::validate says why) or threshold, or fewer data than a
/// sample, return found = false without running. `ranking` (nullable): data indices best
/// first, enables PROSAC; it must hold num_data() distinct indices.
template <typename Estimator, typename Scalar>
RansacResult<typename Estimator::Model> ransac(const Estimator& est, const RansacOptions<Scalar>& options,
                                               double threshold, const int* ranking = nullptr) {
  using Model = typename Estimator::Model;
  RansacResult<Model> best;
  const int n = est.num_data();
  const int m = est.sample_size();
  // Caller-checkable preconditions: nothing runs (found = false) when they fail; call
  // options.validate() to learn why.
  if (!(threshold > 0 && std::isfinite(threshold)) || !options.validate("ransac")) return best;
  if (m < 1 || m > Estimator::kMaxSampleSize || n < m) return best;
  if (ranking != nullptr)
    for (int i = 0; i < n; ++i)
      if (ranking[i] < 0 || ranking[i] >= n) return best;
  const double t2 = threshold * threshold;
  const double confidence = static_cast<double>(options.confidence);
  std::vector<int> buffer(static_cast<std::size_t>(n));
  detail::RansacRng rng(options.seed);
  detail::ProsacSampler prosac(n, m, options.prosac_uniform_after);
  int sample[Estimator::kMaxSampleSize] = {};
  int ranks[Estimator::kMaxSampleSize] = {};
  Model models[Estimator::kMaxModels];
  int required = options.max_iterations;
  int it = 0;
  while (it < options.max_iterations && (it < options.min_iterations || it < required)) {
    ++it;
    if (ranking) {
      prosac.draw(it, rng, ranks);
      for (int k = 0; k < m; ++k) sample[k] = ranking[ranks[k]];
    } else {
      detail::ProsacSampler::draw_distinct(rng, n, m, sample);
    }
    const int count = est.solve_minimal(sample, models);
    for (int k = 0; k < count; ++k) {
      int inliers = 0;
      const double score = detail::ransac_msac_score(est, models[k], t2, best.score, inliers);
      if (!(score < best.score)) continue;
      best.model = models[k];
      best.score = score;
      best.num_inliers = inliers;
      best.found = true;
      if (options.local_optimization) {
        detail::ransac_refit(est, t2, options.local_optimization_steps, buffer, best);
        ++best.lo_runs;
      }
      required = detail::ransac_required_iterations(best.num_inliers, n, m, confidence, options.max_iterations);
    }
  }
  best.iterations = it;
  if (best.found && options.final_refinement) {
    const double scale = static_cast<double>(options.final_threshold_scale);
    detail::ransac_final_refinement(est, t2, t2 * scale * scale, options.final_steps, buffer, best);
  }
  return best;
}

}  // namespace heatpose
