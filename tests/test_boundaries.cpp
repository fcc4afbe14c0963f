// Trust at the boundaries: the pose-validity gate (false detections are rejected, true ones
// accepted) and the input checks that must hold in release builds too.
#include <catch2/catch.hpp>

#include <heatpose/heatmap/render.hpp>
#include <heatpose/io/mesh.hpp>
#include <heatpose/metrics/adds.hpp>
#include <heatpose/pipeline/estimate_pose.hpp>
#include <heatpose/sampling/fps.hpp>
#include <heatpose/sampling/surface.hpp>
#include <heatpose/synth/demo_setup.hpp>
#include <heatpose/synth/scene.hpp>

#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace heatpose;

namespace {

const synth::DemoSetup<double>& demo() {
  static const synth::DemoSetup<double> d = *synth::make_demo_setup<double>(20, 4000, 11);
  return d;
}

bool contains(const std::string& text, const char* part) { return text.find(part) != std::string::npos; }

}  // namespace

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
  PipelineOptions<double> o;
  o.gate.min_inlier_fraction = 2;
  CHECK(contains(message(o), "gate.min_inlier_fraction"));
  o = PipelineOptions<double>{};
  o.pnp.ransac.confidence = 2;
  CHECK(contains(message(o), "ransac.confidence"));
  o = PipelineOptions<double>{};
  o.pnp.ransac.max_iterations = 0;
  CHECK(contains(message(o), "iterations"));
  o = PipelineOptions<double>{};
  o.pnp.threshold_px = -3;
  CHECK(contains(message(o), "threshold_px"));
  o = PipelineOptions<double>{};
  o.depth_inlier_threshold = 0;
  CHECK(contains(message(o), "depth_inlier_threshold"));
  o = PipelineOptions<double>{};
  o.depth_sigma = 0;
  CHECK(contains(message(o), "depth_sigma"));
  o = PipelineOptions<double>{};
  o.depth_scale = std::numeric_limits<double>::quiet_NaN();
  CHECK(contains(message(o), "depth_scale"));
  o = PipelineOptions<double>{};
  o.depth_window = 100000;
  CHECK(contains(message(o), "depth_window"));
  o = PipelineOptions<double>{};
  o.pnp.solver = MinimalSolver::EPnP;
  o.pnp.epnp_sample_size = 6;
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

TEST_CASE("boundaries: directories, overflowing coordinates and absurd counts are errors", "[io][sampling][errors]") {
  // Directories named like meshes: they open, report a size of ~LONG_MAX and fail to read.
  const auto base = std::filesystem::temp_directory_path() / "heatpose_test_directory";
  std::filesystem::create_directories(base / "mesh.ply");
  std::filesystem::create_directories(base / "mesh.obj");
  const std::string ply_dir = (base / "mesh.ply").string(), obj_dir = (base / "mesh.obj").string();
  const Expected<MeshD> from_dir[4] = {read_mesh<double>(ply_dir), read_mesh<double>(obj_dir), read_ply<double>(ply_dir),
                                       read_obj<double>(obj_dir)};
  for (const auto& result : from_dir) {
    REQUIRE_FALSE(result);
    CHECK(result.error().code == ErrorCode::IoError);
  }
  Eigen::Matrix3Xd huge(3, 100);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-8e307, 8e307);  // finite, but the squared range overflows
  for (Eigen::Index i = 0; i < huge.size(); ++i) huge.data()[i] = u(rng);
  const auto fps = farthest_point_sampling(huge, 10);
  REQUIRE_FALSE(fps);
  CHECK(contains(fps.error().message, "overflows"));
  Eigen::Matrix3Xf huge_f = (huge / 1e270).cast<float>();  // +-8e37: finite floats, squares overflow
  REQUIRE(huge_f.allFinite());
  CHECK_FALSE(farthest_point_sampling(huge_f, 10));
  const auto surface = sample_surface(demo().mesh, Eigen::Index(1) << 40, SurfaceSampleOptions{1});
  REQUIRE_FALSE(surface);
  CHECK(contains(surface.error().message, "exceeds the maximum"));
}

TEST_CASE("boundaries: OBJ with a BOM keeps its first line; float overflow is not finite", "[io][errors]") {
  const std::string bom_obj = "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const auto mesh = read_obj_from_buffer<double>(bom_obj.data(), bom_obj.size());
  REQUIRE(mesh);
  CHECK(mesh->vertices.cols() == 3);
  CHECK(mesh->faces.cols() == 1);
  const std::string big = "v 1e300 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  CHECK(read_obj_from_buffer<double>(big.data(), big.size()));  // finite in double
  const auto as_float = read_obj_from_buffer<float>(big.data(), big.size());
  REQUIRE_FALSE(as_float);  // inf in float, and require_finite is the default
  CHECK(contains(as_float.error().message, "non-finite"));
}

TEST_CASE("boundaries: OBJ index INT64_MIN, ADD-S with a non-orthogonal estimate", "[io][metrics][errors]") {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9223372036854775808\n";
  const auto mesh = read_obj_from_buffer<double>(obj.data(), obj.size());
  REQUIRE_FALSE(mesh);  // an invalid index, not an overflow
  CHECK(mesh.error().code == ErrorCode::ParseError);

  const auto& d = demo();
  PoseD truth(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 800));
  PoseD skewed = truth;
  skewed.R(0, 1) = 0.2;  // not a rotation: ADD-S in the estimate's frame would differ from brute force
  const auto adds = adds_error(d.mesh.vertices, skewed, truth);
  REQUIRE_FALSE(adds);
  CHECK(contains(adds.error().message, "not orthogonal"));
  CHECK(adds_error(d.mesh.vertices, truth, truth));  // a rotation is accepted
}
