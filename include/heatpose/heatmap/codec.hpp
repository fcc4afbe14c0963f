// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file heatmap/codec.hpp
/// `HeatmapCodec`: one object that owns both directions of a network's heatmap convention,
/// as mmpose's codecs do. It is the grid (grid.hpp: sizes, alignment, sigma, truncation, as
/// public fields) plus how training targets are drawn (`target`) and how maps are read back
/// (`decoding`: the refinement matched to those targets, and the map checks). Training
/// encodes with it and deployment decodes with the same object, so the two cannot drift
/// apart; a model's manifest stores all of it.
///
///   HeatmapCodecD codec;                            // 256 px crops, 64 px maps, DARK
///   codec.encode(keypoints_crop, targets);          // [K, H, W] training targets
///   auto keypoints = codec.decode(network_output);  // the same convention, back
///
/// The free functions take a codec too: `render_heatmaps(codec, keypoints, out)` draws with
/// `codec.target` and `decode_heatmaps(codec, maps)` reads with `codec.decoding`; an explicit
/// options argument (`decode_heatmaps(codec, maps, options)`) reads the grid only and uses
/// those options for that call.
///
/// Which decoder matches a network depends on how it was trained, so the codec records it
/// (`decoding.refinement`; a model's manifest stores the one measured best on its maps), and
/// `decoder_mismatch(codec, refinement)` says why another refinement is not the matched one.
/// On peak-on-pixel targets the offset a network outputs is its own: the target puts 1 on
/// the pixel nearest the keypoint, so where the image leaves that pixel uncertain the loss's
/// optimum spreads the peak over the candidates, and the blob's centre follows the keypoint.
/// Argmax ignores that; GaussianFit reads it, and pixels a silhouette cut to zero weigh
/// nothing in its fit. A refinement that reads the blob as an uncut symmetric Gaussian (DARK,
/// QuarterOffset, SoftArgmax) takes the cut for an offset, so those are the mismatches there.
/// On Gaussians around the sub-pixel keypoint argmax discards up to half a heatmap pixel they
/// carry. Any other refinement is consistent with the target style but not the one recorded.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "heatpose/core/crop.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/tensor_view.hpp"
#include "heatpose/heatmap/decode.hpp"
#include "heatpose/heatmap/grid.hpp"
#include "heatpose/heatmap/render.hpp"

namespace heatpose {

template <typename Scalar>
struct HeatmapCodec : HeatmapGrid<Scalar> {
  HeatmapTargetOptions target;     ///< how encode() draws targets
  DecodeOptions<Scalar> decoding;  ///< how decode() reads maps (the refinement matched to `target`, checks)

  /// The grid's checks, then the decoding options' ("HeatmapCodec.decoding: ...").
  Status validate() const;

  /// The grid part (what render.hpp / decode.hpp read).
  const HeatmapGrid<Scalar>& grid() const { return *this; }

  /// Training targets for 2xK (or 2 x N K) crop-px keypoints into [K, H, W] (or [N, K, H, W]).
  template <typename Derived, int Rank>
  Status encode(const Eigen::MatrixBase<Derived>& keypoints_crop, const TensorView<float, Rank>& out,
                RenderedKeypoint<Scalar>* results = nullptr) const {
    return render_heatmaps(grid(), keypoints_crop, out, target, results);
  }

  /// Keypoints in crop px from [K, H, W] (or [N, K, H, W]) maps, into caller storage.
  template <typename T, int Rank>
  Status decode(const TensorView<T, Rank>& heatmaps, DecodedKeypoint<Scalar>* out) const {
    return decode_heatmaps(grid(), heatmaps, decoding, out);
  }

  /// As above, returning the keypoints.
  template <typename T, int Rank>
  Expected<std::vector<DecodedKeypoint<Scalar>>> decode(const TensorView<T, Rank>& heatmaps) const {
    return decode_heatmaps(grid(), heatmaps, decoding);
  }

  /// Keypoints in image px from one detection's [K, H, W] maps and its crop.
  template <typename T>
  Status decode_to_image(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop,
                         DecodedKeypoint<Scalar>* out) const {
    return decode_heatmaps_to_image(grid(), heatmaps, crop, decoding, out);
  }
};

template <typename Scalar>
auto HeatmapCodec<Scalar>::validate() const -> Status {
  if (Status s = HeatmapGrid<Scalar>::validate(); !s) return s;
  return decoding.validate("HeatmapCodec.decoding");
}
using HeatmapCodecF = HeatmapCodec<float>;
using HeatmapCodecD = HeatmapCodec<double>;

/// Why a refinement is not the decoder matched to a codec's targets (`decoder_mismatch`).
enum class DecoderMismatch {
  None,                   ///< the matched decoder
  UncutBlobOnPixelPeaks,  ///< DARK / QuarterOffset / SoftArgmax on peak-on-pixel targets: reads a cut blob as an offset
  ArgmaxOnSubpixel,       ///< argmax on sub-pixel Gaussian targets: discards up to half a heatmap px
  NotRecorded,            ///< fits the target style, but the codec records another refinement as matched
};

inline constexpr const char* to_string(DecoderMismatch reason) noexcept {
  switch (reason) {
    case DecoderMismatch::None: return "matched";
    case DecoderMismatch::UncutBlobOnPixelPeaks:
      return "the targets put the peak on the nearest pixel, so the blob's offset is what the network learned, and a "
             "silhouette cuts it on one side: this refinement reads the blob as an uncut symmetric Gaussian and takes "
             "the cut for an offset (argmax or GaussianFit match these targets)";
    case DecoderMismatch::ArgmaxOnSubpixel:
      return "the targets are Gaussians around the sub-pixel keypoint: argmax discards up to half a heatmap pixel "
             "of what they carry";
    case DecoderMismatch::NotRecorded:
      return "not the refinement the codec records as matched to its targets (codec.decoding.refinement)";
  }
  return "unknown";
}

/// The target style's rule alone: peak-on-pixel targets (CenterNet, the paper) match argmax
/// and GaussianFit, the refinement robust to blobs cut by a silhouette; Gaussians around the
/// sub-pixel keypoint match any sub-pixel refinement.
inline constexpr DecoderMismatch decoder_mismatch(const HeatmapTargetOptions& target, Refinement refinement) noexcept {
  if (target.peak_on_pixel)
    return refinement == Refinement::Argmax || refinement == Refinement::GaussianFit
               ? DecoderMismatch::None
               : DecoderMismatch::UncutBlobOnPixelPeaks;
  return refinement == Refinement::Argmax ? DecoderMismatch::ArgmaxOnSubpixel : DecoderMismatch::None;
}

/// Decoding `codec`'s maps with `refinement`: the target style's rule first, then whether it
/// is the refinement the codec records (`codec.decoding.refinement`). `None` for the
/// recorded refinement when the record itself follows the rule.
template <typename Scalar>
DecoderMismatch decoder_mismatch(const HeatmapCodec<Scalar>& codec, Refinement refinement) noexcept {
  if (const DecoderMismatch rule = decoder_mismatch(codec.target, refinement); rule != DecoderMismatch::None)
    return rule;
  return refinement == codec.decoding.refinement ? DecoderMismatch::None : DecoderMismatch::NotRecorded;
}

/// render_heatmaps / decode_heatmaps with the codec's own target style and decoding options
/// (caller storage: the members encode / decode).
template <typename Scalar, typename Derived, int Rank>
Expected<std::vector<RenderedKeypoint<Scalar>>> render_heatmaps(const HeatmapCodec<Scalar>& codec,
                                                                const Eigen::MatrixBase<Derived>& keypoints_crop,
                                                                const TensorView<float, Rank>& out) {
  return render_heatmaps(codec.grid(), keypoints_crop, out, codec.target);
}
template <typename Scalar, typename T, int Rank>
Expected<std::vector<DecodedKeypoint<Scalar>>> decode_heatmaps(const HeatmapCodec<Scalar>& codec,
                                                               const TensorView<T, Rank>& heatmaps) {
  return codec.decode(heatmaps);
}
template <typename Scalar, typename T>
Expected<std::vector<DecodedKeypoint<Scalar>>> decode_heatmaps_to_image(const HeatmapCodec<Scalar>& codec,
                                                                        const TensorView<T, 3>& heatmaps,
                                                                        const CropTransform<Scalar>& crop) {
  return decode_heatmaps_to_image(codec.grid(), heatmaps, crop, codec.decoding);
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_CODEC(EXTERN, S)                                                                   \
  EXTERN template Status HeatmapCodec<S>::validate() const;                                                     \
  EXTERN template DecoderMismatch decoder_mismatch(const HeatmapCodec<S>&, Refinement) noexcept;                \
  EXTERN template Expected<std::vector<RenderedKeypoint<S>>> render_heatmaps(                                   \
      const HeatmapCodec<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 2, Eigen::Dynamic>>&,                    \
      const TensorView<float, 3>&);                                                                             \
  EXTERN template Expected<std::vector<RenderedKeypoint<S>>> render_heatmaps(                                   \
      const HeatmapCodec<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 2, Eigen::Dynamic>>&,                    \
      const TensorView<float, 4>&);                                                                             \
  EXTERN template Expected<std::vector<DecodedKeypoint<S>>> decode_heatmaps(const HeatmapCodec<S>&,             \
                                                                            const TensorView<const float, 3>&); \
  EXTERN template Expected<std::vector<DecodedKeypoint<S>>> decode_heatmaps(const HeatmapCodec<S>&,             \
                                                                            const TensorView<const float, 4>&); \
  EXTERN template Expected<std::vector<DecodedKeypoint<S>>> decode_heatmaps_to_image(                           \
      const HeatmapCodec<S>&, const TensorView<const float, 3>&, const CropTransform<S>&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_CODEC(extern, float)
HEATPOSE_INSTANTIATE_CODEC(extern, double)
#endif

}  // namespace heatpose
