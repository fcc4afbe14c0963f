// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file pipeline/parallel.hpp
/// Batches on several threads: the batched `estimate_pose` (and, from
/// heatmap/decode_parallel.hpp, `decode_heatmaps` of [N, K, H, W] maps), split over
/// `ParallelOptions::threads` std::threads (each takes the next detection, one workspace per
/// thread). Every detection runs exactly the serial code, so
/// the results are bit-identical to the serial calls whatever the thread count or pool.
/// With `ParallelOptions::pool` the batch runs on a ThreadPool the caller keeps (no thread
/// started per call); without, threads are started per call (tens of microseconds each).
/// Not in the umbrella header: including it costs <thread>.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "heatpose/core/camera_list.hpp"
#include "heatpose/core/detail/parallel.hpp"
#include "heatpose/core/thread_pool.hpp"
#include "heatpose/heatmap/decode_parallel.hpp"
#include "heatpose/pipeline/estimate_pose.hpp"

namespace heatpose {

/// The batched estimate_pose ([N, K, H, W] heatmaps, one crop per detection) on threads.
/// Results as from the serial batch: one per detection, in order, bit-identical.
template <typename Scalar, typename T, template <typename> class CameraT, typename D3>
std::vector<PipelineResult<Scalar>> estimate_pose(const TensorView<T, 4>& heatmaps,
                                                  const std::vector<CropTransform<Scalar>>& crops,
                                                  const CameraT<Scalar>& camera,
                                                  const Eigen::MatrixBase<D3>& keypoints_3d,
                                                  const PipelineOptions<Scalar>& options,
                                                  const ParallelOptions& parallel) {
  if (!validate_view(heatmaps, "estimate_pose: heatmaps") ||
      static_cast<TensorIndex>(crops.size()) != heatmaps.extent(0))
    return estimate_pose(heatmaps, crops, camera, keypoints_3d, options);  // the serial form reports why
  const auto n = static_cast<std::ptrdiff_t>(heatmaps.extent(0));
  std::vector<PipelineResult<Scalar>> results(static_cast<std::size_t>(n));
  std::vector<PipelineWorkspace<Scalar>> workspaces(
      static_cast<std::size_t>(detail::parallel_thread_count(parallel.threads, parallel.pool, n)));
  detail::parallel_for(n, parallel.threads, parallel.pool, [&](int thread, std::ptrdiff_t i) {
    results[static_cast<std::size_t>(i)] =
        estimate_pose(heatmaps[static_cast<TensorIndex>(i)], crops[static_cast<std::size_t>(i)], camera, keypoints_3d,
                      options, workspaces[static_cast<std::size_t>(thread)]);
  });
  return results;
}

/// Compiled mode: see HEATPOSE_INSTANTIATE_PIPELINE_PARALLEL; the camera overloads, per camera model.
#define HEATPOSE_INSTANTIATE_PIPELINE_PARALLEL_CAMERA(EXTERN, S, C)                             \
  EXTERN template std::vector<PipelineResult<S>> estimate_pose(                                 \
      const TensorView<const float, 4>&, const std::vector<CropTransform<S>>&, const C<S>&,     \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, const PipelineOptions<S>&, \
      const ParallelOptions&);
/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_PIPELINE_PARALLEL(EXTERN, S) \
  HEATPOSE_FOR_EACH_CAMERA(HEATPOSE_INSTANTIATE_PIPELINE_PARALLEL_CAMERA, EXTERN, S)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_PIPELINE_PARALLEL(extern, float)
HEATPOSE_INSTANTIATE_PIPELINE_PARALLEL(extern, double)
#endif

}  // namespace heatpose
