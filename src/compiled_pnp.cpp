// heatpose compiled mode: EPnP, PnP RANSAC and the LM refinement for float and double.
#include <heatpose/refine/refine_pose.hpp>
#include <heatpose/robust/pnp_ransac.hpp>
#include <heatpose/solvers/epnp.hpp>

namespace heatpose {
HEATPOSE_INSTANTIATE_EPNP(, float)
HEATPOSE_INSTANTIATE_EPNP(, double)
HEATPOSE_INSTANTIATE_PNP_RANSAC(, float)
HEATPOSE_INSTANTIATE_PNP_RANSAC(, double)
HEATPOSE_INSTANTIATE_REFINE(, float)
HEATPOSE_INSTANTIATE_REFINE(, double)
}  // namespace heatpose
