// heatpose compiled mode (CMake HEATPOSE_COMPILED=ON): the pipeline's, the heatmap
// decoder's and the target renderer's instantiations for float and double, compiled once
// here instead of in every translation unit that calls them. The lists live beside each template, in its header.
#include <heatpose/heatmap/decode.hpp>
#include <heatpose/heatmap/render.hpp>
#include <heatpose/pipeline/estimate_pose.hpp>
#include <heatpose/pipeline/estimate_pose_rgbd.hpp>

namespace heatpose {
HEATPOSE_INSTANTIATE_PIPELINE(, float)
HEATPOSE_INSTANTIATE_PIPELINE(, double)
HEATPOSE_INSTANTIATE_PIPELINE_RGBD(, float)
HEATPOSE_INSTANTIATE_PIPELINE_RGBD(, double)
HEATPOSE_INSTANTIATE_DECODE(, float)
HEATPOSE_INSTANTIATE_DECODE(, double)
HEATPOSE_INSTANTIATE_RENDER(, float)
HEATPOSE_INSTANTIATE_RENDER(, double)
}  // namespace heatpose
