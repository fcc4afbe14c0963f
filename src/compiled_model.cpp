// heatpose compiled mode, for float and double: the core types' checks (PinholeCamera::validate,
// CropTransform::from_box, Pose::from_matrix, the lens models' validation and undistortion),
// mesh I/O, surface sampling, FPS, curvature, CPS, the point-set helpers and ObjectModel.
#include <heatpose/core/camera.hpp>
#include <heatpose/core/crop.hpp>
#include <heatpose/core/fisheye_camera.hpp>
#include <heatpose/core/opencv_camera.hpp>
#include <heatpose/core/pose.hpp>
#include <heatpose/io/mesh.hpp>
#include <heatpose/metrics/object_model.hpp>
#include <heatpose/sampling/cps.hpp>
#include <heatpose/sampling/curvature.hpp>
#include <heatpose/sampling/fps.hpp>
#include <heatpose/sampling/surface.hpp>
#include <heatpose/spatial/points.hpp>

namespace heatpose {
HEATPOSE_INSTANTIATE_CAMERA(, float)
HEATPOSE_INSTANTIATE_CAMERA(, double)
HEATPOSE_INSTANTIATE_CROP(, float)
HEATPOSE_INSTANTIATE_CROP(, double)
HEATPOSE_INSTANTIATE_POSE(, float)
HEATPOSE_INSTANTIATE_POSE(, double)
HEATPOSE_INSTANTIATE_OPENCV_CAMERA(, float)
HEATPOSE_INSTANTIATE_OPENCV_CAMERA(, double)
HEATPOSE_INSTANTIATE_FISHEYE_CAMERA(, float)
HEATPOSE_INSTANTIATE_FISHEYE_CAMERA(, double)
HEATPOSE_INSTANTIATE_MESH_IO(, float)
HEATPOSE_INSTANTIATE_MESH_IO(, double)
HEATPOSE_INSTANTIATE_SURFACE(, float)
HEATPOSE_INSTANTIATE_SURFACE(, double)
HEATPOSE_INSTANTIATE_FPS(, float)
HEATPOSE_INSTANTIATE_FPS(, double)
HEATPOSE_INSTANTIATE_CURVATURE(, float)
HEATPOSE_INSTANTIATE_CURVATURE(, double)
HEATPOSE_INSTANTIATE_CPS(, float)
HEATPOSE_INSTANTIATE_CPS(, double)
HEATPOSE_INSTANTIATE_POINTS(, float)
HEATPOSE_INSTANTIATE_POINTS(, double)
HEATPOSE_INSTANTIATE_OBJECT_MODEL(, float)
HEATPOSE_INSTANTIATE_OBJECT_MODEL(, double)
}  // namespace heatpose
