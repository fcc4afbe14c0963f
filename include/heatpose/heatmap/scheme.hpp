// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file heatmap/scheme.hpp
/// `HeatmapScheme`: one object that owns both directions of a network's heatmap convention,
/// as mmpose's codecs do: the geometry (`codec`: sizes, sigma, alignment), how training
/// targets are drawn (`target`) and how maps are read back (`decoding`: refinement, checks).
/// Training encodes with it and deployment decodes with the same object, so the two cannot
/// drift apart. `encode` / `decode` forward to render_heatmaps / decode_heatmaps.
///
///   HeatmapSchemeD scheme;                          // 256 px crops, 64 px maps, DARK
///   scheme.encode(keypoints_crop, targets);         // [K, H, W] training targets
///   auto keypoints = scheme.decode(network_output); // the same convention, back
#pragma once

#include <vector>

#include <Eigen/Core>

#include "heatpose/core/crop.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/tensor_view.hpp"
#include "heatpose/heatmap/codec.hpp"
#include "heatpose/heatmap/decode.hpp"
#include "heatpose/heatmap/render.hpp"

namespace heatpose {

template <typename Scalar>
struct HeatmapScheme {
  HeatmapCodec<Scalar> codec;      ///< crop <-> heatmap px, sigma: shared by both directions
  HeatmapTargetOptions target;     ///< how encode() draws targets
  DecodeOptions<Scalar> decoding;  ///< how decode() reads maps (refinement, checks)

  /// Training targets for 2xK (or 2 x N K) crop-px keypoints into [K, H, W] (or [N, K, H, W]).
  template <typename Derived, int Rank>
  Status encode(const Eigen::MatrixBase<Derived>& keypoints_crop, const TensorView<float, Rank>& out,
                RenderedKeypoint<Scalar>* results = nullptr) const {
    return render_heatmaps(codec, keypoints_crop, out, target, results);
  }

  /// Keypoints in crop px from [K, H, W] (or [N, K, H, W]) maps, into caller storage.
  template <typename T, int Rank>
  Status decode(const TensorView<T, Rank>& heatmaps, DecodedKeypoint<Scalar>* out) const {
    return decode_heatmaps(codec, heatmaps, decoding, out);
  }

  /// As above, returning the keypoints.
  template <typename T, int Rank>
  Expected<std::vector<DecodedKeypoint<Scalar>>> decode(const TensorView<T, Rank>& heatmaps) const {
    return decode_heatmaps(codec, heatmaps, decoding);
  }

  /// Keypoints in image px from one detection's [K, H, W] maps and its crop.
  template <typename T>
  Status decode_to_image(const TensorView<T, 3>& heatmaps, const CropTransform<Scalar>& crop,
                         DecodedKeypoint<Scalar>* out) const {
    return decode_heatmaps_to_image(codec, heatmaps, crop, decoding, out);
  }
};
using HeatmapSchemeF = HeatmapScheme<float>;
using HeatmapSchemeD = HeatmapScheme<double>;

}  // namespace heatpose
