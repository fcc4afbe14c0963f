// heatpose compiled mode: the RGB-D pipeline (float depth maps and uint16 ones in mm) for
// float and double and each camera model.
#include <heatpose/pipeline/estimate_pose_rgbd.hpp>

namespace heatpose {
HEATPOSE_INSTANTIATE_PIPELINE_RGBD(, float)
HEATPOSE_INSTANTIATE_PIPELINE_RGBD(, double)
}  // namespace heatpose
