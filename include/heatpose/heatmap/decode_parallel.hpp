// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file heatmap/decode_parallel.hpp
/// `decode_heatmaps` of [N, K, H, W] maps on several threads (`ParallelOptions`, from
/// core/thread_pool.hpp): the images are split over the threads, each decoded by exactly the
/// serial code with one plan made once, so the keypoints are bit-identical to the serial call
/// whatever the thread count or pool. Not in the umbrella header: including it costs <thread>.
/// pipeline/parallel.hpp includes it beside the batched estimate_pose.
#pragma once

#include <cstddef>

#include "heatpose/core/detail/parallel.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/tensor_view.hpp"
#include "heatpose/core/thread_pool.hpp"
#include "heatpose/heatmap/decode.hpp"

namespace heatpose {

/// decode_heatmaps on [N, K, H, W] maps (N K keypoints into `out`, image n's keypoint k at
/// n K + k), images split over threads. Errors: as decode_heatmaps.
template <typename Scalar, typename T>
Status decode_heatmaps(const HeatmapGrid<Scalar>& codec, const TensorView<T, 4>& heatmaps,
                       const DecodeOptions<Scalar>& options,
                       typename detail::NonDeduced<DecodedKeypoint<Scalar>*>::type out,
                       const ParallelOptions& parallel) {
  // Validate once, serially, so that a bad call fails the same way as the serial form.
  Status status = validate_view(heatmaps, "decode_heatmaps: heatmaps");
  if (!status) return status;
  status = detail::heatmap::check_decode_args(codec, options, heatmaps.extent(2), heatmaps.extent(3));
  if (!status) return status;
  if (out == nullptr) return Status(ErrorCode::InvalidArgument, "decode_heatmaps: out (the keypoint storage) is null");
  const detail::heatmap::DecodePlan<Scalar> plan = detail::heatmap::make_plan(codec, options);
  const TensorIndex k = heatmaps.extent(1);
  const auto images = static_cast<std::ptrdiff_t>(heatmaps.extent(0));
  detail::parallel_for(images, parallel.threads, parallel.pool, [&](int, std::ptrdiff_t n) {
    detail::heatmap::decode_maps(codec, heatmaps[static_cast<TensorIndex>(n)], options, plan,
                                 out + static_cast<TensorIndex>(n) * k);
  });
  return Status::ok();
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_DECODE_PARALLEL(EXTERN, S)                                            \
  EXTERN template Status decode_heatmaps(const HeatmapGrid<S>&, const TensorView<const float, 4>&, \
                                         const DecodeOptions<S>&, DecodedKeypoint<S>*, const ParallelOptions&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_DECODE_PARALLEL(extern, float)
HEATPOSE_INSTANTIATE_DECODE_PARALLEL(extern, double)
#endif

}  // namespace heatpose
