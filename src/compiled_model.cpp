// heatpose compiled mode: mesh I/O, surface sampling, FPS, curvature, CPS and ObjectModel for
// float and double.
#include <heatpose/io/mesh.hpp>
#include <heatpose/metrics/object_model.hpp>
#include <heatpose/sampling/cps.hpp>
#include <heatpose/sampling/curvature.hpp>
#include <heatpose/sampling/fps.hpp>
#include <heatpose/sampling/surface.hpp>

namespace heatpose {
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
HEATPOSE_INSTANTIATE_OBJECT_MODEL(, float)
HEATPOSE_INSTANTIATE_OBJECT_MODEL(, double)
}  // namespace heatpose
