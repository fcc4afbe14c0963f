// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file pipeline/keypoints.hpp
/// `ImageKeypoints`: the pipeline's middle stage, K 2D keypoints in IMAGE px with what the
/// pose solver weighs them by, from any source: a heatmap decoder (decode_image_keypoints),
/// another decoder, or keypoints undistorted by the caller's own code.
///
///   heatmaps --decode_image_keypoints--> ImageKeypoints --pose_from_keypoints--> pose
///
/// Keypoint k corresponds to 3D keypoint k (column k of keypoints_3d).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/crop.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/tensor_view.hpp"
#include "heatpose/heatmap/decode.hpp"
#include "heatpose/heatmap/codec.hpp"
#include "heatpose/robust/ransac.hpp"

namespace heatpose {

/// K keypoints in image px. `xy` is required; the other members are optional: empty means
/// "all valid", "all scores 1" and "identity information (1 px^2 isotropic noise)".
template <typename Scalar>
struct ImageKeypoints {
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> xy;           ///< 2xK, image px (pixel centres at integers)
  std::vector<Eigen::Matrix<Scalar, 2, 2>> information;  ///< K inverse covariances, image px^-2 (symmetric PSD)
  std::vector<Scalar> scores;                            ///< K confidences >= 0 (PROSAC order, refinement weights)
  InlierMask valid;                                      ///< K flags: false = missing, never used

  Eigen::Index size() const { return xy.cols(); }

  /// InvalidArgument naming the member and the index (prefixed by `who`); every entry a
  /// solver reads is checked: sizes K, finite valid positions, finite scores >= 0, symmetric
  /// PSD finite information matrices on valid keypoints.
  Status validate(const char* who) const {
    const auto name = [who] { return std::string(who) + ": keypoints."; };
    const Eigen::Index k = size();
    const auto size_error = [&](const char* member, std::size_t got) {
      return Status(ErrorCode::InvalidArgument, name() + member + " has " + std::to_string(got) +
                                                    " entries for K = " + std::to_string(k) + " keypoints (or 0)");
    };
    if (!information.empty() && static_cast<Eigen::Index>(information.size()) != k)
      return size_error("information", information.size());
    if (!scores.empty() && static_cast<Eigen::Index>(scores.size()) != k) return size_error("scores", scores.size());
    if (valid.size() != 0 && valid.size() != k) return size_error("valid", static_cast<std::size_t>(valid.size()));
    for (Eigen::Index i = 0; i < k; ++i) {
      if (!is_valid(i)) continue;
      const auto at = [&](const char* what) {
        return Status(ErrorCode::InvalidArgument, name() + what + " of keypoint " + std::to_string(i));
      };
      if (!(std::isfinite(static_cast<double>(xy(0, i))) && std::isfinite(static_cast<double>(xy(1, i)))))
        return at("xy is not finite (mark it invalid instead)");
      if (!scores.empty()) {
        const double s = static_cast<double>(scores[static_cast<std::size_t>(i)]);
        if (!(std::isfinite(s) && s >= 0)) return at("score is negative or not finite");
      }
      if (!information.empty()) {
        const auto& m = information[static_cast<std::size_t>(i)];
        const double a = static_cast<double>(m(0, 0)), b = static_cast<double>(m(0, 1));
        const double c = static_cast<double>(m(1, 0)), d = static_cast<double>(m(1, 1));
        const double norm = std::abs(a) + std::abs(b) + std::abs(c) + std::abs(d);
        if (!std::isfinite(norm) || a < 0 || d < 0 || a * d - b * c < -1e-12 * norm * norm ||
            std::abs(b - c) > 1e-6 * (std::abs(a) + std::abs(d) + 1e-300))
          return at("information is not a finite symmetric positive semi-definite matrix");
      }
    }
    return Status::ok();
  }

  bool is_valid(Eigen::Index i) const { return valid.size() == 0 || valid[i]; }
  Scalar score(Eigen::Index i) const { return scores.empty() ? Scalar(1) : scores[static_cast<std::size_t>(i)]; }
};
using ImageKeypointsF = ImageKeypoints<float>;
using ImageKeypointsD = ImageKeypoints<double>;

/// Decoded keypoints (image px, as from decode_heatmaps_to_image) -> ImageKeypoints: the
/// information matrix is the inverse covariance; a keypoint whose peak is on the heatmap's
/// border keeps its position with its covariance times `border_variance_scale` (>= 1: its
/// stencil sits one pixel inward and the true peak may lie off the map, so it counts less,
/// not nothing); a keypoint is valid when the decoder says so and its covariance has a
/// finite positive determinant in Scalar (absurd codec scales can overflow it in float).
template <typename Scalar>
void to_image_keypoints(const DecodedKeypoint<Scalar>* decoded, Eigen::Index count, Scalar border_variance_scale,
                        ImageKeypoints<Scalar>& out) {
  out.xy.resize(2, count);
  out.information.resize(static_cast<std::size_t>(count));
  out.scores.resize(static_cast<std::size_t>(count));
  out.valid = InlierMask::Constant(count, false);
  for (Eigen::Index k = 0; k < count; ++k) {
    const DecodedKeypoint<Scalar>& kp = decoded[k];
    const auto s = static_cast<std::size_t>(k);
    out.xy.col(k) = kp.xy;
    out.scores[s] = kp.score;
    const auto& c = kp.covariance;
    const Scalar det = c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0);
    Eigen::Matrix<Scalar, 2, 2>& info = out.information[s];
    info.setZero();
    const bool usable = kp.valid && std::isfinite(static_cast<double>(kp.xy.x())) &&
                        std::isfinite(static_cast<double>(kp.xy.y())) && std::isfinite(det) && det > 0 &&
                        std::isfinite(static_cast<double>(kp.score)) && kp.score >= 0;
    if (!usable) {
      if (!(std::isfinite(static_cast<double>(kp.xy.x())) && std::isfinite(static_cast<double>(kp.xy.y()))))
        out.xy.col(k).setZero();
      out.scores[s] = std::isfinite(static_cast<double>(kp.score)) && kp.score >= 0 ? kp.score : Scalar(0);
      continue;
    }
    info(0, 0) = c(1, 1) / det, info(1, 1) = c(0, 0) / det;
    info(0, 1) = info(1, 0) = -Scalar(0.5) * (c(0, 1) + c(1, 0)) / det;
    if (kp.on_border) info /= border_variance_scale;
    out.valid[k] = detail::linalg::all_finite(info);
    if (!out.valid[k]) info.setZero();
  }
}

/// Stage 1 of estimate_pose: one detection's [K, H, W] heatmaps -> decoded keypoints in
/// image px (`decoded`, K entries) and ImageKeypoints, read with `codec.decoding`. The crop
/// must be the one the network saw: its size must be the codec's input size (a 128 px crop of
/// a 256 px codec would scale every keypoint by 2 and give a wrong pose), and the maps must be
/// the codec's size. A keypoint whose peak is not above `min_score` (nor the codec's own
/// `decoding.min_score`) is invalid (DecodeFailure::LowScore), never passed to PnP; one on the
/// map's border keeps its covariance times `border_variance_scale` (>= 1).
template <typename Scalar, typename T>
Status decode_image_keypoints(const HeatmapCodec<Scalar>& codec, const TensorView<T, 3>& heatmaps,
                              const CropTransform<Scalar>& crop, Scalar min_score, Scalar border_variance_scale,
                              std::vector<DecodedKeypoint<Scalar>>& decoded, ImageKeypoints<Scalar>& out) {
  if (Status s = validate_view(heatmaps, "estimate_pose: heatmaps"); !s) return s;
  if (crop.width() != codec.input_width || crop.height() != codec.input_height)
    return Status(ErrorCode::InvalidArgument,
                  "estimate_pose: the crop is " + std::to_string(crop.width()) + "x" + std::to_string(crop.height()) +
                      " px (width x height) but the codec's input is " + std::to_string(codec.input_width) + "x" +
                      std::to_string(codec.input_height) +
                      " px: make the crop at the codec's input size (CropOptions::output_width/height)");
  const auto finite_positive = [](Scalar v) { return std::isfinite(static_cast<double>(v)) && v > 0; };
  if (!finite_positive(crop.scale_x()) || !finite_positive(crop.scale_y()) ||
      !std::isfinite(static_cast<double>(crop.left())) || !std::isfinite(static_cast<double>(crop.top())))
    return Status(ErrorCode::InvalidArgument,
                  "estimate_pose: crop must have finite edges and finite scales > 0 (crop px per image px)");
  if (!(std::isfinite(static_cast<double>(border_variance_scale)) && border_variance_scale >= 1))
    return Status(ErrorCode::InvalidArgument, "estimate_pose: border_variance_scale must be finite and >= 1");
  if (std::isnan(static_cast<double>(min_score)))
    return Status(ErrorCode::InvalidArgument, "estimate_pose: min_keypoint_score must not be NaN");
  DecodeOptions<Scalar> decoding = codec.decoding;
  decoding.min_score = std::max(decoding.min_score, min_score);
  decoded.resize(static_cast<std::size_t>(heatmaps.extent(0)));
  if (Status s = decode_heatmaps_to_image(codec.grid(), heatmaps, crop, decoding, decoded.data()); !s) return s;
  to_image_keypoints(decoded.data(), static_cast<Eigen::Index>(decoded.size()), border_variance_scale, out);
  return Status::ok();
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_KEYPOINTS(EXTERN, S)                                                                \
  EXTERN template void to_image_keypoints(const DecodedKeypoint<S>*, Eigen::Index, S, ImageKeypoints<S>&);       \
  EXTERN template Status decode_image_keypoints(const HeatmapCodec<S>&, const TensorView<const float, 3>&,       \
                                                const CropTransform<S>&, S, S, std::vector<DecodedKeypoint<S>>&, \
                                                ImageKeypoints<S>&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_KEYPOINTS(extern, float)
HEATPOSE_INSTANTIATE_KEYPOINTS(extern, double)
#endif

}  // namespace heatpose
