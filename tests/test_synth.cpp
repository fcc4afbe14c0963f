// Synthetic scenes: the rasterizer against ray-plane intersection and brute-force coverage,
// visibility, and the network simulator's bookkeeping.
#include <catch2/catch.hpp>

#include <heatpose/synth/network_sim.hpp>
#include <heatpose/synth/render.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "support/test_support.hpp"

using namespace heatpose;

namespace {

// A closed axis-aligned box [-h, h]^3 with outward-facing triangles.
void make_cube(double h, Eigen::Matrix3Xd& v, Eigen::Matrix<int, 3, Eigen::Dynamic>& f) {
  v.resize(3, 8);
  for (int i = 0; i < 8; ++i) v.col(i) = Eigen::Vector3d(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
  f.resize(3, 12);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int q = 0; q < 6; ++q) {
    f.col(2 * q) << quads[q][0], quads[q][1], quads[q][2];
    f.col(2 * q + 1) << quads[q][0], quads[q][2], quads[q][3];
  }
}

}  // namespace

TEST_CASE("render_mesh: fronto-parallel cube face, exact depth and coverage", "[synth][render]") {
  Eigen::Matrix3Xd v;
  Eigen::Matrix<int, 3, Eigen::Dynamic> f;
  make_cube(50, v, f);
  const auto camera = linemod_camera<double>();
  const PoseD cam_T_obj(Eigen::Matrix3d::Identity(), Eigen::Vector3d(3.3, -7.1, 800));
  const auto view = synth::render_mesh(v, f, cam_T_obj, camera);
  REQUIRE(view);
  // The visible face is z = 750 (front), a square with corners (+-50 + t) / 750.
  int expected = 0;
  for (int y = 0; y < view->height; ++y)
    for (int x = 0; x < view->width; ++x) {
      const double X = (x - camera.cx) / camera.fx * 750, Y = (y - camera.cy) / camera.fy * 750;
      const bool inside = std::abs(X - 3.3) < 50 && std::abs(Y + 7.1) < 50;
      expected += inside;
      const std::size_t i = static_cast<std::size_t>(y * view->width + x);
      if (inside) {
        REQUIRE(view->mask[i] == 255);
        REQUIRE(view->depth[i] == Approx(750.0).epsilon(1e-6));
      }
    }
  int covered = 0;
  for (const auto m : view->mask) covered += m ? 1 : 0;
  // Pixels exactly on an edge may go either way; there are none here by construction, but
  // allow the silhouette of the side faces (seen edge-on) nothing more.
  REQUIRE(covered == expected);
  const auto b = view->mask_bounds();
  REQUIRE(b.w > 0);
  REQUIRE(b.w == Approx(camera.fx * 100 / 750).margin(1.01));
}

TEST_CASE("render_mesh: tilted cube, perspective-correct depth equals ray casting", "[synth][render]") {
  Eigen::Matrix3Xd v;
  Eigen::Matrix<int, 3, Eigen::Dynamic> f;
  make_cube(40, v, f);
  const auto camera = linemod_camera<double>();
  std::mt19937 rng(21);
  for (int trial = 0; trial < 5; ++trial) {
    const PoseD cam_T_obj(heatpose_test::random_rotation<double>(rng), Eigen::Vector3d(10, 5, 700));
    const auto view = synth::render_mesh(v, f, cam_T_obj, camera);
    REQUIRE(view);
    const PoseD obj_T_cam = cam_T_obj.inverse();
    int checked = 0;
    for (int y = 0; y < view->height; y += 3)
      for (int x = 0; x < view->width; x += 3) {
        // Ray-box intersection in the object frame (slab method) as the oracle.
        const Eigen::Vector3d origin = obj_T_cam.t;
        const Eigen::Vector3d dir = obj_T_cam.R * camera.ray(Eigen::Vector2d(x, y));
        double t_near = -1e300, t_far = 1e300;
        for (int a = 0; a < 3; ++a) {
          const double t1 = (-40 - origin[a]) / dir[a], t2 = (40 - origin[a]) / dir[a];
          t_near = std::max(t_near, std::min(t1, t2));
          t_far = std::min(t_far, std::max(t1, t2));
        }
        const bool hit = t_near <= t_far && t_far > 0;
        const float d = view->depth_at(x, y);
        // Stay away from silhouette pixels where the oracle and the rasterizer may disagree.
        if (hit && t_far - t_near > 1.0) {
          REQUIRE(d > 0);
          REQUIRE(static_cast<double>(d) == Approx(t_near).epsilon(1e-5));  // ray has z = 1: t is the depth
          ++checked;
        } else if (!hit) {
          REQUIRE(d == 0);
        }
      }
    REQUIRE(checked > 100);
  }
}

TEST_CASE("visible_points: front visible, back self-occluded", "[synth][render]") {
  Eigen::Matrix3Xd v;
  Eigen::Matrix<int, 3, Eigen::Dynamic> f;
  make_cube(50, v, f);
  const auto camera = linemod_camera<double>();
  const PoseD cam_T_obj(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 800));
  const auto view = synth::render_mesh(v, f, cam_T_obj, camera);
  REQUIRE(view);
  Eigen::Matrix3Xd kp(3, 3);
  kp << 0, 0, 20, 0, 0, -10, -50, 50, -50;  // front centre, back centre, front off-centre
  const auto visible = synth::visible_points(kp, cam_T_obj, camera, *view, 1.0);
  REQUIRE(visible[0]);
  REQUIRE_FALSE(visible[1]);
  REQUIRE(visible[2]);
}

TEST_CASE("render_mesh: bad input is an error", "[synth][render]") {
  Eigen::Matrix3Xd v;
  Eigen::Matrix<int, 3, Eigen::Dynamic> f;
  make_cube(50, v, f);
  const PoseD pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 800));
  REQUIRE_FALSE(synth::render_mesh(v, f, pose, PinholeCameraD{0, 500, 320, 240}));
  auto bad_faces = f;
  bad_faces(1, 3) = 8;
  const auto r = synth::render_mesh(v, bad_faces, pose, linemod_camera<double>());
  REQUIRE_FALSE(r);
  REQUIRE_THAT(r.error().message, Catch::Contains("out of range"));
  PoseD nan_pose = pose;
  nan_pose.t.x() = std::nan("");
  REQUIRE_FALSE(synth::render_mesh(v, f, nan_pose, linemod_camera<double>()));
  synth::RasterOptions<double> tiny;
  tiny.width = 0;
  REQUIRE_FALSE(synth::render_mesh(v, f, pose, linemod_camera<double>(), tiny));
  // Behind the camera: renders nothing, no crash.
  const auto behind = synth::render_mesh(v, f, PoseD(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -800)),
                                         linemod_camera<double>());
  REQUIRE(behind);
  REQUIRE(behind->mask_bounds().w == 0);
}

TEST_CASE("simulate_heatmaps: clean blobs peak at the keypoint, failure modes are flagged", "[synth][network]") {
  const int K = 6, H = 64, W = 64;
  std::vector<float> maps(static_cast<std::size_t>(K * H * W));
  const TensorView<float, 3> view(maps.data(), {K, H, W});
  Eigen::Matrix2Xd kp(2, K);
  kp << 10.2, 30.7, 50.5, 5.0, 60.0, 33.3, 12.9, 40.1, 20.0, 58.0, 3.0, 33.3;
  synth::NetworkSimOptions<double> clean;
  clean.position_noise_px = 0;
  clean.background_noise = 0;
  std::mt19937_64 rng(1);
  const auto drawn = synth::simulate_heatmaps(kp, {}, 2.0, 4.0, clean, rng, view);
  for (int k = 0; k < K; ++k) {
    int best_u = 0, best_v = 0;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u)
        if (view(k, v, u) > view(k, best_v, best_u)) best_u = u, best_v = v;
    REQUIRE(std::abs(best_u - kp(0, k)) <= 0.5 + 1e-9);
    REQUIRE(std::abs(best_v - kp(1, k)) <= 0.5 + 1e-9);
    REQUIRE(drawn[static_cast<std::size_t>(k)].amplitude >= 0.6);
    REQUIRE_FALSE(drawn[static_cast<std::size_t>(k)].outlier);
  }
  // All missing: every map is only noise.
  synth::NetworkSimOptions<double> missing = clean;
  missing.missing_rate = 1;
  missing.background_noise = 0.01;
  const auto gone = synth::simulate_heatmaps(kp, {}, 2.0, 4.0, missing, rng, view);
  for (const auto& g : gone) REQUIRE(g.missing);
  for (const float m : maps) REQUIRE(m < 0.1f);
  // All outliers: the strongest peak is not at the keypoint (most of the time) and flagged.
  synth::NetworkSimOptions<double> wrong = clean;
  wrong.outlier_rate = 1;
  const auto out = synth::simulate_heatmaps(kp, {}, 2.0, 4.0, wrong, rng, view);
  for (const auto& o : out) REQUIRE(o.outlier);
  // Same seed, same maps.
  std::vector<float> again(maps.size());
  std::mt19937_64 r1(5), r2(5);
  synth::NetworkSimOptions<double> noisy;
  synth::simulate_heatmaps(kp, {}, 2.0, 4.0, noisy, r1, view);
  synth::simulate_heatmaps(kp, {}, 2.0, 4.0, noisy, r2, TensorView<float, 3>(again.data(), {K, H, W}));
  REQUIRE(again == maps);
}

TEST_CASE("simulate_heatmaps: draws in one order, so a seed gives the same maps with every compiler",
          "[synth][network]") {
  // The order, transcribed: per keypoint the amplitude, the missing, outlier and spurious
  // flags (uniform), the position noise y then x (normal); an outlier's location y then x
  // (uniform). Two draws as one call's arguments would follow the compiler's argument order.
  const int K = 5, H = 32, W = 48;
  std::vector<float> maps(static_cast<std::size_t>(K * H * W));
  const TensorView<float, 3> view(maps.data(), {K, H, W});
  Eigen::Matrix2Xd kp(2, K);
  kp << 10.2, 30.7, 40.5, 5.0, 20.0, 3.3, 12.9, 20.1, 8.0, 25.0;
  const double crop_per_heatmap = 4.0;
  for (const double outlier_rate : {0.0, 1.0}) {
    synth::NetworkSimOptions<double> options;
    options.position_noise_px = 2.0;
    options.background_noise = 0;
    options.missing_rate = options.spurious_peak_rate = 0;
    options.outlier_rate = outlier_rate;
    std::mt19937_64 rng(77), oracle_rng(77);
    const auto drawn = synth::simulate_heatmaps(kp, {}, 1.5, crop_per_heatmap, options, rng, view);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> gauss(0.0, 1.0);
    for (int k = 0; k < K; ++k) {
      const double amplitude =
          options.amplitude_min + (options.amplitude_max - options.amplitude_min) * unit(oracle_rng);
      for (int flag = 0; flag < 3; ++flag) unit(oracle_rng);  // missing, outlier, spurious
      const double ny = gauss(oracle_rng);
      const double nx = gauss(oracle_rng);
      Eigen::Vector2d peak = kp.col(k) + Eigen::Vector2d(nx, ny) * (options.position_noise_px / crop_per_heatmap);
      if (outlier_rate > 0) {
        const double y = unit(oracle_rng) * (H - 1);
        const double x = unit(oracle_rng) * (W - 1);
        peak = Eigen::Vector2d(x, y);
      }
      const auto& d = drawn[static_cast<std::size_t>(k)];
      CHECK(d.outlier == (outlier_rate > 0));
      CHECK(d.amplitude == Approx(amplitude).epsilon(1e-12));  // not ==: a fused multiply-add may differ
      CHECK(d.peak_heatmap.x() == Approx(peak.x()).epsilon(1e-12));
      CHECK(d.peak_heatmap.y() == Approx(peak.y()).epsilon(1e-12));
    }
  }
}

TEST_CASE("jitter_box and add_depth_noise stay within their bounds", "[synth]") {
  std::mt19937_64 rng(3);
  const Box<double> box{100, 50, 80, 60};
  for (int i = 0; i < 100; ++i) {
    const Box<double> j = synth::jitter_box(box, 0.1, rng);
    REQUIRE(std::abs(j.center_x() - box.center_x()) <= 8.0 + 1e-9);
    REQUIRE(j.w >= 72 - 1e-9);
    REQUIRE(j.w <= 88 + 1e-9);
  }
  std::vector<float> depth(10000, 1000.f);
  depth[0] = 0;
  synth::add_depth_noise(depth, 2.0, 0.1, rng);
  int dropped = 0;
  double sum = 0, sum2 = 0;
  int n = 0;
  for (const float z : depth) {
    if (z == 0) {
      ++dropped;
      continue;
    }
    sum += z;
    sum2 += static_cast<double>(z) * z;
    ++n;
  }
  REQUIRE(dropped == Approx(1000).margin(150));
  const double mean = sum / n, stddev = std::sqrt(sum2 / n - mean * mean);
  REQUIRE(mean == Approx(1000).margin(0.2));
  REQUIRE(stddev == Approx(2.0).margin(0.2));
}
