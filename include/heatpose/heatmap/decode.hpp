// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file heatmap/decode.hpp
/// `decode_heatmaps`: a network's keypoint heatmaps -> sub-pixel keypoints in crop px (or
/// image px through a CropTransform), with a score, a validity flag and a covariance.
///
/// Per map, one read pass finds the maximum (the integer peak p, first in row-major order)
/// and checks the map; then `DecodeOptions::refinement` places the keypoint, in heatmap px:
///  - `Argmax`: p itself (the HeatNet paper).
///  - `QuarterOffset`: p + 0.25 sign(H(p + e) - H(p - e)) per axis (HRNet, SimpleBaseline).
///  - `Dark` (Zhang et al., "Distribution-Aware Coordinate Representation for Human Pose
///    Estimation", CVPR 2020): modulate the map with a Gaussian blur of the training sigma
///    (B = G_sigma * H), take L = log B, and make one Newton step from p with the central
///    differences of L on the 3x3 stencil: x = p - (grad^2 L)^-1 grad L. Only the 9 blurred
///    values the step needs are computed. Exact for any Gaussian (log is quadratic).
///  - `SoftArgmax`: the centroid sum(w x) / sum(w), w = max(H, 0), over the window
///    |x - p| <= r about p, narrowed per axis near the borders to stay symmetric.
///  - `GaussianFit`: the centre of log H = a + b x + c y + d |x|^2 fitted by least squares
///    with weights H^2 over the pixels within ceil(2.5 sigma) of p above 5% of the peak
///    (Caruana's fit, Guo's weights). Exact for any isotropic Gaussian, and unbiased on a
///    blob a silhouette cuts to zero on one side (such pixels weigh nothing), where DARK's
///    blur and symmetric stencil drift towards the uncut side.
/// The result is limited to 1 heatmap px from p per axis and to the map.
///
/// Near borders the refinement degrades instead of being skipped: the blur kernel shrinks
/// (same truncation, smaller sigma) so it stays on the map, and below 1 px of sigma the
/// Newton step runs on the unblurred log map; a peak on the outermost row or column steps
/// from the neighbouring interior pixel and is flagged `on_border` (the true peak may lie
/// off the map; `reject_border_peaks` makes such keypoints invalid instead).
///
/// **Plateaus** (saturated or clamped outputs: neighbouring pixels share the maximum): the
/// pixels equal to the maximum must form one region, each row of it a single run touching
/// the previous row's run, no wider or taller than the codec's target window (2 ceil(3
/// sigma) + 1 px at the default truncation; the pass that checks this stops as soon as the
/// region outgrows the window, so an all-zero map costs one row more than the scan). The
/// refinement then runs from the plateau pixel nearest the centroid instead of from p (a
/// corner of the plateau); where the modulated map is flat there too (a plateau wider than
/// the blur), the keypoint is the centroid, with the covariance of a uniform distribution
/// over the plateau's pixels (their coordinates' covariance + 1/12 px^2 per axis). `plateau_pixels` says how many pixels
/// shared the maximum. Any other shared maximum (a constant map, two separate plateaus, a
/// ring) is `Flat`.
///
/// **Signed maps** (heads trained with MSE: a peak of ~1 plus zero-mean noise, so about half
/// the background is below 0). The tolerance is relative to the peak: with P = max(maximum, 0),
///     the map is invalid (Negative) if some entry v < -negative_tolerance * P,
/// default 0.3 (0: no negative entry at all; +inf: no check). So a map whose maximum is not
/// above 0 is Negative as soon as an entry is < 0 (all-negative and constant negative maps;
/// -0 is not < 0, and an all-zero map is Flat), and so is a mostly negative map (a floor of
/// -0.5 under a small positive bump: -min/P >= 1). Why 0.3, measured on 50000 maps per case
/// (sigma 2, 64x64, random sub-pixel centres, peak 1, noise not clipped): with uniform
/// +-5% noise -min/P <= 0.055; with Gaussian noise of sd 5% (4096 px reach 4-6 sd) its
/// median is 0.18, p99.9 0.26, max 0.31, so 0.3 keeps 99.998%, 0.25 99.81% and 0.2 86%
/// (0.25 sits on the knee); maps of noise alone (an MSE head's hidden keypoint) give
/// -min/P >= 0.6, so 0.3 rejects all of them with a 2x margin. Nothing else changes for
/// negative entries: DARK's blur averages the zero-mean noise (keypoints as accurate as on
/// the map clipped at 0, covariance nearer the target's: clipping adds a positive floor),
/// its log reads max(B, 1e-10 P) (at least the smallest subnormal), so a blurred value that
/// is not positive (only a spike over a negative floor gives one) is a steep fall-off and
/// never the log of a non-positive number; QuarterOffset compares signed neighbours;
/// SoftArgmax weighs max(H, 0).
///
/// **Covariance** (the weight PnP uses), the same for every refinement: the inverse of the
/// negative Hessian of L at the stencil, minus the variance v the blur adds per axis (v is
/// measured by blurring a training-sigma Gaussian with the same taps: ~sigma_b^2),
///     C_hm = (-grad^2 log(G_b * H))^-1 - diag(v_x, v_y),
/// its eigenvalues floored at `min_variance` (1/12 hm px^2, a pixel's quantisation
/// variance), and mapped to crop px^2 with the codec's scale S: C = S C_hm S. A clean
/// target of sigma s therefore gives (s * stride)^2 I, the heatmap's own spread (exactly for
/// the training sigma, to ~1% for others). It is finite and positive definite whenever
/// `valid`; a trace above W^2 + H^2 heatmap px^2 (the map does not localise the peak) makes
/// the keypoint NotConcave.
///
/// **Invalid maps** (`valid = false`, `reason` says why, nothing crashes): NaN/Inf entries,
/// an entry below -negative_tolerance times the peak (see signed maps), a flat map
/// (constant, all zero, or a shared maximum that is not one target-sized plateau), a peak not
/// above min_score, a peak on the border with `reject_border_peaks`, or a modulated log map
/// that is not concave at the peak.
/// Invalid keypoints carry the peak pixel's position when there is one (border, low score,
/// not concave), NaN otherwise; their covariance is zero.
///
/// Element types: float, Float16, BFloat16 (converted exactly, as load_as_float; computed in
/// Scalar). Every form is free of heap allocation except those returning a std::vector, and
/// reentrant: concurrent calls on different outputs are safe. Not valid under -ffast-math
/// (NaN detection relies on IEEE semantics).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/crop.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/half.hpp"
#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/tensor_view.hpp"
#include "heatpose/heatmap/detail/scan.hpp"
#include "heatpose/heatmap/grid.hpp"

namespace heatpose {

enum class Refinement {
  Argmax,         ///< the integer peak (HeatNet paper)
  QuarterOffset,  ///< a quarter pixel towards the higher neighbour (HRNet)
  Dark,           ///< Gaussian modulation + log + one Newton step (Zhang et al. 2020); default
  SoftArgmax,     ///< centroid over a local window
  GaussianFit,    ///< weighted least-squares Gaussian on the log map: unbiased on blobs cut by a silhouette
};

/// Why a keypoint is not valid.
enum class DecodeFailure {
  None,          ///< valid
  NonFinite,     ///< the map holds NaN or Inf
  Negative,      ///< an entry is below -negative_tolerance * max(peak, 0)
  Flat,          ///< no peak: the maximum is shared by a region that is not one target-sized plateau (constant maps)
  LowScore,      ///< the peak is not above min_score
  PeakOnBorder,  ///< with reject_border_peaks: the peak is on the outermost row or column
  NotConcave,    ///< the modulated log map is not concave at the peak: no curvature, no covariance
};

inline constexpr const char* to_string(DecodeFailure reason) noexcept {
  switch (reason) {
    case DecodeFailure::None: return "valid";
    case DecodeFailure::NonFinite: return "heatmap has NaN or Inf entries";
    case DecodeFailure::Negative: return "heatmap has negative entries beyond the tolerance";
    case DecodeFailure::Flat: return "heatmap is flat at its maximum";
    case DecodeFailure::LowScore: return "peak below min_score";
    case DecodeFailure::PeakOnBorder: return "peak on the heatmap border";
    case DecodeFailure::NotConcave: return "log heatmap not concave at the peak";
  }
  return "unknown";
}

template <typename Scalar>
struct DecodeOptions {
  Refinement refinement = Refinement::Dark;
  /// The peak must be strictly above this to be valid (0: any positive peak).
  Scalar min_score = 0;
  /// Relative to the peak: an entry below -negative_tolerance * max(peak, 0) makes the map
  /// invalid (Negative). 0.3 lets heads trained with MSE (noise of 5% of the peak, half the
  /// background negative) decode (99.998% of maps with Gaussian noise) and still rejects
  /// maps of noise alone and mostly negative ones; a map whose maximum is not > 0 fails once
  /// any entry is < 0. See the file comment (signed maps) for the measurement. 0 rejects any
  /// negative entry; infinity accepts every finite map (then a maximum <= min_score is
  /// LowScore). Must be >= 0. (Before this rule the tolerance was absolute, default 0.)
  Scalar negative_tolerance = Scalar(0.3);
  /// A peak on the outermost row/column is refined from the interior and flagged
  /// `on_border` (default; DARK then errs by ~0.04 heatmap px on targets cut by the edge),
  /// or, with true, invalid (PeakOnBorder).
  bool reject_border_peaks = false;
  /// Standard deviation of DARK's modulation blur, heatmap px; <= 0: the codec's sigma.
  Scalar dark_sigma = 0;
  /// The blur kernel reaches this many blur sigmas (capped at 32 px). 2 keeps the kernel
  /// (4 px at sigma 2) plus the stencil inside a 3-sigma target window, so clean targets
  /// decode to < 5e-4 px; 3 sees the window's edge (8e-4 px). Both decode noisy maps alike.
  Scalar dark_truncation = 2;
  /// Half-width of the SoftArgmax window, heatmap px; <= 0: ceil(codec.truncation * sigma).
  int soft_argmax_radius = 0;
  /// Floor of the covariance eigenvalues, heatmap px^2.
  Scalar min_variance = Scalar(1) / Scalar(12);

  /// InvalidArgument naming the field, prefixed by `who`.
  Status validate(const char* who) const;
};

template <typename Scalar>
auto DecodeOptions<Scalar>::validate(const char* who) const -> Status {
  const auto name = [who] { return std::string(who); };
  if (static_cast<int>(refinement) < 0 || static_cast<int>(refinement) > static_cast<int>(Refinement::GaussianFit))
    return Status(ErrorCode::InvalidArgument,
                  name() + ": refinement " + std::to_string(static_cast<int>(refinement)) + " is not a Refinement");
  if (!(std::isfinite(dark_truncation) && dark_truncation > 0))
    return Status(ErrorCode::InvalidArgument, name() + ": dark_truncation must be finite and > 0");
  if (!(dark_sigma <= 0 || std::isfinite(dark_sigma)))
    return Status(ErrorCode::InvalidArgument, name() + ": dark_sigma must be finite");
  if (!(std::isfinite(min_variance) && min_variance > 0))
    return Status(ErrorCode::InvalidArgument, name() + ": min_variance must be finite and > 0");
  if (std::isnan(min_score)) return Status(ErrorCode::InvalidArgument, name() + ": min_score must not be NaN");
  if (!(negative_tolerance >= 0))
    return Status(ErrorCode::InvalidArgument,
                  name() + ": negative_tolerance (a fraction of the peak) must be >= 0 (infinity: no limit)");
  return Status::ok();
}
using DecodeOptionsF = DecodeOptions<float>;
using DecodeOptionsD = DecodeOptions<double>;

template <typename Scalar>
struct DecodedKeypoint {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Matrix2 = Eigen::Matrix<Scalar, 2, 2>;
  Vector2 xy = Vector2::Zero();                ///< keypoint, crop px (image px from the _to_image forms)
  Scalar score = 0;                            ///< the peak value of the raw map
  bool valid = false;                          ///< xy and covariance are usable
  Matrix2 covariance = Matrix2::Zero();        ///< of xy, crop px^2 (image px^2 from _to_image); see the file comment
  DecodeFailure reason = DecodeFailure::Flat;  ///< None when valid
  Vector2 xy_hm = Vector2::Zero();             ///< the same keypoint in heatmap px
  /// Integer peak (x, y), -1 if none; on a plateau, its pixel nearest the centroid.
  Eigen::Vector2i peak_hm = Eigen::Vector2i::Constant(-1);
  /// The peak (or a plateau pixel) is on the outermost row or column: the true peak may be
  /// off the map. Valid unless DecodeOptions::reject_border_peaks.
  bool on_border = false;
  /// Pixels sharing the maximum: 1 for a unique peak, more for a saturated plateau (decoded
  /// at its centroid, see the file comment), 0 when there is no peak.
  int plateau_pixels = 0;
};
using DecodedKeypointF = DecodedKeypoint<float>;
using DecodedKeypointD = DecodedKeypoint<double>;

namespace detail {
namespace heatmap {

/// Everything that depends on the codec and options only, computed once per call.
template <typename Scalar>
struct DecodePlan {
  Scalar blur_sigma = 0;
  Scalar blur_truncation = 2;
  int blur_radius = 0;
  Scalar taps[2 * kMaxBlurRadius + 1] = {};
  int soft_radius = 1;
  int fit_radius = 1;                  ///< GaussianFit's window half-width, px
  TensorIndex plateau_max_extent = 3;  ///< the codec's target window, px
};

template <typename Scalar>
DecodePlan<Scalar> make_plan(const HeatmapGrid<Scalar>& codec, const DecodeOptions<Scalar>& options) {
  DecodePlan<Scalar> plan;
  plan.blur_sigma = options.dark_sigma > 0 ? options.dark_sigma : codec.sigma;
  plan.blur_truncation = options.dark_truncation;
  const Scalar reach = std::ceil(plan.blur_truncation * plan.blur_sigma);
  plan.blur_radius = static_cast<int>(std::min(reach, static_cast<Scalar>(kMaxBlurRadius)));
  heatmap::gaussian_taps(plan.blur_sigma, plan.blur_radius, plan.taps);
  // The target's half-width, capped so that an absurd sigma cannot overflow the casts (the
  // windows are clipped to the map anyway).
  const int window = static_cast<int>(std::min(std::ceil(codec.truncation * codec.sigma), Scalar(1 << 20)));
  plan.soft_radius = options.soft_argmax_radius > 0 ? options.soft_argmax_radius : std::max(1, window);
  plan.plateau_max_extent = 2 * static_cast<TensorIndex>(window) + 1;
  plan.fit_radius = static_cast<int>(std::clamp(std::ceil(Scalar(2.5) * codec.sigma), Scalar(1), Scalar(32)));
  return plan;
}

/// The kernel for one axis at stencil centre c on a map of `size` px: the full kernel when
/// it fits, else a narrower one with the same truncation, or none below 1 px of sigma.
template <typename Scalar>
int axis_kernel(const DecodePlan<Scalar>& plan, TensorIndex c, TensorIndex size, Scalar* taps) {
  const TensorIndex room = std::min(c - 1, size - 2 - c);
  int radius = 0;
  if (room >= plan.blur_radius) {
    radius = plan.blur_radius;
    std::copy(plan.taps, plan.taps + 2 * radius + 1, taps);
  } else {
    const Scalar sigma = static_cast<Scalar>(room) / plan.blur_truncation;
    if (sigma >= Scalar(1)) radius = static_cast<int>(room);
    heatmap::gaussian_taps(sigma, radius, taps);
  }
  return radius;
}

/// The variance the blur adds to a Gaussian of the training sigma s along one axis, as the
/// stencil sees it: blur g(t) = exp(-(t - mu)^2 / (2 s^2)) with the same taps at c - 1, c,
/// c + 1 (phase = mu - c), take the same second difference of the log, and return
/// 1 / curvature - s^2. For continuous, untruncated kernels this is sigma_b^2; the taps'
/// truncation makes it a few percent less, and using it makes a clean target's covariance
/// exact rather than 3% off.
template <typename Scalar>
Scalar blur_variance(const Scalar* taps, int radius, Scalar phase, Scalar sigma) {
  if (radius <= 0) return Scalar(0);
  // g(j) at j = -r - 1 .. r + 1 by the ratio recurrence (see heatmap::gaussian_row): 4 exps.
  const Scalar inv_two_var = Scalar(1) / (Scalar(2) * sigma * sigma);
  const Scalar q = std::exp(-Scalar(2) * inv_two_var);
  Scalar g[2 * kMaxBlurRadius + 3];
  const int centre = radius + 1;  // index of j = 0
  g[centre] = std::exp(-phase * phase * inv_two_var);
  Scalar ratio = std::exp(-(Scalar(1) - Scalar(2) * phase) * inv_two_var);  // g(j + 1) / g(j) at j = 0
  for (int i = centre + 1; i <= 2 * radius + 2; ++i) {
    g[i] = g[i - 1] * ratio;
    ratio *= q;
  }
  ratio = std::exp(-(Scalar(1) + Scalar(2) * phase) * inv_two_var);  // g(j - 1) / g(j) at j = 0
  for (int i = centre - 1; i >= 0; --i) {
    g[i] = g[i + 1] * ratio;
    ratio *= q;
  }
  Scalar log_b[3];
  for (int d = 0; d < 3; ++d) {
    Scalar sum = 0;
    for (int i = 0; i <= 2 * radius; ++i) sum += taps[i] * g[d + i];
    log_b[d] = std::log(sum);
  }
  const Scalar curvature = -(log_b[2] - Scalar(2) * log_b[1] + log_b[0]);
  return curvature > 0 ? Scalar(1) / curvature - sigma * sigma : Scalar(0);
}

/// Symmetric 2x2 matrix with eigenvalues floored at `floor`.
template <typename Scalar>
Eigen::Matrix<Scalar, 2, 2> floor_eigenvalues(const Eigen::Matrix<Scalar, 2, 2>& m, Scalar floor) {
  const Scalar a = m(0, 0), b = Scalar(0.5) * (m(0, 1) + m(1, 0)), d = m(1, 1);
  const Scalar mean = Scalar(0.5) * (a + d);
  const Scalar radius = std::hypot(Scalar(0.5) * (a - d), b);
  const Scalar l1 = mean + radius, l2 = mean - radius;  // l1 >= l2
  Scalar v1[2];                                         // unit eigenvector of l1
  if (radius <= std::numeric_limits<Scalar>::min()) {
    v1[0] = 1, v1[1] = 0;
  } else if (a >= d) {
    v1[0] = l1 - d, v1[1] = b;
  } else {
    v1[0] = b, v1[1] = l1 - a;
  }
  const Scalar len2 = v1[0] * v1[0] + v1[1] * v1[1];
  if (len2 > Scalar(0)) {
    const Scalar len = std::sqrt(len2);
    v1[0] /= len, v1[1] /= len;
  } else {  // b = 0 and a, d equal after rounding (float): the axes are eigenvectors
    v1[0] = a >= d ? Scalar(1) : Scalar(0);
    v1[1] = a >= d ? Scalar(0) : Scalar(1);
  }
  const Scalar v2[2] = {-v1[1], v1[0]};
  const Scalar s1 = std::max(l1, floor), s2 = std::max(l2, floor);
  Eigen::Matrix<Scalar, 2, 2> out;
  out(0, 0) = s1 * v1[0] * v1[0] + s2 * v2[0] * v2[0];
  out(1, 1) = s1 * v1[1] * v1[1] + s2 * v2[1] * v2[1];
  out(0, 1) = out(1, 0) = s1 * v1[0] * v1[1] + s2 * v2[0] * v2[1];  // exactly symmetric
  return out;
}

/// Derivatives of the log of the (DARK-modulated) map on the 3x3 stencil about c = (cx, cy):
/// the gradient g, the Hessian H, and (-H)^-1 when the stencil is strictly concave.
template <typename Scalar>
struct LogDerivatives {
  Eigen::Matrix<Scalar, 2, 1> gradient;
  Eigen::Matrix<Scalar, 2, 2> hessian;
  Eigen::Matrix<Scalar, 2, 2> neg_inverse;  ///< (-H)^-1, positive definite when `concave`
  bool concave = false;
};

template <typename Scalar>
LogDerivatives<Scalar> log_derivatives(const Scalar (&blurred)[3][3], Scalar score) {
  // log of values clamped away from 0, relative to the peak: a zero or negative blurred value
  // (a spike over a negative floor, on signed maps) reads as a very sharp fall-off. The
  // denorm_min floor keeps it positive where 1e-10 of a tiny float peak underflows to 0.
  const Scalar tiny = std::max(std::max(score, std::numeric_limits<Scalar>::min()) * Scalar(1e-10),
                               std::numeric_limits<Scalar>::denorm_min());
  Scalar l[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) l[i][j] = std::log(std::max(blurred[i][j], tiny));
  LogDerivatives<Scalar> d;
  d.gradient(0) = Scalar(0.5) * (l[1][2] - l[1][0]);
  d.gradient(1) = Scalar(0.5) * (l[2][1] - l[0][1]);
  d.hessian(0, 0) = l[1][2] - Scalar(2) * l[1][1] + l[1][0];
  d.hessian(1, 1) = l[2][1] - Scalar(2) * l[1][1] + l[0][1];
  d.hessian(0, 1) = d.hessian(1, 0) = Scalar(0.25) * (l[2][2] - l[2][0] - l[0][2] + l[0][0]);
  const Scalar det = d.hessian(0, 0) * d.hessian(1, 1) - d.hessian(0, 1) * d.hessian(1, 0);
  d.concave = d.hessian(0, 0) < 0 && d.hessian(1, 1) < 0 && det > 0 && std::isfinite(det);
  d.neg_inverse(0, 0) = -d.hessian(1, 1) / det;
  d.neg_inverse(0, 1) = d.hessian(0, 1) / det;
  d.neg_inverse(1, 0) = d.hessian(1, 0) / det;
  d.neg_inverse(1, 1) = -d.hessian(0, 0) / det;
  return d;
}

/// c + (-H)^-1 g: the Newton step of the log map from the stencil centre.
template <typename Scalar>
Eigen::Matrix<Scalar, 2, 1> newton_point(TensorIndex cx, TensorIndex cy, const LogDerivatives<Scalar>& d) {
  const Eigen::Matrix<Scalar, 2, 2>& m = d.neg_inverse;
  return Eigen::Matrix<Scalar, 2, 1>(static_cast<Scalar>(cx) + (m(0, 0) * d.gradient(0) + m(0, 1) * d.gradient(1)),
                                     static_cast<Scalar>(cy) + (m(1, 0) * d.gradient(0) + m(1, 1) * d.gradient(1)));
}

/// Refinement::QuarterOffset (Newell et al., the usual HRNet post-processing): a quarter pixel
/// from the peak towards the higher neighbour, per axis.
template <typename Scalar, typename T>
Eigen::Matrix<Scalar, 2, 1> refine_quarter_offset(const Plane<T>& plane, TensorIndex px, TensorIndex py) {
  Eigen::Matrix<Scalar, 2, 1> xy(static_cast<Scalar>(px), static_cast<Scalar>(py));
  if (px > 0 && px < plane.width - 1) {
    const float d = plane.at(py, px + 1) - plane.at(py, px - 1);
    xy(0) += d > 0 ? Scalar(0.25) : (d < 0 ? Scalar(-0.25) : Scalar(0));
  }
  if (py > 0 && py < plane.height - 1) {
    const float d = plane.at(py + 1, px) - plane.at(py - 1, px);
    xy(1) += d > 0 ? Scalar(0.25) : (d < 0 ? Scalar(-0.25) : Scalar(0));
  }
  return xy;
}

/// Refinement::Dark (Zhang et al., CVPR 2020; mmpose's refine_keypoints_dark): the Newton
/// step of the log of the modulated map, from the stencil centre.
template <typename Scalar>
Eigen::Matrix<Scalar, 2, 1> refine_dark(TensorIndex cx, TensorIndex cy, const LogDerivatives<Scalar>& d) {
  return heatmap::newton_point(cx, cy, d);
}

/// Refinement::SoftArgmax: the centroid of the non-negative values in a window symmetric
/// about the peak, shrunk near the borders (a clipped window is biased inward).
template <typename Scalar, typename T>
Eigen::Matrix<Scalar, 2, 1> refine_soft_argmax(const Plane<T>& plane, TensorIndex px, TensorIndex py,
                                               TensorIndex radius) {
  const TensorIndex r_x = std::min<TensorIndex>({radius, px, plane.width - 1 - px});
  const TensorIndex r_y = std::min<TensorIndex>({radius, py, plane.height - 1 - py});
  Scalar sum = 0, sum_x = 0, sum_y = 0;
  for (TensorIndex y = py - r_y; y <= py + r_y; ++y)
    for (TensorIndex x = px - r_x; x <= px + r_x; ++x) {
      const Scalar w = std::max(Scalar(0), static_cast<Scalar>(plane.at(y, x)));
      sum += w;
      sum_x += w * static_cast<Scalar>(x);
      sum_y += w * static_cast<Scalar>(y);
    }
  if (sum > 0) return Eigen::Matrix<Scalar, 2, 1>(sum_x / sum, sum_y / sum);  // sum >= peak > 0
  return Eigen::Matrix<Scalar, 2, 1>(static_cast<Scalar>(px), static_cast<Scalar>(py));
}

/// Refinement::GaussianFit: the centre of the isotropic Gaussian fitted to the map around
/// the peak (px, py) by weighted least squares on its log (Caruana's log-parabola fit with
/// Guo's weights w = h^2, the inverse variance of log h under additive noise):
///     log h(x, y) = a + b x + c y + d (x^2 + y^2),   centre = -(b, c) / (2 d),
/// over the pixels within `radius` of the peak holding more than 5% of it (and, on a
/// `saturated` plateau, less than the peak: clipped pixels carry no shape). Pixels a
/// silhouette cut to (near) zero carry (almost) no weight, so a blob cut on one side still
/// fits its own centre, where DARK's symmetric blur and 3x3 stencil are pulled towards the
/// uncut side. `fallback` when the fit is not a concave paraboloid.
template <typename Scalar, typename T>
Eigen::Matrix<Scalar, 2, 1> refine_gaussian_fit(const Plane<T>& plane, TensorIndex px, TensorIndex py,
                                                TensorIndex radius, Scalar peak, bool saturated,
                                                const Eigen::Matrix<Scalar, 2, 1>& fallback) {
  const double floor = 0.05 * static_cast<double>(peak);
  Eigen::Matrix<double, 4, 4> normal = Eigen::Matrix<double, 4, 4>::Zero();
  Eigen::Matrix<double, 4, 1> rhs = Eigen::Matrix<double, 4, 1>::Zero();
  int used = 0;
  for (TensorIndex y = std::max<TensorIndex>(0, py - radius); y <= std::min(plane.height - 1, py + radius); ++y)
    for (TensorIndex x = std::max<TensorIndex>(0, px - radius); x <= std::min(plane.width - 1, px + radius); ++x) {
      const double h = static_cast<double>(static_cast<Scalar>(plane.at(y, x)));
      if (!(h > floor) || (saturated && !(h < static_cast<double>(peak)))) continue;
      const double u = static_cast<double>(x - px), v = static_cast<double>(y - py);  // about the peak
      const double f[4] = {1, u, v, u * u + v * v};
      const double w = h * h, target = std::log(h);
      for (int i = 0; i < 4; ++i) {
        rhs(i) += w * f[i] * target;
        for (int j = 0; j < 4; ++j) normal(i, j) += w * f[i] * f[j];
      }
      ++used;
    }
  if (used < 5 || !linalg::cholesky(normal)) return fallback;
  linalg::cholesky_solve(normal, rhs);  // rhs = (a, b, c, d)
  if (!(rhs(3) < 0) || !std::isfinite(rhs(1)) || !std::isfinite(rhs(2))) return fallback;
  return Eigen::Matrix<Scalar, 2, 1>(static_cast<Scalar>(static_cast<double>(px) - rhs(1) / (2 * rhs(3))),
                                     static_cast<Scalar>(static_cast<double>(py) - rhs(2) / (2 * rhs(3))));
}

/// The map's own spread in heatmap px^2: the modulated map's (-H)^-1, minus what the blur
/// added along each axis at the sub-pixel phase, with eigenvalues floored at min_variance.
template <typename Scalar>
Eigen::Matrix<Scalar, 2, 2> covariance(TensorIndex cx, TensorIndex cy, const LogDerivatives<Scalar>& d,
                                       const Scalar* wx, int rx, const Scalar* wy, int ry, Scalar sigma,
                                       Scalar min_variance) {
  const Eigen::Matrix<Scalar, 2, 1> newton = heatmap::newton_point(cx, cy, d);
  const Scalar phase_x = std::clamp(newton(0) - static_cast<Scalar>(cx), Scalar(-1), Scalar(1));
  const Scalar phase_y = std::clamp(newton(1) - static_cast<Scalar>(cy), Scalar(-1), Scalar(1));
  Eigen::Matrix<Scalar, 2, 2> cov = d.neg_inverse;
  cov(0, 0) -= heatmap::blur_variance(wx, rx, phase_x, sigma);
  cov(1, 1) -= heatmap::blur_variance(wy, ry, phase_y, sigma);
  return heatmap::floor_eigenvalues(cov, min_variance);
}

/// The pixels sharing the maximum, found from p = (px, py), the first maximum in row-major
/// order (so no earlier row holds one): their count, bounding box and coordinate moments,
/// and whether they form one region whose rows are single runs, each touching (8-connected)
/// the previous row's run. Stops at the first sign of a second region, and as soon as the
/// region's bounding box is wider or taller than `max_extent` px (the target window):
/// `oversized`, and the moments cover only the rows read. So an all-zero or constant map
/// (Flat either way) reads one row here, not the rest of the map. Called only when a
/// neighbour of p equals the maximum, so unique peaks never pay for this second pass.
struct Plateau {
  bool single_region = true;
  bool oversized = false;  ///< wider or taller than max_extent; the rest of the fields are partial
  TensorIndex count = 0;
  TensorIndex x0 = 0, x1 = -1, y0 = 0, y1 = -1;
  double mean_x = 0, mean_y = 0, var_x = 0, var_y = 0, cov_xy = 0;
};

template <typename T>
Plateau plateau(const Plane<T>& plane, TensorIndex py, float max_value, TensorIndex max_extent) {
  Plateau r;
  r.x0 = plane.width;
  r.y0 = py;
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  TensorIndex prev_a = 0, prev_b = -1;
  bool ended = false;
  for (TensorIndex y = py; y < plane.height && r.single_region && !r.oversized; ++y) {
    TensorIndex a = -1, b = -1;
    int runs = 0;
    bool in_run = false;
    for (TensorIndex x = 0; x < plane.width; ++x) {
      if (plane.at(y, x) != max_value) {
        in_run = false;
        continue;
      }
      if (!in_run && ++runs == 1) a = x;
      in_run = true;
      if (runs == 1) b = x;
      ++r.count;
      const double fx = static_cast<double>(x), fy = static_cast<double>(y);
      sx += fx, sy += fy, sxx += fx * fx, syy += fy * fy, sxy += fx * fy;
    }
    if (runs == 0) {
      ended = true;
      continue;
    }
    const bool touches = y == py || (a <= prev_b + 1 && prev_a <= b + 1);
    if (runs > 1 || ended || !touches) r.single_region = false;
    r.x0 = std::min(r.x0, a);
    r.x1 = std::max(r.x1, b);
    r.y1 = y;
    r.oversized = r.x1 - r.x0 + 1 > max_extent || r.y1 - r.y0 + 1 > max_extent;
    prev_a = a, prev_b = b;
  }
  const double n = static_cast<double>(r.count);
  r.mean_x = sx / n, r.mean_y = sy / n;
  r.var_x = std::max(0.0, sxx / n - r.mean_x * r.mean_x);
  r.var_y = std::max(0.0, syy / n - r.mean_y * r.mean_y);
  r.cov_xy = sxy / n - r.mean_x * r.mean_y;
  return r;
}

/// Finite, positive definite, with a finite determinant in Scalar (an extreme min_variance
/// or codec scale can underflow or overflow it in float): what the PnP weights need.
template <typename Scalar>
bool positive_definite(const Eigen::Matrix<Scalar, 2, 2>& c) {
  const Scalar det = c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0);
  return c(0, 0) > 0 && c(1, 1) > 0 && det > 0 && std::isfinite(det) && std::isfinite(c(0, 0)) &&
         std::isfinite(c(1, 1)) && std::isfinite(c(0, 1));
}

/// The covariance of a uniform distribution over the plateau's pixels, heatmap px^2.
template <typename Scalar>
Eigen::Matrix<Scalar, 2, 2> plateau_covariance(const Plateau& plateau, Scalar min_variance) {
  const Scalar quantisation = Scalar(1) / Scalar(12);  // uniform within each pixel
  Eigen::Matrix<Scalar, 2, 2> cov;
  cov << static_cast<Scalar>(plateau.var_x) + quantisation, static_cast<Scalar>(plateau.cov_xy),
      static_cast<Scalar>(plateau.cov_xy), static_cast<Scalar>(plateau.var_y) + quantisation;
  return heatmap::floor_eigenvalues(cov, min_variance);
}

/// The signed-map rule (file comment): some entry is below -tolerance * max(peak, 0). `min`
/// is the scan's minimum (exact whenever it is negative). An infinite tolerance accepts every
/// finite map (and is not multiplied: inf * 0 would be NaN).
template <typename Scalar>
bool too_negative(Scalar min, Scalar peak, Scalar tolerance) {
  if (!(min < 0) || tolerance == std::numeric_limits<Scalar>::infinity()) return false;
  return min < -tolerance * std::max(peak, Scalar(0));
}

/// One map: scan, validity checks, the chosen refinement, the clamp to the peak's pixel
/// neighbourhood, and the covariance. Each refinement is its own function above.
template <typename Scalar, typename T>
DecodedKeypoint<Scalar> decode_one(const Plane<T>& plane, const HeatmapGrid<Scalar>& codec,
                                   const DecodeOptions<Scalar>& options, const DecodePlan<Scalar>& plan) {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  DecodedKeypoint<Scalar> kp;
  kp.xy = kp.xy_hm = Vector2(nan, nan);
  auto fail = [&](DecodeFailure reason) {
    kp.valid = false;
    kp.reason = reason;
    kp.covariance = Eigen::Matrix<Scalar, 2, 2>::Zero();
    return kp;
  };

  const ScanResult scan = heatmap::scan(plane);
  if (scan.non_finite) return fail(DecodeFailure::NonFinite);
  kp.score = static_cast<Scalar>(scan.max_value);
  if (heatmap::too_negative(static_cast<Scalar>(scan.min_value), kp.score, options.negative_tolerance))
    return fail(DecodeFailure::Negative);
  if (scan.peak_x < 0) return fail(DecodeFailure::Flat);
  const TensorIndex px = scan.peak_x, py = scan.peak_y, width = plane.width, height = plane.height;
  // A neighbour shares the maximum: a plateau (the first maximum has none before it in
  // row-major order, so only the right and lower neighbours can).
  bool shared = px + 1 < width && plane.at(py, px + 1) == scan.max_value;
  for (TensorIndex x = std::max<TensorIndex>(0, px - 1); py + 1 < height && x <= std::min(width - 1, px + 1); ++x)
    shared = shared || plane.at(py + 1, x) == scan.max_value;
  TensorIndex cx0 = px, cy0 = py;  // the refinement's centre pixel
  Plateau plateau;
  if (shared) {
    plateau = heatmap::plateau(plane, py, scan.max_value, plan.plateau_max_extent);
    if (!plateau.single_region || plateau.oversized) return fail(DecodeFailure::Flat);
    // Refine from the plateau pixel nearest its centroid (ties of a quantised peak, as in
    // bf16, are plateaus of 2-3 pixels: DARK from there is as exact as from a unique peak).
    const auto rx0 = static_cast<TensorIndex>(std::lround(plateau.mean_x));
    const auto ry0 = static_cast<TensorIndex>(std::lround(plateau.mean_y));
    if (plane.at(ry0, rx0) == scan.max_value) cx0 = rx0, cy0 = ry0;
    kp.on_border = plateau.x0 == 0 || plateau.y0 == 0 || plateau.x1 == width - 1 || plateau.y1 == height - 1;
    kp.plateau_pixels = static_cast<int>(plateau.count);
  } else {
    kp.on_border = px == 0 || py == 0 || px == width - 1 || py == height - 1;
    kp.plateau_pixels = 1;
  }
  kp.peak_hm = Eigen::Vector2i(static_cast<int>(cx0), static_cast<int>(cy0));
  kp.xy_hm = Vector2(static_cast<Scalar>(cx0), static_cast<Scalar>(cy0));
  kp.xy = codec.heatmap_to_crop(kp.xy_hm);
  if (!(kp.score > options.min_score)) return fail(DecodeFailure::LowScore);
  if (kp.on_border && options.reject_border_peaks) return fail(DecodeFailure::PeakOnBorder);

  // The modulated log map's derivatives on the 3x3 stencil about c (p, moved inward on the border).
  const TensorIndex cx = std::clamp<TensorIndex>(cx0, 1, width - 2);
  const TensorIndex cy = std::clamp<TensorIndex>(cy0, 1, height - 2);
  Scalar wx[2 * kMaxBlurRadius + 1], wy[2 * kMaxBlurRadius + 1];
  const int rx = heatmap::axis_kernel(plan, cx, width, wx);
  const int ry = heatmap::axis_kernel(plan, cy, height, wy);
  Scalar blurred[3][3];
  if constexpr (std::is_same<T, Float16>::value) {
    // fp16: convert the window the blur reads once (F16C where the CPU has it), not per tap.
    constexpr int kWindow = 3 + 2 * 8;
    if (rx <= 8 && ry <= 8) {
      float window[kWindow * kWindow];
      const TensorIndex x0 = cx - 1 - rx, y0 = cy - 1 - ry, w = 3 + 2 * rx, h = 3 + 2 * ry;
      heatmap::window_to_float(plane, x0, y0, w, h, window);
      const Plane<float> local{window, h, w, w, 1};
      heatmap::blurred_stencil(local, 1 + rx, 1 + ry, rx, ry, wx, wy, blurred);
    } else {
      heatmap::blurred_stencil(plane, cx, cy, rx, ry, wx, wy, blurred);
    }
  } else {
    heatmap::blurred_stencil(plane, cx, cy, rx, ry, wx, wy, blurred);
  }
  const LogDerivatives<Scalar> d = heatmap::log_derivatives(blurred, kp.score);
  if (!d.concave && shared) {
    // A plateau wider than the blur: flat at its centre, so the centroid it is.
    kp.xy_hm = Vector2(static_cast<Scalar>(plateau.mean_x), static_cast<Scalar>(plateau.mean_y));
    kp.xy = codec.heatmap_to_crop(kp.xy_hm);
    kp.covariance = codec.heatmap_to_crop_covariance(heatmap::plateau_covariance(plateau, options.min_variance));
    if (!heatmap::positive_definite(kp.covariance)) return fail(DecodeFailure::NotConcave);
    kp.valid = true;
    kp.reason = DecodeFailure::None;
    return kp;
  }
  if (!d.concave) return fail(DecodeFailure::NotConcave);

  Vector2 xy_hm = kp.xy_hm;
  switch (options.refinement) {
    case Refinement::Argmax: break;
    case Refinement::QuarterOffset: xy_hm = heatmap::refine_quarter_offset<Scalar>(plane, cx0, cy0); break;
    case Refinement::Dark: xy_hm = heatmap::refine_dark(cx, cy, d); break;
    case Refinement::SoftArgmax: xy_hm = heatmap::refine_soft_argmax<Scalar>(plane, cx0, cy0, plan.soft_radius); break;
    case Refinement::GaussianFit:
      xy_hm = heatmap::refine_gaussian_fit(plane, cx0, cy0, plan.fit_radius, kp.score, shared,
                                           heatmap::refine_dark(cx, cy, d));
      break;
  }
  const Scalar half = Scalar(0.5);
  xy_hm(0) = std::clamp(xy_hm(0), std::max(static_cast<Scalar>(cx0) - 1, -half),
                        std::min(static_cast<Scalar>(cx0) + 1, static_cast<Scalar>(width) - half));
  xy_hm(1) = std::clamp(xy_hm(1), std::max(static_cast<Scalar>(cy0) - 1, -half),
                        std::min(static_cast<Scalar>(cy0) + 1, static_cast<Scalar>(height) - half));

  kp.xy_hm = xy_hm;
  kp.xy = codec.heatmap_to_crop(xy_hm);
  const Eigen::Matrix<Scalar, 2, 2> cov_hm =
      heatmap::covariance(cx, cy, d, wx, rx, wy, ry, codec.sigma, options.min_variance);
  // A spread wider than the map itself: the map does not localise the keypoint (and such
  // variances overflow the determinant downstream).
  const double map_extent2 = static_cast<double>(width) * static_cast<double>(width) +
                             static_cast<double>(height) * static_cast<double>(height);
  if (!(static_cast<double>(cov_hm(0, 0)) + static_cast<double>(cov_hm(1, 1)) <= map_extent2))
    return fail(DecodeFailure::NotConcave);
  kp.covariance = codec.heatmap_to_crop_covariance(cov_hm);
  kp.valid = detail::linalg::all_finite(kp.xy) && heatmap::positive_definite(kp.covariance);
  kp.reason = kp.valid ? DecodeFailure::None : DecodeFailure::NotConcave;
  if (!kp.valid) kp.covariance = Eigen::Matrix<Scalar, 2, 2>::Zero();
  return kp;
}

template <typename Scalar>
Status check_decode_args(const HeatmapGrid<Scalar>& codec, const DecodeOptions<Scalar>& options, TensorIndex height,
                         TensorIndex width) {
  if (Status status = codec.check_maps(height, width, "decode_heatmaps", "heatmaps"); !status) return status;
  return options.validate("decode_heatmaps");
}

template <typename Scalar, typename T>
void decode_maps(const HeatmapGrid<Scalar>& codec, const TensorView<T, 3>& heatmaps,
                 const DecodeOptions<Scalar>& options, const DecodePlan<Scalar>& plan, DecodedKeypoint<Scalar>* out) {
  using Element = std::remove_const_t<T>;
  for (TensorIndex k = 0; k < heatmaps.extent(0); ++k) {
    Plane<Element> plane;
    plane.data = heatmaps.data() + k * heatmaps.stride(0);
    plane.height = heatmaps.extent(1);
    plane.width = heatmaps.extent(2);
    plane.stride_y = heatmaps.stride(1);
    plane.stride_x = heatmaps.stride(2);
    out[k] = heatmap::decode_one(plane, codec, options, plan);
  }
}

template <typename Scalar>
void to_image(const CropTransform<Scalar>& crop, DecodedKeypoint<Scalar>* keypoints, TensorIndex count) {
  for (TensorIndex k = 0; k < count; ++k) {
    DecodedKeypoint<Scalar>& kp = keypoints[k];
    kp.xy = crop.crop_to_image(kp.xy);  // NaN stays NaN for invalid maps without a peak
    kp.covariance = crop.crop_to_image_covariance(kp.covariance);
  }
}

}  // namespace heatmap
}  // namespace detail

/// Decodes `heatmaps`, [K, H, W] or the batch [N, K, H, W] (T = float, Float16 or BFloat16,
/// const or not; any strides), into `out[0..K)` (batch: image n's keypoint k at n K + k),
/// which the caller provides. Fails (writing nothing) when the codec or an option is
/// invalid, the view is null or empty, `out` is null, or H x W differs from the codec's
/// heatmap. Bad maps are not failures: they give valid = false. No heap allocation.
template <typename Scalar, typename T, int Rank>
Status decode_heatmaps(const HeatmapGrid<Scalar>& codec, const TensorView<T, Rank>& heatmaps,
                       const DecodeOptions<Scalar>& options,
                       typename detail::NonDeduced<DecodedKeypoint<Scalar>*>::type out) {
  static_assert(Rank == 3 || Rank == 4, "decode_heatmaps: heatmaps are [K, H, W] or [N, K, H, W]");
  Status status = validate_view(heatmaps, "decode_heatmaps: heatmaps");
  if (!status) return status;
  status = detail::heatmap::check_decode_args(codec, options, heatmaps.extent(Rank - 2), heatmaps.extent(Rank - 1));
  if (!status) return status;
  if (out == nullptr) return Status(ErrorCode::InvalidArgument, "decode_heatmaps: out (the keypoint storage) is null");
  const detail::heatmap::DecodePlan<Scalar> plan = detail::heatmap::make_plan(codec, options);
  if constexpr (Rank == 4) {
    for (TensorIndex n = 0; n < heatmaps.extent(0); ++n)
      detail::heatmap::decode_maps(codec, heatmaps[n], options, plan, out + n * heatmaps.extent(1));
  } else {
    detail::heatmap::decode_maps(codec, heatmaps, options, plan, out);
  }
  return Status::ok();
}

/// [K, H, W] or [N, K, H, W] -> a vector of K (or N K) keypoints.
template <typename Scalar, typename T, int Rank>
Expected<std::vector<DecodedKeypoint<Scalar>>> decode_heatmaps(const HeatmapGrid<Scalar>& codec,
                                                               const TensorView<T, Rank>& heatmaps,
                                                               const DecodeOptions<Scalar>& options = {}) {
  static_assert(Rank == 3 || Rank == 4, "decode_heatmaps: heatmaps are [K, H, W] or [N, K, H, W]");
  Status status = validate_view(heatmaps, "decode_heatmaps: heatmaps");
  if (!status) return status.error();
  const TensorIndex count = Rank == 3 ? heatmaps.extent(0) : heatmaps.extent(0) * heatmaps.extent(1);
  std::vector<DecodedKeypoint<Scalar>> keypoints(static_cast<std::size_t>(count));
  status = decode_heatmaps(codec, heatmaps, options, keypoints.data());
  if (!status) return status.error();
  return keypoints;
}

/// Decodes straight to image px: xy = crop.crop_to_image(xy_crop), covariance
/// crop.crop_to_image_covariance(C_crop); xy_hm stays in heatmap px. [K, H, W] only (one
/// crop per image). No heap allocation.
template <typename Scalar, typename T>
Status decode_heatmaps_to_image(const HeatmapGrid<Scalar>& codec, const TensorView<T, 3>& heatmaps,
                                const CropTransform<Scalar>& crop, const DecodeOptions<Scalar>& options,
                                typename detail::NonDeduced<DecodedKeypoint<Scalar>*>::type out) {
  Status status = decode_heatmaps(codec, heatmaps, options, out);
  if (!status) return status;
  detail::heatmap::to_image(crop, out, heatmaps.extent(0));
  return Status::ok();
}

template <typename Scalar, typename T>
Expected<std::vector<DecodedKeypoint<Scalar>>> decode_heatmaps_to_image(const HeatmapGrid<Scalar>& codec,
                                                                        const TensorView<T, 3>& heatmaps,
                                                                        const CropTransform<Scalar>& crop,
                                                                        const DecodeOptions<Scalar>& options = {}) {
  auto keypoints = decode_heatmaps(codec, heatmaps, options);
  if (!keypoints) return keypoints.error();
  detail::heatmap::to_image(crop, keypoints->data(), heatmaps.extent(0));
  return keypoints;
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_DECODE(EXTERN, S)                                                              \
  EXTERN template Status DecodeOptions<S>::validate(const char*) const;                                     \
  EXTERN template Status decode_heatmaps(const HeatmapGrid<S>&, const TensorView<const float, 3>&,          \
                                         const DecodeOptions<S>&, DecodedKeypoint<S>*);                     \
  EXTERN template Status decode_heatmaps(const HeatmapGrid<S>&, const TensorView<const float, 4>&,          \
                                         const DecodeOptions<S>&, DecodedKeypoint<S>*);                     \
  EXTERN template Expected<std::vector<DecodedKeypoint<S>>> decode_heatmaps(                                \
      const HeatmapGrid<S>&, const TensorView<const float, 3>&, const DecodeOptions<S>&);                   \
  EXTERN template Status decode_heatmaps_to_image(const HeatmapGrid<S>&, const TensorView<const float, 3>&, \
                                                  const CropTransform<S>&, const DecodeOptions<S>&,         \
                                                  DecodedKeypoint<S>*);                                     \
  EXTERN template Expected<std::vector<DecodedKeypoint<S>>> decode_heatmaps_to_image(                       \
      const HeatmapGrid<S>&, const TensorView<const float, 3>&, const CropTransform<S>&, const DecodeOptions<S>&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_DECODE(extern, float)
HEATPOSE_INSTANTIATE_DECODE(extern, double)
#endif

}  // namespace heatpose
