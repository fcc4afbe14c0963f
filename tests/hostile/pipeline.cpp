// Hostile input to estimate_pose: the pose-validity gate (false detections are rejected,
// true ones accepted) and every option, crop, camera, keypoint and tensor a caller can get
// wrong, RGB and RGB-D.
#include <catch2/catch.hpp>

#include <heatpose/heatmap/render.hpp>
#include <heatpose/pipeline/estimate_pose.hpp>
#include <heatpose/pipeline/estimate_pose_rgbd.hpp>
#include <heatpose/synth/scene.hpp>

#include <limits>
#include <random>
#include <string>
#include <vector>

#include "hostile/hostile_support.hpp"

using namespace heatpose;
using heatpose_hostile::contains;
using heatpose_hostile::demo;

TEST_CASE("pose gate: random-peak heatmaps and mismatched crops are rejected, true detections accepted",
          "[pipeline][gate]") {
  const auto& d = demo();
  std::mt19937_64 rng(5);
  synth::SceneOptions<double> scene;  // the demo's simulated network: noise, outliers, spurious and missing peaks
  scene.network.position_noise_px = 1.5;
  scene.network.outlier_rate = 0.15;
  scene.network.spurious_peak_rate = 0.1;
  scene.network.missing_rate = 0.05;
  int accepted = 0, shifted_rejected = 0;
  const int frames = 40;
  for (int i = 0; i < frames; ++i) {
    const auto frame = synth::make_frame(d.mesh.vertices, d.mesh.faces, d.keypoints, d.camera, d.codec, scene, rng);
    REQUIRE(frame);
    const auto est = estimate_pose(frame->heatmap_view(), frame->crop, d.camera, d.keypoints);
    if (est) {
      ++accepted;
      CHECK(est.rejection == GateFailure::None);
      CHECK(est.quality > 0);
    }
    // The same maps read through a crop 10^4 px away from the object.
    const auto far_crop = CropTransformD::from_box({frame->box.x + 1e4, frame->box.y, frame->box.w, frame->box.h});
    REQUIRE(far_crop);
    const auto shifted = estimate_pose(frame->heatmap_view(), *far_crop, d.camera, d.keypoints);
    shifted_rejected += shifted ? 0 : 1;
  }
  CHECK(accepted >= frames - 1);  // >= 97.5% of true detections
  CHECK(shifted_rejected == frames);

  // Heatmaps whose peaks sit at random positions: a false detection or a failed network.
  std::uniform_real_distribution<double> u(8.0, 248.0);
  std::vector<float> maps(20 * 64 * 64);
  int random_rejected = 0;
  const auto crop = CropTransformD::from_box({250, 150, 140, 140});
  REQUIRE(crop);
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::Matrix2Xd peaks(2, 20);
    for (int k = 0; k < 20; ++k) peaks.col(k) = Eigen::Vector2d(u(rng), u(rng));
    REQUIRE(render_heatmaps(d.codec, peaks, TensorView<float, 3>(maps.data(), {20, 64, 64}), HeatmapTargetOptions{},
                            nullptr));
    const auto est = estimate_pose(TensorView<const float, 3>(maps.data(), {20, 64, 64}), *crop, d.camera, d.keypoints);
    if (!est) {
      ++random_rejected;
      // Either too few keypoints agreed for RANSAC at all, or the gate said why.
      CHECK(est.error().code == ErrorCode::NoConsensus);
    }
  }
  CHECK(random_rejected == 40);
}

TEST_CASE("pose gate: options are validated, and a rejected pose reports its numbers", "[pipeline][gate][errors]") {
  const auto& d = demo();
  std::vector<float> maps(20 * 64 * 64, 0.f);
  const TensorView<const float, 3> view(maps.data(), {20, 64, 64});
  const auto crop = *CropTransformD::from_box({250, 150, 140, 140});
  auto message = [&](const PipelineOptions<double>& o) {
    const auto est = estimate_pose(view, crop, d.camera, d.keypoints, o);
    REQUIRE_FALSE(est);
    CHECK(est.error().code == ErrorCode::InvalidArgument);
    return est.error().message;
  };
  auto depth_message = [&](const DepthOptions<double>& o) {
    const std::vector<float> depth(480 * 640, 500.f);
    const auto est = estimate_pose(view, crop, d.camera, d.keypoints,
                                   TensorView<const float, 2>(depth.data(), {480, 640}), PipelineOptions<double>{}, o);
    REQUIRE_FALSE(est);
    CHECK(est.error().code == ErrorCode::InvalidArgument);
    return est.error().message;
  };
  PipelineOptions<double> o;
  o.pose.gate.min_inlier_fraction = 2;
  CHECK(contains(message(o), "estimate_pose: pose.gate.min_inlier_fraction"));
  o = PipelineOptions<double>{};
  o.pose.pnp.ransac.confidence = 2;
  CHECK(contains(message(o), "estimate_pose: pose.pnp.ransac.confidence"));
  o = PipelineOptions<double>{};
  o.pose.pnp.ransac.max_iterations = 0;
  CHECK(contains(message(o), "iterations"));
  o = PipelineOptions<double>{};
  o.threshold_heatmap_px = 0;
  o.pose.pnp.threshold_px = -3;
  CHECK(contains(message(o), "threshold_px"));
  // Both thresholds set: which one holds would be a silent choice.
  o = PipelineOptions<double>{};
  o.pose.pnp.threshold_px = 5;
  CHECK(contains(message(o), "both threshold_heatmap_px"));
  o = PipelineOptions<double>{};
  o.pose.min_keypoints = 3;
  CHECK(contains(message(o), "min_keypoints"));
  DepthOptions<double> depth;
  depth.rigid.threshold = 0;
  CAPTURE(depth_message(depth));
  CHECK(contains(depth_message(depth), "depth.rigid.threshold"));
  depth = DepthOptions<double>{};
  depth.depth_sigma = 0;
  CHECK(contains(depth_message(depth), "depth.depth_sigma"));
  depth = DepthOptions<double>{};
  depth.depth_scale = std::numeric_limits<double>::quiet_NaN();
  CHECK(contains(depth_message(depth), "depth.depth_scale"));
  depth = DepthOptions<double>{};
  depth.depth_window = 100000;
  CHECK(contains(depth_message(depth), "depth.depth_window"));
  depth = DepthOptions<double>{};
  depth.rigid.ransac.confidence = 0;
  CHECK(contains(depth_message(depth), "depth.rigid.ransac.confidence"));
  o = PipelineOptions<double>{};
  o.pose.pnp.solver = MinimalSolver::EPnP;
  o.pose.pnp.epnp_sample_size = 6;
  CHECK(contains(message(o), "epnp_sample_size"));
  // A crop whose scale is infinite (from_box rejects zero-size boxes; a crop built directly
  // can still carry an infinite scale).
  const CropTransformD inf_scale(0, 0, std::numeric_limits<double>::infinity(), 1.0, 256, 256);
  const auto bad_crop = estimate_pose(view, inf_scale, d.camera, d.keypoints);
  REQUIRE_FALSE(bad_crop);
  CHECK(contains(bad_crop.error().message, "crop"));
  // A batch with fewer crops than detections: one failed result per detection.
  std::vector<float> batch(2 * 20 * 64 * 64, 0.f);
  const std::vector<CropTransformD> one_crop = {crop};
  const auto results =
      estimate_pose(TensorView<const float, 4>(batch.data(), {2, 20, 64, 64}), one_crop, d.camera, d.keypoints);
  REQUIRE(results.size() == 2);
  for (const auto& r : results) {
    REQUIRE_FALSE(r);
    CHECK(contains(r.error().message, "crops"));
  }
}

TEST_CASE("hostile pipeline: wrong shapes, cameras, keypoints and depth maps are errors naming the argument",
          "[pipeline][errors]") {
  const auto& d = demo();
  std::mt19937_64 rng(8);
  synth::SceneOptions<double> scene;
  const auto frame = synth::make_frame(d.mesh.vertices, d.mesh.faces, d.keypoints, d.camera, d.codec, scene, rng);
  REQUIRE(frame);
  const auto view = frame->heatmap_view();
  auto fails_with = [](const PipelineResultD& r, const char* part) {
    REQUIRE_FALSE(r);
    CAPTURE(r.error().message);
    CHECK(r.error().code == ErrorCode::InvalidArgument);
    CHECK(contains(r.error().message, part));
    CHECK(r.pose.is_finite());  // the identity, never garbage
  };
  // K heatmaps but K - 1 keypoints, NaN keypoints, an invalid camera.
  const Eigen::Matrix3Xd fewer = d.keypoints.leftCols(d.keypoints.cols() - 1);
  fails_with(estimate_pose(view, frame->crop, d.camera, fewer), "keypoints");
  Eigen::Matrix3Xd nan_keypoints = d.keypoints;
  nan_keypoints(1, 3) = std::numeric_limits<double>::quiet_NaN();
  fails_with(estimate_pose(view, frame->crop, d.camera, nan_keypoints), "keypoint");
  PinholeCameraD bad_camera = d.camera;
  bad_camera.fx = 0;
  fails_with(estimate_pose(view, frame->crop, bad_camera, d.keypoints), "fx");
  // Heatmaps of another size than the codec's, and a null view.
  std::vector<float> small(static_cast<std::size_t>(d.keypoints.cols()) * 32 * 32, 0.f);
  fails_with(estimate_pose(TensorView<const float, 3>(small.data(), {d.keypoints.cols(), 32, 32}), frame->crop,
                           d.camera, d.keypoints),
             "heatmaps");
  fails_with(estimate_pose(TensorView<const float, 3>(nullptr, {d.keypoints.cols(), 64, 64}), frame->crop, d.camera,
                           d.keypoints),
             "heatmaps");
  // Options: min_score NaN, border_variance_scale below 1, a gate with min_inliers 2.
  PipelineOptionsD o;
  o.codec.decoding.min_score = std::numeric_limits<double>::quiet_NaN();
  fails_with(estimate_pose(view, frame->crop, d.camera, d.keypoints, o), "min_score");
  o = PipelineOptionsD{};
  o.border_variance_scale = 0.5;
  fails_with(estimate_pose(view, frame->crop, d.camera, d.keypoints, o), "border_variance_scale");
  o = PipelineOptionsD{};
  o.pose.gate.min_inliers = 2;
  fails_with(estimate_pose(view, frame->crop, d.camera, d.keypoints, o), "gate.min_inliers");
  o = PipelineOptionsD{};
  o.codec.sigma = 0;
  fails_with(estimate_pose(view, frame->crop, d.camera, d.keypoints, o), "sigma");
  // RGB-D: a null depth map, and a depth map full of NaN (no measurement, not an error:
  // the RGB pose stands).
  const std::vector<float> nan_depth(640 * 480, std::numeric_limits<float>::quiet_NaN());
  fails_with(estimate_pose(view, frame->crop, d.camera, d.keypoints, TensorView<const float, 2>(nullptr, {480, 640})),
             "depth");
  const auto no_depth =
      estimate_pose(view, frame->crop, d.camera, d.keypoints, TensorView<const float, 2>(nan_depth.data(), {480, 640}));
  REQUIRE(no_depth);
  CHECK(no_depth.pose.is_finite());
  CHECK(no_depth.depth_inliers.count() == 0);
}

TEST_CASE("hostile pipeline: all-NaN, all-zero and saturated maps never give a pose", "[pipeline][errors]") {
  const auto& d = demo();
  const auto k = d.keypoints.cols();
  const auto crop = *CropTransformD::from_box({250, 150, 140, 140});
  for (const float value :
       {std::numeric_limits<float>::quiet_NaN(), 0.f, 1.f, -1.f, std::numeric_limits<float>::infinity()}) {
    std::vector<float> maps(static_cast<std::size_t>(k) * 64 * 64, value);
    const auto est = estimate_pose(TensorView<const float, 3>(maps.data(), {k, 64, 64}), crop, d.camera, d.keypoints);
    CAPTURE(value);
    REQUIRE_FALSE(est);
    CHECK(est.error().code == ErrorCode::NoConsensus);
    CHECK(est.num_used == 0);
  }
}
