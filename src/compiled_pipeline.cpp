// heatpose compiled mode (CMake HEATPOSE_COMPILED=ON): the RGB pipeline (estimate_pose, its
// two stages, the gate, the threaded batch) for float and double and each camera model,
// compiled once here instead of in every translation unit that calls it. The lists live
// beside each template, in its header.
#include <heatpose/pipeline/estimate_pose.hpp>
#include <heatpose/pipeline/gate.hpp>
#include <heatpose/pipeline/keypoints.hpp>
#include <heatpose/pipeline/parallel.hpp>

namespace heatpose {
HEATPOSE_INSTANTIATE_PIPELINE(, float)
HEATPOSE_INSTANTIATE_PIPELINE(, double)
HEATPOSE_INSTANTIATE_PIPELINE_PARALLEL(, float)
HEATPOSE_INSTANTIATE_PIPELINE_PARALLEL(, double)
HEATPOSE_INSTANTIATE_GATE(, float)
HEATPOSE_INSTANTIATE_GATE(, double)
HEATPOSE_INSTANTIATE_KEYPOINTS(, float)
HEATPOSE_INSTANTIATE_KEYPOINTS(, double)
}  // namespace heatpose
