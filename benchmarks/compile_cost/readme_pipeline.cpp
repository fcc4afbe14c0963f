// The README's pipeline snippet as one translation unit: what benchmarks/compile_cost.sh
// times at -O2 (estimate_pose + ObjectModel + mesh I/O + sampling, float heatmaps).
#include <heatpose/heatpose.hpp>

#include <cmath>
#include <cstdio>

using namespace heatpose;

int run_pipeline(const float* output_ptr, double x, double y, double w, double h, const PinholeCameraD& camera,
                 const PoseD& truth) {
  // Once per object: 50 keypoints on the CAD model (mm), and the model for scoring.
  auto mesh = read_mesh("obj_000001.ply");
  if (!mesh) return std::puts(mesh.error().message.c_str()), 1;
  auto surface = sample_surface(*mesh, 20000, {/*seed=*/1});
  if (!surface) return std::puts(surface.error().message.c_str()), 1;
  auto picks = farthest_point_sampling(surface->points, 50);
  if (!picks) return std::puts(picks.error().message.c_str()), 1;
  Eigen::Matrix3Xd keypoints_3d(3, 50);
  for (int k = 0; k < 50; ++k) keypoints_3d.col(k) = surface->points.col((*picks)[k]);
  auto model = ObjectModelD::create(mesh->vertices);
  if (!model) return std::puts(model.error().message.c_str()), 1;

  // Per detection: the crop the network saw, and its [K, H, W] output, wrapped without a copy.
  auto crop = CropTransformD::from_box({x, y, w, h});
  if (!crop) return std::puts(crop.error().message.c_str()), 1;
  TensorView<const float, 3> heatmaps(output_ptr, {50, 64, 64});
  PipelineOptions<double> options;
  PipelineResult<double> est = estimate_pose(heatmaps, *crop, camera, keypoints_3d, options);
  if (!est) return std::puts(est.error().message.c_str()), 1;
  double add = model->add(est.pose, truth).value_or(INFINITY);
  return add < model->threshold(0.1) ? 0 : 2;
}
