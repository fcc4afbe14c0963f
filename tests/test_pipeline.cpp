// End to end: synthetic frames of the demo object -> simulated heatmaps -> estimate_pose,
// checked against the ground-truth pose (ADD, rotation and translation errors).
#include <catch2/catch.hpp>

#include <heatpose/metrics/add.hpp>
#include <heatpose/metrics/errors.hpp>
#include <heatpose/pipeline/estimate_pose.hpp>
#include <heatpose/pipeline/estimate_pose_rgbd.hpp>
#include <heatpose/sampling/fps.hpp>
#include <heatpose/sampling/surface.hpp>
#include <heatpose/spatial/points.hpp>
#include <heatpose/synth/demo_setup.hpp>
#include <heatpose/synth/scene.hpp>
#include <heatpose/synth/shapes.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace heatpose;

namespace {

struct Fixture : synth::DemoSetup<double> {
  explicit Fixture(int k = 32) : synth::DemoSetup<double>(setup(k)) {}

  static synth::DemoSetup<double> setup(int k) {
    auto s = synth::make_demo_setup<double>(k, 4000, 7);
    REQUIRE(s);
    return std::move(*s);
  }

  synth::SyntheticFrame<double> frame(const synth::SceneOptions<double>& scene, std::mt19937_64& rng) const {
    auto f = synth::make_frame(mesh.vertices, mesh.faces, keypoints, camera, codec, scene, rng);
    REQUIRE(f);
    return std::move(*f);
  }
};

synth::SceneOptions<double> clean_scene() {
  synth::SceneOptions<double> s;
  s.network.position_noise_px = 0;
  s.network.background_noise = 0;
  s.network.occluded_amplitude = 1;
  s.box_jitter = 0;
  s.depth_noise_at_1000 = 0;
  s.depth_dropout = 0;
  return s;
}

}  // namespace

TEST_CASE("estimate_pose: clean heatmaps give the true pose", "[pipeline]") {
  const Fixture fx;
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 8; ++trial) {
    const auto frame = fx.frame(clean_scene(), rng);
    const auto est = estimate_pose(frame.heatmap_view(), frame.crop, fx.camera, fx.keypoints);
    REQUIRE(est);
    REQUIRE(est.num_used == 32);
    REQUIRE(est.num_inliers >= 30);
    REQUIRE(rotation_error_deg(est.pose, frame.cam_T_obj) < 0.2);
    REQUIRE(translation_error(est.pose, frame.cam_T_obj) < 2.0);  // mm at 600-1100 mm
    const auto add = add_error(fx.mesh.vertices, est.pose, frame.cam_T_obj);
    REQUIRE(add);
    REQUIRE(*add < 0.01 * fx.diameter);
    // Decoded keypoints are in image px and match the true projections.
    for (int k = 0; k < 32; ++k) {
      const auto& kp = est.keypoints[static_cast<std::size_t>(k)];
      REQUIRE(kp.valid);
      REQUIRE((kp.xy - frame.keypoints_image.col(k)).norm() < 0.05);
    }
  }
}

TEST_CASE("estimate_pose: noisy heatmaps with outliers and missing keypoints", "[pipeline]") {
  const Fixture fx;
  std::mt19937_64 rng(2);
  synth::SceneOptions<double> scene;
  scene.network.position_noise_px = 2.0;
  scene.network.outlier_rate = 0.3;
  scene.network.spurious_peak_rate = 0.1;
  scene.network.missing_rate = 0.1;
  int correct_ours = 0, correct_paper = 0;
  const int frames = 20;
  for (int trial = 0; trial < frames; ++trial) {
    const auto frame = fx.frame(scene, rng);
    const auto ours = estimate_pose(frame.heatmap_view(), frame.crop, fx.camera, fx.keypoints);
    const auto paper =
        estimate_pose(frame.heatmap_view(), frame.crop, fx.camera, fx.keypoints, PipelineOptions<double>::paper());
    if (ours && *add_error(fx.mesh.vertices, ours.pose, frame.cam_T_obj) < 0.1 * fx.diameter) ++correct_ours;
    if (paper && *add_error(fx.mesh.vertices, paper.pose, frame.cam_T_obj) < 0.1 * fx.diameter) ++correct_paper;
    if (ours) {
      // Inlier flags are for the returned pose and only on used keypoints.
      int count = 0;
      for (Eigen::Index k = 0; k < ours.inliers.size(); ++k) {
        if (ours.inliers[k]) REQUIRE(ours.used[k]);
        count += ours.inliers[k];
      }
      REQUIRE(count == ours.num_inliers);
    }
  }
  INFO("ours " << correct_ours << "/" << frames << ", paper config " << correct_paper << "/" << frames);
  REQUIRE(correct_ours >= frames - 2);
  REQUIRE(correct_ours >= correct_paper);
}

TEST_CASE("estimate_pose: RGB-D lifts keypoints and refines depth jointly", "[pipeline][rgbd]") {
  const Fixture fx;
  std::mt19937_64 rng(3);
  synth::SceneOptions<double> scene;
  scene.network.position_noise_px = 3.0;  // poor 2D keypoints: depth must help along z
  double rgb_z = 0, rgbd_z = 0;
  int rgbd_ok = 0;
  const int frames = 12;
  for (int trial = 0; trial < frames; ++trial) {
    const auto frame = fx.frame(scene, rng);
    const auto rgb = estimate_pose(frame.heatmap_view(), frame.crop, fx.camera, fx.keypoints);
    const auto rgbd = estimate_pose(frame.heatmap_view(), frame.crop, fx.camera, fx.keypoints, frame.view.depth_view());
    REQUIRE(rgb);
    REQUIRE(rgbd);
    REQUIRE(rgbd.depth_inliers.size() == 32);
    rgb_z += std::abs(rgb.pose.t.z() - frame.cam_T_obj.t.z());
    rgbd_z += std::abs(rgbd.pose.t.z() - frame.cam_T_obj.t.z());
    if (*add_error(fx.mesh.vertices, rgbd.pose, frame.cam_T_obj) < 0.1 * fx.diameter) ++rgbd_ok;
  }
  INFO("mean |dz| RGB " << rgb_z / frames << " mm, RGB-D " << rgbd_z / frames << " mm");
  REQUIRE(rgbd_ok == frames);
  REQUIRE(rgbd_z < rgb_z);
}

TEST_CASE("estimate_pose: integer depth maps and an empty depth map", "[pipeline][rgbd]") {
  const Fixture fx(16);
  std::mt19937_64 rng(4);
  const auto frame = fx.frame(clean_scene(), rng);
  std::vector<std::uint16_t> depth_mm(frame.clean_depth.size());
  for (std::size_t i = 0; i < depth_mm.size(); ++i)
    depth_mm[i] = static_cast<std::uint16_t>(std::lround(frame.clean_depth[i]));
  const TensorView<const std::uint16_t, 2> depth(depth_mm.data(), {frame.view.height, frame.view.width});
  const auto est = estimate_pose(frame.heatmap_view(), frame.crop, fx.camera, fx.keypoints, depth);
  REQUIRE(est);
  REQUIRE(translation_error(est.pose, frame.cam_T_obj) < 3.0);
  // No depth at all: the RGB answer survives.
  std::vector<float> zeros(frame.clean_depth.size(), 0.f);
  const auto no_depth = estimate_pose(frame.heatmap_view(), frame.crop, fx.camera, fx.keypoints,
                                      TensorView<const float, 2>(zeros.data(), {frame.view.height, frame.view.width}));
  REQUIRE(no_depth);
  REQUIRE(rotation_error_deg(no_depth.pose, frame.cam_T_obj) < 0.3);
}

TEST_CASE("estimate_pose: batch equals single calls; fp16 maps agree with float", "[pipeline]") {
  const Fixture fx(16);
  std::mt19937_64 rng(5);
  synth::SceneOptions<double> scene;
  const auto a = fx.frame(scene, rng);
  const auto b = fx.frame(scene, rng);
  const std::size_t per = a.heatmaps.size();
  std::vector<float> batch(2 * per);
  std::copy(a.heatmaps.begin(), a.heatmaps.end(), batch.begin());
  std::copy(b.heatmaps.begin(), b.heatmaps.end(), batch.begin() + static_cast<std::ptrdiff_t>(per));
  const TensorView<const float, 4> view(batch.data(), {2, 16, 64, 64});
  const auto results = estimate_pose(view, std::vector<CropTransformD>{a.crop, b.crop}, fx.camera, fx.keypoints);
  REQUIRE(results.size() == 2);
  const auto single_b = estimate_pose(b.heatmap_view(), b.crop, fx.camera, fx.keypoints);
  REQUIRE(results[1]);
  REQUIRE(single_b);
  REQUIRE((results[1].pose.t - single_b.pose.t).norm() == 0);
  REQUIRE(results[1].num_inliers == single_b.num_inliers);

  std::vector<Float16> halves(per);
  for (std::size_t i = 0; i < per; ++i) halves[i] = to_float16(a.heatmaps[i]);
  const auto half =
      estimate_pose(TensorView<const Float16, 3>(halves.data(), {16, 64, 64}), a.crop, fx.camera, fx.keypoints);
  const auto full = estimate_pose(a.heatmap_view(), a.crop, fx.camera, fx.keypoints);
  REQUIRE(half);
  REQUIRE(full);
  REQUIRE(rotation_error_deg(half.pose, full.pose) < 0.2);
  REQUIRE(translation_error(half.pose, full.pose) < 2.0);
}

TEST_CASE("estimate_pose: bad input is a clear error, never a pose", "[pipeline]") {
  const Fixture fx(16);
  std::mt19937_64 rng(6);
  const auto frame = fx.frame(clean_scene(), rng);
  // K mismatch.
  const Eigen::Matrix3Xd too_few = fx.keypoints.leftCols(15);
  auto r = estimate_pose(frame.heatmap_view(), frame.crop, fx.camera, too_few);
  REQUIRE_FALSE(r);
  REQUIRE_THAT(r.error().message, Catch::Contains("16 heatmaps but 15"));
  // NaN keypoint.
  Eigen::Matrix3Xd nan_kp = fx.keypoints;
  nan_kp(1, 3) = std::nan("");
  REQUIRE_FALSE(estimate_pose(frame.heatmap_view(), frame.crop, fx.camera, nan_kp));
  // Invalid camera.
  REQUIRE_FALSE(estimate_pose(frame.heatmap_view(), frame.crop, PinholeCameraD{0, 1, 0, 0}, fx.keypoints));
  // Null view.
  REQUIRE_FALSE(estimate_pose(TensorView<const float, 3>(nullptr, {16, 64, 64}), frame.crop, fx.camera, fx.keypoints));
  // Wrong heatmap size for the codec.
  REQUIRE_FALSE(estimate_pose(TensorView<const float, 3>(frame.heatmaps.data(), {16, 32, 128}), frame.crop, fx.camera,
                              fx.keypoints));
  // All maps flat: no keypoint, a NoConsensus failure naming the count.
  std::vector<float> flat(frame.heatmaps.size(), 0.f);
  r = estimate_pose(TensorView<const float, 3>(flat.data(), {16, 64, 64}), frame.crop, fx.camera, fx.keypoints);
  REQUIRE_FALSE(r);
  REQUIRE(r.error().code == ErrorCode::NoConsensus);
  REQUIRE_THAT(r.error().message, Catch::Contains("only 0 of 16"));
  REQUIRE(r.pose.R == Eigen::Matrix3d::Identity());
  // NaN maps: invalid keypoints, never NaN poses.
  std::vector<float> nan_maps(frame.heatmaps.size(), std::nanf(""));
  r = estimate_pose(TensorView<const float, 3>(nan_maps.data(), {16, 64, 64}), frame.crop, fx.camera, fx.keypoints);
  REQUIRE_FALSE(r);
  REQUIRE(r.pose.is_finite());
  // RGB-D with flat maps also fails cleanly.
  REQUIRE_FALSE(estimate_pose(TensorView<const float, 3>(flat.data(), {16, 64, 64}), frame.crop, fx.camera,
                              fx.keypoints, frame.view.depth_view()));
}

TEST_CASE("estimate_pose: maps of a signed (MSE-trained) head decode at the default options", "[pipeline]") {
  const Fixture fx;
  std::mt19937_64 rng(7);
  std::normal_distribution<float> noise(0.f, 1.f);
  int valid = 0, total = 0, correct_default = 0, correct_paper = 0;
  const int frames = 10;
  for (int trial = 0; trial < frames; ++trial) {
    auto frame = fx.frame(clean_scene(), rng);
    // Gaussian noise of 5% of each map's peak, clipped nowhere.
    const std::size_t plane = static_cast<std::size_t>(frame.heatmap_height * frame.heatmap_width);
    for (std::size_t k = 0; k < static_cast<std::size_t>(frame.num_keypoints); ++k) {
      float* map = frame.heatmaps.data() + k * plane;
      const float peak = *std::max_element(map, map + plane);
      for (std::size_t i = 0; i < plane; ++i) map[i] += 0.05f * peak * noise(rng);
    }
    const auto est = estimate_pose(frame.heatmap_view(), frame.crop, fx.camera, fx.keypoints);
    for (const auto& kp : est.keypoints) valid += kp.valid ? 1 : 0;
    total += static_cast<int>(est.keypoints.size());
    if (est && *add_error(fx.mesh.vertices, est.pose, frame.cam_T_obj) < 0.1 * fx.diameter) ++correct_default;
    const auto paper =
        estimate_pose(frame.heatmap_view(), frame.crop, fx.camera, fx.keypoints, PipelineOptions<double>::paper());
    if (paper && *add_error(fx.mesh.vertices, paper.pose, frame.cam_T_obj) < 0.1 * fx.diameter) ++correct_paper;
  }
  INFO(valid << " of " << total << " keypoints valid; poses right: default " << correct_default << ", paper "
             << correct_paper << " of " << frames);
  CHECK(valid >= 0.99 * total);
  CHECK(correct_default == frames);
  CHECK(correct_paper == frames);
}
