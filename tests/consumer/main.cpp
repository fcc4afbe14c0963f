// Uses heatpose the way an outside project would, through the umbrella header: renders the
// Gaussian targets of 12 projected keypoints into a crop, recovers the pose with
// estimate_pose, pose_from_keypoints and solve_pnp_ransac, and checks them. In compiled mode
// (HEATPOSE_COMPILED=ON) these calls resolve to heatpose_compiled's instantiations.
#include <heatpose/heatpose.hpp>

#include <cstdio>
#include <vector>

int main() {
  using namespace heatpose;
  const auto camera = linemod_camera<double>();
  const PoseD cam_T_obj = PoseD::from_axis_angle(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(10, -5, 800));
  Eigen::Matrix3Xd keypoints(3, 12);
  for (int k = 0; k < 12; ++k)
    keypoints.col(k) =
        Eigen::Vector3d(40.0 * ((k * 7) % 5 - 2) / 2, 35.0 * ((k * 3) % 4 - 1.5) / 1.5, 30.0 * (k % 3 - 1));
  const Eigen::Matrix2Xd uv = camera.project(cam_T_obj.apply(keypoints));

  const PnpRansacResult<double> ransac = solve_pnp_ransac(keypoints, uv, camera);
  if (!ransac) return std::puts(ransac.error().message.c_str()), 1;

  const Eigen::Vector2d lo = uv.rowwise().minCoeff(), hi = uv.rowwise().maxCoeff();
  auto crop = CropTransformD::from_box({lo.x() - 10, lo.y() - 10, hi.x() - lo.x() + 20, hi.y() - lo.y() + 20});
  if (!crop) return std::puts(crop.error().message.c_str()), 1;
  PipelineOptions<double> options;
  std::vector<float> maps(12 * 64 * 64);
  const Eigen::Matrix2Xd uv_crop = crop->image_to_crop(uv);
  auto rendered = render_heatmaps(options.codec, uv_crop, TensorView<float, 3>(maps.data(), {12, 64, 64}));
  if (!rendered) return std::puts(rendered.error().message.c_str()), 1;
  const PipelineResult<double> est =
      estimate_pose(TensorView<const float, 3>(maps.data(), {12, 64, 64}), *crop, camera, keypoints, options);
  if (!est) return std::puts(est.error().message.c_str()), 1;

  // The second stage alone, on keypoints from elsewhere (here the exact projections): the
  // same RANSAC, refinement, covariance and gate.
  ImageKeypoints<double> mine;
  mine.xy = uv;
  const KeypointPoseResult<double> own = pose_from_keypoints(mine, camera, keypoints);
  if (!own) return std::puts(own.error().message.c_str()), 1;
  if (!own.covariance.allFinite() || (own.pose.t - cam_T_obj.t).norm() > 1e-3)
    return std::puts("pose_from_keypoints"), 1;

  const double rotation_error = (est.pose.R - cam_T_obj.R).norm(),
               translation_error = (est.pose.t - cam_T_obj.t).norm();
  std::printf("heatpose %s: RANSAC |dR| %.2e; estimate_pose |dR| %.2e, |dt| %.3f mm (std %.2f mm along z)\n",
              version_string(), (ransac.pose.R - cam_T_obj.R).norm(), rotation_error, translation_error,
              est.translation_std.z());
  return (ransac.pose.R - cam_T_obj.R).norm() < 1e-6 && rotation_error < 0.02 && translation_error < 10 ? 0 : 1;
}
