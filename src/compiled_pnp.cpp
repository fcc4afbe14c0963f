// heatpose compiled mode: EPnP, P3P, PnP RANSAC, the LM refinement and the pose covariance
// (each camera model), and the rigid solvers, for float and double.
#include <heatpose/refine/covariance.hpp>
#include <heatpose/refine/refine_pose.hpp>
#include <heatpose/robust/pnp_ransac.hpp>
#include <heatpose/robust/rigid_ransac.hpp>
#include <heatpose/solvers/epnp.hpp>
#include <heatpose/solvers/p3p.hpp>
#include <heatpose/solvers/rigid.hpp>

namespace heatpose {
HEATPOSE_INSTANTIATE_EPNP(, float)
HEATPOSE_INSTANTIATE_EPNP(, double)
HEATPOSE_INSTANTIATE_P3P(, float)
HEATPOSE_INSTANTIATE_P3P(, double)
HEATPOSE_INSTANTIATE_PNP_RANSAC(, float)
HEATPOSE_INSTANTIATE_PNP_RANSAC(, double)
HEATPOSE_INSTANTIATE_REFINE(, float)
HEATPOSE_INSTANTIATE_REFINE(, double)
HEATPOSE_INSTANTIATE_COVARIANCE(, float)
HEATPOSE_INSTANTIATE_COVARIANCE(, double)
HEATPOSE_INSTANTIATE_RIGID(, float)
HEATPOSE_INSTANTIATE_RIGID(, double)
HEATPOSE_INSTANTIATE_RIGID_RANSAC(, float)
HEATPOSE_INSTANTIATE_RIGID_RANSAC(, double)
}  // namespace heatpose
