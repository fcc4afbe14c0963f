// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file pipeline/parallel.hpp
/// Batches on several threads: `decode_heatmaps` of [N, K, H, W] maps and the batched
/// `estimate_pose`, split over `ParallelOptions::threads` std::threads (each takes the next
/// detection, one workspace per thread). Every detection runs exactly the serial code, so
/// the results are bit-identical to the serial calls whatever the thread count or pool.
/// With `ParallelOptions::pool` the batch runs on a ThreadPool the caller keeps (no thread
/// started per call); without, threads are started per call (tens of microseconds each).
/// Not in the umbrella header: including it costs <thread>.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "heatpose/core/detail/parallel.hpp"
#include "heatpose/heatmap/decode.hpp"
#include "heatpose/pipeline/estimate_pose.hpp"

namespace heatpose {

struct ParallelOptions {
  /// Threads to use; <= 0: std::thread::hardware_concurrency(), or all of the pool's.
  /// Never more than N, nor than the pool's size.
  int threads = 0;
  /// The caller's pool to run on (not owned); null: start threads for the call.
  ThreadPool* pool = nullptr;
};

/// decode_heatmaps on [N, K, H, W] maps (N K keypoints into `out`, image n's keypoint k at
/// n K + k), images split over threads. Errors: as decode_heatmaps.
template <typename Scalar, typename T>
Status decode_heatmaps(const HeatmapCodec<Scalar>& codec, const TensorView<T, 4>& heatmaps,
                       const DecodeOptions<Scalar>& options,
                       typename detail::NonDeduced<DecodedKeypoint<Scalar>*>::type out, const ParallelOptions& parallel) {
  // Validate once, serially, so that a bad call fails the same way as the serial form.
  Status status = validate_view(heatmaps, "decode_heatmaps: heatmaps");
  if (!status) return status;
  status = detail::heatmap_check_decode_args(codec, options, heatmaps.extent(2), heatmaps.extent(3));
  if (!status) return status;
  if (out == nullptr) return Status(ErrorCode::InvalidArgument, "decode_heatmaps: out (the keypoint storage) is null");
  const detail::HeatmapDecodePlan<Scalar> plan = detail::heatmap_make_plan(codec, options);
  const TensorIndex k = heatmaps.extent(1);
  detail::parallel_for(static_cast<std::ptrdiff_t>(heatmaps.extent(0)), parallel.threads, parallel.pool, [&](int, std::ptrdiff_t n) {
    detail::heatmap_decode_maps(codec, heatmaps[static_cast<TensorIndex>(n)], options, plan,
                                out + static_cast<TensorIndex>(n) * k);
  });
  return Status::ok();
}

/// The batched estimate_pose ([N, K, H, W] heatmaps, one crop per detection) on threads.
/// Results as from the serial batch: one per detection, in order, bit-identical.
template <typename Scalar, typename T, template <typename> class CameraT, typename D3>
std::vector<PipelineResult<Scalar>> estimate_pose(const TensorView<T, 4>& heatmaps,
                                                const std::vector<CropTransform<Scalar>>& crops,
                                                const CameraT<Scalar>& camera,
                                                const Eigen::MatrixBase<D3>& keypoints_3d,
                                                const PipelineOptions<Scalar>& options,
                                                const ParallelOptions& parallel) {
  if (!validate_view(heatmaps, "estimate_pose: heatmaps") || static_cast<TensorIndex>(crops.size()) != heatmaps.extent(0))
    return estimate_pose(heatmaps, crops, camera, keypoints_3d, options);  // the serial form reports why
  const auto n = static_cast<std::ptrdiff_t>(heatmaps.extent(0));
  std::vector<PipelineResult<Scalar>> results(static_cast<std::size_t>(n));
  std::vector<PipelineWorkspace<Scalar>> workspaces(static_cast<std::size_t>(detail::parallel_thread_count(parallel.threads, parallel.pool, n)));
  detail::parallel_for(n, parallel.threads, parallel.pool, [&](int thread, std::ptrdiff_t i) {
    results[static_cast<std::size_t>(i)] =
        estimate_pose(heatmaps[static_cast<TensorIndex>(i)], crops[static_cast<std::size_t>(i)], camera, keypoints_3d,
                      options, workspaces[static_cast<std::size_t>(thread)]);
  });
  return results;
}

}  // namespace heatpose
