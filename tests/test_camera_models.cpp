// Lens models (core/opencv_camera.hpp, core/fisheye_camera.hpp): closed forms, Jacobians
// against central differences, undistortion to 1e-9 px over the whole image and up to the
// edge of the monotone region (found here by brute force), rejection beyond it, crop
// cameras, float, and the PnP family through the models (exact on noise-free data).
#include <catch2/catch.hpp>

#include <heatpose/heatpose.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace heatpose;

namespace {

const PinholeCameraD kPin{600, 610, 320, 240};
// A RealSense-like lens (the issue's), a strong barrel rational lens, all 14 terms.
const std::vector<double> kPlumbBob{0.15, -0.35, 0.0012, -0.0018, 0.2};
const std::vector<double> kBarrel8{-0.3, 0.1, 0.001, 0.002, -0.02, 0.05, 0.01, 0.002};
const std::vector<double> kFull14{-0.3,  0.1,   0.001,  0.002, -0.02,  0.05, 0.01,
                                  0.002, 0.001, -0.002, 0.003, 0.0005, 0.02, -0.03};
const std::array<double, 4> kFisheye{0.05, -0.01, 0.002, -0.0005};

std::vector<OpenCvCameraD> opencv_cameras() {
  std::vector<OpenCvCameraD> out;
  out.emplace_back(kPin, std::vector<double>{0.15, -0.35, 0.0012, -0.0018});
  out.emplace_back(kPin, kPlumbBob);
  out.emplace_back(kPin, kBarrel8);
  out.emplace_back(kPin, std::vector<double>(kFull14.begin(), kFull14.begin() + 12));
  out.emplace_back(kPin, kFull14);
  return out;
}

// Every pixel-grid point of a 640x480 image, corners included, every 16 px.
std::vector<Eigen::Vector2d> image_grid() {
  std::vector<Eigen::Vector2d> out;
  for (double v = -0.5; v <= 479.5; v += 16) out.emplace_back(-0.5, v), out.emplace_back(639.5, v);
  for (double u = -0.5; u <= 639.5; u += 16)
    for (double v = -0.5; v <= 479.5; v += 16) out.emplace_back(u, v);
  out.emplace_back(639.5, 479.5);
  return out;
}

template <typename Camera>
Eigen::Matrix2d numeric_jacobian(const Camera& cam, const Eigen::Vector2d& xn) {
  Eigen::Matrix2d j;
  const double h = 1e-6;
  for (int c = 0; c < 2; ++c) {
    Eigen::Vector2d a = xn, b = xn;
    a(c) += h, b(c) -= h;
    j.col(c) = (cam.project_normalized(a) - cam.project_normalized(b)) / (2 * h);
  }
  return j;
}

}  // namespace

TEST_CASE("OpenCvCamera: closed forms of single terms", "[camera][lens]") {
  const double x = 0.3, y = -0.2, r2 = x * x + y * y;
  SECTION("k1 only: u = fx x (1 + k1 r^2) + cx") {
    const OpenCvCameraD cam(kPin, std::vector<double>{0.1, 0, 0, 0});
    const Eigen::Vector2d uv = cam.project_normalized(Eigen::Vector2d(x, y));
    CHECK(uv.x() == Approx(600 * x * (1 + 0.1 * r2) + 320).epsilon(1e-14));
    CHECK(uv.y() == Approx(610 * y * (1 + 0.1 * r2) + 240).epsilon(1e-14));
  }
  SECTION("p1, p2: Brown's tangential terms") {
    const OpenCvCameraD cam(kPin, std::vector<double>{0, 0, 0.01, -0.02});
    const Eigen::Vector2d uv = cam.project_normalized(Eigen::Vector2d(x, y));
    CHECK(uv.x() == Approx(600 * (x + 2 * 0.01 * x * y - 0.02 * (r2 + 2 * x * x)) + 320).epsilon(1e-14));
    CHECK(uv.y() == Approx(610 * (y + 0.01 * (r2 + 2 * y * y) + 2 * -0.02 * x * y) + 240).epsilon(1e-14));
  }
  SECTION("rational k4..k6 divide") {
    const OpenCvCameraD cam(kPin, std::vector<double>{0.1, 0, 0, 0, 0, 0.2, 0, 0});
    const Eigen::Vector2d uv = cam.project_normalized(Eigen::Vector2d(x, y));
    CHECK(uv.x() == Approx(600 * x * (1 + 0.1 * r2) / (1 + 0.2 * r2) + 320).epsilon(1e-14));
  }
  SECTION("thin prism s1..s4") {
    const OpenCvCameraD cam(kPin, std::vector<double>{0, 0, 0, 0, 0, 0, 0, 0, 0.01, 0.02, 0.03, 0.04});
    const Eigen::Vector2d uv = cam.project_normalized(Eigen::Vector2d(x, y));
    CHECK(uv.x() == Approx(600 * (x + 0.01 * r2 + 0.02 * r2 * r2) + 320).epsilon(1e-14));
    CHECK(uv.y() == Approx(610 * (y + 0.03 * r2 + 0.04 * r2 * r2) + 240).epsilon(1e-14));
  }
  SECTION("zero coefficients are the pinhole, for every count") {
    for (int n : {4, 5, 8, 12, 14}) {
      const OpenCvCameraD cam(kPin, std::vector<double>(static_cast<std::size_t>(n), 0.0));
      REQUIRE(cam.validate());
      const Eigen::Vector3d p(12, -7, 300);
      CHECK((cam.project(p) - kPin.project(p)).norm() < 1e-12);
    }
  }
  SECTION("a tilt of the sensor about x keeps the principal point and is a homography") {
    // T(taux, 0) maps (0, 0, 1) to (0, 0, w): the optical axis still hits (cx, cy).
    const OpenCvCameraD cam(kPin, std::vector<double>{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.1, 0});
    CHECK((cam.project_normalized(Eigen::Vector2d(0, 0)) - Eigen::Vector2d(320, 240)).norm() < 1e-12);
    // Collinear normalised points stay collinear (a projective map).
    const Eigen::Vector2d a = cam.project_normalized(Eigen::Vector2d(-0.3, 0.1));
    const Eigen::Vector2d b = cam.project_normalized(Eigen::Vector2d(0.0, 0.2));
    const Eigen::Vector2d c = cam.project_normalized(Eigen::Vector2d(0.3, 0.3));
    const Eigen::Vector2d ab = b - a, ac = c - a;
    CHECK(std::abs(ab.x() * ac.y() - ab.y() * ac.x()) < 1e-9 * ab.norm() * ac.norm());
  }
}

TEST_CASE("FisheyeCamera: the equidistant closed form", "[camera][lens]") {
  const FisheyeCameraD cam(kPin, kFisheye);
  REQUIRE(cam.validate());
  const double x = 0.8, y = -0.5, r = std::hypot(x, y), th = std::atan(r);
  const double td =
      th * (1 + 0.05 * th * th - 0.01 * std::pow(th, 4) + 0.002 * std::pow(th, 6) - 0.0005 * std::pow(th, 8));
  const Eigen::Vector2d uv = cam.project_normalized(Eigen::Vector2d(x, y));
  CHECK(uv.x() == Approx(600 * x * td / r + 320).epsilon(1e-14));
  CHECK(uv.y() == Approx(610 * y * td / r + 240).epsilon(1e-14));
  // The centre maps to the principal point; k = 0 is the equidistant lens r_d = theta.
  CHECK((cam.project_normalized(Eigen::Vector2d(0, 0)) - Eigen::Vector2d(320, 240)).norm() < 1e-12);
  const FisheyeCameraD equi(kPin, std::array<double, 4>{0, 0, 0, 0});
  CHECK(equi.project_normalized(Eigen::Vector2d(1, 0)).x() == Approx(600 * std::atan(1.0) + 320));
}

TEST_CASE("lens models: Jacobians against central differences", "[camera][lens]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (const auto& cam : opencv_cameras())
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector2d xn(u(rng), u(rng) * 0.8);
      Eigen::Matrix2d j;
      (void)cam.project_normalized(xn, &j);
      CHECK((j - numeric_jacobian(cam, xn)).norm() < 1e-5 * j.norm());
    }
  const FisheyeCameraD fe(kPin, kFisheye);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector2d xn(u(rng) * 2, u(rng) * 2);
    Eigen::Matrix2d j;
    (void)fe.project_normalized(xn, &j);
    CHECK((j - numeric_jacobian(fe, xn)).norm() < 1e-5 * j.norm());
  }
  // The 2x3 point Jacobian: chain rule through x/z, y/z.
  const OpenCvCameraD cam(kPin, kPlumbBob);
  const Eigen::Vector3d p(40, -30, 500);
  const Eigen::Matrix<double, 2, 3> j = cam.project_jacobian(p);
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d a = p, b = p;
    a(c) += 1e-4, b(c) -= 1e-4;
    CHECK((j.col(c) - (cam.project(a) - cam.project(b)) / 2e-4).norm() < 1e-6 * j.norm());
  }
}

TEST_CASE("lens models: undistortion to 1e-9 px over the whole image, corners included", "[camera][lens]") {
  const auto grid = image_grid();
  auto check = [&](const auto& cam) {
    double worst = 0;
    int failed = 0;
    for (const Eigen::Vector2d& px : grid) {
      Eigen::Vector2d xn(0, 0);
      if (!cam.undistort_point(px, xn)) {
        ++failed;
        continue;
      }
      worst = std::max(worst, (cam.project_normalized(xn) - px).norm());
    }
    CHECK(failed == 0);
    CHECK(worst <= 1e-9);
  };
  for (const auto& cam : opencv_cameras()) check(cam);
  check(FisheyeCameraD(kPin, kFisheye));
  // The 2xN form agrees with the per-point one.
  const OpenCvCameraD cam(kPin, kBarrel8);
  Eigen::Matrix2Xd px(2, 3);
  px << -0.5, 320, 639.5, -0.5, 240, 479.5;
  const auto rays = cam.undistort(px);
  REQUIRE(rays);
  for (int i = 0; i < 3; ++i) CHECK((cam.project_normalized(rays->col(i)) - px.col(i)).norm() <= 1e-9);
}

TEST_CASE("lens models: the monotone region, by brute force, and rejection beyond it", "[camera][lens]") {
  // Strong barrel, k1 only: rho(r) = r (1 + k1 r^2) peaks at r* = 1/sqrt(-3 k1).
  const double k1 = -0.3;
  const OpenCvCameraD cam(kPin, std::vector<double>{k1, 0, 0, 0});
  REQUIRE(cam.validate());
  double r_peak = 0, rho_peak = 0;  // brute-force scan, independent of the library's search
  for (double r = 0; r < 3; r += 1e-6) {
    const double rho = r * (1 + k1 * r * r);
    if (rho > rho_peak) rho_peak = rho, r_peak = r;
  }
  CHECK(cam.max_radius() == Approx(r_peak).margin(2e-6));
  CHECK(cam.max_radius() == Approx(1 / std::sqrt(-3 * k1)).epsilon(1e-9));
  // A pixel just inside the image of the monotone region inverts; one beyond it cannot.
  Eigen::Vector2d xn(0, 0);
  REQUIRE(cam.undistort_point(Eigen::Vector2d(320 + 600 * 0.999 * rho_peak, 240), xn));
  CHECK(xn.norm() < cam.max_radius());
  CHECK_FALSE(cam.undistort_point(Eigen::Vector2d(320 + 600 * 1.001 * rho_peak, 240), xn));
  // A point beyond the fold projects to a pixel whose (unique) preimage is inside it.
  const Eigen::Vector2d beyond(1.4 * r_peak, 0);
  REQUIRE(cam.undistort_point(cam.project_normalized(beyond), xn));
  CHECK(xn.norm() < r_peak);
  const auto batch = cam.undistort(Eigen::Matrix2Xd(Eigen::Vector2d(320 + 600 * 1.2 * rho_peak, 240)));
  REQUIRE_FALSE(batch);
  CHECK(batch.error().message.find("image point 0") != std::string::npos);
  // Fisheye: theta_d(theta) with a negative k1 folds; the limit is its first stationary point.
  const FisheyeCameraD fe(kPin, std::array<double, 4>{-0.4, 0, 0, 0});
  REQUIRE(fe.validate());
  double th_peak = 0, td_peak = 0;
  for (double th = 0; th < 1.5707963; th += 1e-6) {
    const double td = th * (1 - 0.4 * th * th);
    if (td > td_peak) td_peak = td, th_peak = th;
  }
  CHECK(fe.max_theta() == Approx(th_peak).margin(2e-6));
  CHECK_FALSE(fe.undistort_point(Eigen::Vector2d(320 + 600 * 1.001 * td_peak, 240), xn));
  REQUIRE(fe.undistort_point(Eigen::Vector2d(320 + 600 * 0.999 * td_peak, 240), xn));
}

TEST_CASE("lens models: validation names the problem", "[camera][lens]") {
  for (int n : {0, 3, 6, 7, 13, 15}) {
    const OpenCvCameraD cam(kPin, std::vector<double>(static_cast<std::size_t>(n), 0.0));
    const Status s = cam.validate();
    REQUIRE_FALSE(s);
    CHECK(s.error().message.find("got " + std::to_string(n)) != std::string::npos);
  }
  std::vector<double> bad = kPlumbBob;
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK(OpenCvCameraD(kPin, bad).validate().error().message.find("coefficient 2") != std::string::npos);
  CHECK_FALSE(OpenCvCameraD(PinholeCameraD{-1, 600, 320, 240}, kPlumbBob).validate());
  CHECK_FALSE(FisheyeCameraD(kPin, std::vector<double>{0.1, 0.2, 0.3}).validate());
  CHECK_FALSE(FisheyeCameraD(kPin, std::vector<double>{0.1, std::nan(""), 0, 0}).validate());
  // Folding at the centre is not a lens.
  CHECK_FALSE(OpenCvCameraD(kPin, std::vector<double>{-2e6, 0, 0, 0}).validate());
  // Calls that take a camera refuse an invalid one.
  Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Random(3, 8);
  x.row(2).array() += 5;
  Eigen::Matrix2Xd uv = Eigen::Matrix2Xd::Constant(2, 8, 300);
  const auto r = solve_pnp_ransac(x, uv, OpenCvCameraD(kPin, std::vector<double>{0.1, 0.2}));
  REQUIRE_FALSE(r);
  CHECK(r.error().message.find("solve_pnp_ransac") != std::string::npos);
}

TEST_CASE("lens models: crop cameras, casts and float", "[camera][lens]") {
  const OpenCvCameraD cam(kPin, kBarrel8);
  const CropTransformD crop(100, 80, 0.64, 0.64, 128, 96);
  const OpenCvCameraD cc = crop.crop_camera(cam);
  const Eigen::Vector3d p(30, 20, 500);
  CHECK((cc.project(p) - crop.image_to_crop(cam.project(p))).norm() < 1e-9);
  const FisheyeCameraD fe(kPin, kFisheye);
  CHECK((crop.crop_camera(fe).project(p) - crop.image_to_crop(fe.project(p))).norm() < 1e-9);
  const OpenCvCameraF camf = cam.cast<float>();
  REQUIRE(camf.validate());
  CHECK(camf.num_coefficients() == 8);
  CHECK((camf.project(p.cast<float>()).cast<double>() - cam.project(p)).norm() < 1e-3);
  Eigen::Vector2f xnf(0, 0);
  REQUIRE(camf.undistort_point(Eigen::Vector2f(5.0f, 470.0f), xnf));
  CHECK((camf.project_normalized(xnf) - Eigen::Vector2f(5.0f, 470.0f)).norm() < 1e-3f);
}

TEST_CASE("PnP family through lens models: exact on noise-free corner-to-corner data", "[camera][lens][pnp]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  Pose<double> truth;
  truth.R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  truth.t = Eigen::Vector3d(10, -5, 800);
  // Object points spread so that their projections reach the image corners.
  const int n = 30;
  Eigen::Matrix3Xd x(3, n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d cam_p(u(rng) * 420, u(rng) * 320, 800 + u(rng) * 100);
    x.col(i) = truth.R.transpose() * (cam_p - truth.t);
  }
  auto run = [&](const auto& cam) {
    const Eigen::Matrix2Xd uv = cam.project((truth.R * x).colwise() + truth.t);
    const auto e = epnp(x, uv, cam);
    REQUIRE(e);
    CHECK((e->t - truth.t).norm() < 1e-6);
    const auto r = solve_pnp_ransac(x, uv, cam);
    REQUIRE(r);
    CHECK(r.num_inliers == n);
    CHECK((r.pose.t - truth.t).norm() < 1e-6);
    CHECK(r.inlier_rms_px < 1e-6);
    Pose<double> start = truth;
    start.t += Eigen::Vector3d(3, -2, 10);
    const auto ref = refine_pose(x, uv, cam, start);
    REQUIRE(ref);
    CHECK((ref->pose.t - truth.t).norm() < 1e-6);
    const auto p3 = p3p(x.leftCols(3), uv.leftCols(3), cam);
    bool found = false;
    for (int k = 0; k < p3.count; ++k)
      found = found || (p3.poses[static_cast<std::size_t>(k)].t - truth.t).norm() < 1e-5;
    CHECK(found);
    // Ignoring the lens is wrong by far more.
    const auto ignored = solve_pnp_ransac(x, uv, cam.pinhole());
    CHECK((!ignored || (ignored.pose.t - truth.t).norm() > 1.0));
  };
  run(OpenCvCameraD(kPin, kPlumbBob));
  run(OpenCvCameraD(kPin, kFull14));
  run(FisheyeCameraD(kPin, kFisheye));
}

#include <heatpose/synth.hpp>

namespace {

struct LensRun {
  double median_trans_mm = 0;
  int successes = 0;
  int frames = 0;
};

// estimate_pose on frames rendered through `lens`, solved with `solve_camera`.
template <typename Lens, typename SolveCamera>
LensRun run_frames(const Lens& lens, const SolveCamera& solve_camera, double lateral, bool rgbd, std::uint64_t seed) {
  const auto setup = synth::make_demo_setup<double>(12, 4000, 5);
  REQUIRE(setup);
  synth::SceneOptions<double> scene;
  scene.lateral = lateral;
  scene.max_attempts = 400;
  scene.network.position_noise_px = 1.0;
  std::mt19937_64 rng(seed);
  std::vector<double> errors;
  LensRun run;
  for (int f = 0; f < 12; ++f) {
    auto frame =
        synth::make_frame(setup->mesh.vertices, setup->mesh.faces, setup->keypoints, lens, setup->codec, scene, rng);
    REQUIRE(frame);
    ++run.frames;
    const auto est = rgbd ? estimate_pose(frame->heatmap_view(), frame->crop, solve_camera, setup->keypoints,
                                          frame->view.depth_view())
                          : estimate_pose(frame->heatmap_view(), frame->crop, solve_camera, setup->keypoints);
    if (!est) continue;
    ++run.successes;
    errors.push_back((est.pose.t - frame->cam_T_obj.t).norm());
  }
  std::sort(errors.begin(), errors.end());
  run.median_trans_mm = errors.empty() ? 1e9 : errors[errors.size() / 2];
  return run;
}

}  // namespace

TEST_CASE("pipeline through a lens: as accurate off-axis as on it; ignoring the lens is not",
          "[camera][lens][pipeline]") {
  const OpenCvCameraD lens(linemod_camera<double>(), kBarrel8);
  const LensRun centre = run_frames(lens, lens, 0.03, false, 1);
  const LensRun corner = run_frames(lens, lens, 0.4, false, 2);
  const LensRun ignored = run_frames(lens, lens.pinhole(), 0.4, false, 2);
  INFO("median translation error, mm: centre " << centre.median_trans_mm << ", off-axis " << corner.median_trans_mm
                                               << ", off-axis with the lens ignored " << ignored.median_trans_mm);
  CHECK(centre.successes >= 11);
  CHECK(corner.successes >= 11);
  CHECK(corner.median_trans_mm < 2.0 * centre.median_trans_mm + 1.0);
  CHECK(ignored.median_trans_mm > 3.0 * corner.median_trans_mm);
  // RGB-D: the depth rendered through the lens, read at the raw pixel, lifted along the ray.
  const LensRun depth = run_frames(lens, lens, 0.4, true, 3);
  INFO("RGB-D off-axis median translation error " << depth.median_trans_mm << " mm");
  CHECK(depth.successes >= 11);
  CHECK(depth.median_trans_mm < corner.median_trans_mm);
  // A fisheye lens the same way.
  const FisheyeCameraD fe(linemod_camera<double>(), std::array<double, 4>{0.08, -0.02, 0.004, -0.001});
  const LensRun fe_corner = run_frames(fe, fe, 0.4, false, 4);
  CHECK(fe_corner.successes >= 11);
  CHECK(fe_corner.median_trans_mm < 2.0 * centre.median_trans_mm + 1.0);
}

TEST_CASE("synth through a lens: rendered depth and keypoints follow the lens model", "[camera][lens][synth]") {
  const auto setup = synth::make_demo_setup<double>(8, 2000, 9);
  REQUIRE(setup);
  const OpenCvCameraD lens(linemod_camera<double>(), kBarrel8);
  PoseD pose;
  pose.R = Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  pose.t = Eigen::Vector3d(-200, -130, 700);  // towards the top-left corner
  const auto view = synth::render_mesh(setup->mesh, pose, lens);
  REQUIRE(view);
  // Every surface pixel's depth is the z of a point of the mesh's surface on that pixel's
  // ray: reprojecting (ray * depth) lands on the pixel, and the face plane contains it.
  const Eigen::Matrix3Xd p_cam = pose.apply(setup->mesh.vertices);
  int checked = 0;
  for (int v = 0; v < view->height; v += 7)
    for (int u = 0; u < view->width; u += 7) {
      const int f = view->face[static_cast<std::size_t>(v * view->width + u)];
      if (f < 0) continue;
      const double z = view->depth_at(u, v);
      Eigen::Vector3d p(0, 0, 0);
      REQUIRE(lens.unproject(Eigen::Vector2d(u, v), z, p));
      CHECK((lens.project(p) - Eigen::Vector2d(u, v)).norm() < 1e-6);
      const Eigen::Vector3d a = p_cam.col(setup->mesh.faces(0, f)), b = p_cam.col(setup->mesh.faces(1, f)),
                            c = p_cam.col(setup->mesh.faces(2, f));
      const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
      CHECK(std::abs(n.dot(p - a)) < 1e-3);  // float depth
      ++checked;
    }
  CHECK(checked > 50);
  // The mask matches the pinhole render warped through the lens at the centre of the object.
  const Eigen::Vector2d centre_px = lens.project(pose.t);
  CHECK(view->mask[static_cast<std::size_t>(std::lround(centre_px.y()) * view->width + std::lround(centre_px.x()))] ==
        255);
  // A training sample through the lens: its crop keypoints are the lens projections.
  std::mt19937_64 rng(4);
  synth::TrainingSampleOptions<double> options;
  const auto sample = synth::make_training_sample(setup->mesh.vertices, setup->mesh.faces, setup->keypoints, lens, 128,
                                                  128, options, rng);
  REQUIRE(sample);
  const Eigen::Matrix2Xd expected = sample->crop.image_to_crop(lens.project(sample->cam_T_obj.apply(setup->keypoints)));
  CHECK((sample->keypoints_crop - expected).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("metrics through a lens: 2D projection error, MSPD and VSD's distances", "[camera][lens][metrics]") {
  const OpenCvCameraD lens(linemod_camera<double>(), kBarrel8);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-40, 40);
  Eigen::Matrix3Xd pts(3, 30);
  for (int i = 0; i < 30; ++i) pts.col(i) = Eigen::Vector3d(u(rng), u(rng), u(rng));
  PoseD truth, est;
  truth.t = Eigen::Vector3d(-220, -150, 650);  // near the top-left corner
  est = truth;
  est.R = Eigen::AngleAxisd(0.02, Eigen::Vector3d(0, 1, 0)).toRotationMatrix();
  est.t += Eigen::Vector3d(2, -1, 5);
  double mean = 0, worst = 0;  // oracle: the same sums through lens.project
  for (int i = 0; i < 30; ++i) {
    const double d = (lens.project(Eigen::Vector3d(est.R * pts.col(i) + est.t)) -
                      lens.project(Eigen::Vector3d(truth.R * pts.col(i) + truth.t)))
                         .norm();
    mean += d / 30, worst = std::max(worst, d);
  }
  const auto proj = projection_error_2d(pts, est, truth, lens);
  REQUIRE(proj);
  CHECK(*proj == Approx(mean).epsilon(1e-12));
  const auto mspd = mspd_error(pts, est, truth, lens);
  REQUIRE(mspd);
  CHECK(*mspd == Approx(worst).epsilon(1e-12));
  const auto model = ObjectModel<double>::create(pts);
  REQUIRE(model);
  CHECK(*model->mspd(est, truth, lens) == Approx(worst).epsilon(1e-12));
  CHECK(*model->projection_error(est, truth, lens) == Approx(mean).epsilon(1e-12));
  // VSD's distance image: |depth| * |(x', y', 1)| with (x', y') each pixel's undistorted ray.
  std::vector<float> depth(48 * 64, 500.f);
  const TensorView<const float, 2> dv(depth.data(), {48, 64});
  std::vector<double> dist;
  REQUIRE(depth_to_distance(dv, lens, dist));
  for (int r = 0; r < 48; r += 5)
    for (int c = 0; c < 64; c += 7) {
      Eigen::Vector2d xn(0, 0);
      REQUIRE(lens.undistort_point(Eigen::Vector2d(c, r), xn));
      CHECK(dist[static_cast<std::size_t>(r * 64 + c)] ==
            Approx(500.0 * std::sqrt(xn.squaredNorm() + 1)).epsilon(1e-12));
    }
  // The same depth for test, estimate and truth: no misalignment at any tau.
  const auto vsd = vsd_error(dv, dv, dv, lens, 100.0);
  REQUIRE(vsd);
  for (double e : *vsd) CHECK(e == 0.0);
}
