// Hostile input to the lens models (core/opencv_camera.hpp, core/fisheye_camera.hpp) and
// the calls that take them: coefficient counts and values a calibration file can hold
// (NaN, inf, 1e300, a lens folding at the centre), pixels that are NaN, huge or beyond the
// monotone region, and the pipeline on such cameras. Every case is an error or a clean
// "cannot undistort", also with asserts off (the asan-release preset).
#include <catch2/catch.hpp>

#include <heatpose/heatpose.hpp>
#include <heatpose/synth.hpp>

#include <array>
#include <limits>
#include <vector>

#include "hostile/hostile_support.hpp"

using namespace heatpose;
using heatpose_hostile::contains;

namespace {
const PinholeCameraD kPin{600, 600, 320, 240};
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TEST_CASE("hostile lens: coefficient values and counts", "[hostile][lens]") {
  for (double bad : {kNaN, kInf, -kInf}) {
    const OpenCvCameraD cam(kPin, std::vector<double>{0.1, bad, 0, 0, 0});
    REQUIRE_FALSE(cam.validate());
    CHECK(contains(cam.validate().error().message, "coefficient 1"));
    const FisheyeCameraD fe(kPin, std::array<double, 4>{bad, 0, 0, 0});
    CHECK_FALSE(fe.validate());
    Eigen::Vector2d xn(0, 0);
    CHECK_FALSE(cam.undistort_point(Eigen::Vector2d(100, 100), xn));  // never a NaN ray
  }
  // Absurd magnitudes: either refused, or every ray the model hands out is finite and
  // reprojects onto its pixel, and PnP through it fails cleanly or gives a finite pose.
  for (double huge : {1e300, -1e300, 1e30, -1e30}) {
    const OpenCvCameraD cam(kPin, std::vector<double>{huge, huge, huge, huge, huge, huge, huge, huge});
    const FisheyeCameraD fe(kPin, std::array<double, 4>{huge, -huge, huge, -huge});
    auto check_model = [](const auto& c) {
      if (!c.validate()) return;
      Eigen::Matrix3Xd x(3, 8);
      Eigen::Matrix2Xd uv(2, 8);
      for (int i = 0; i < 8; ++i) {
        const Eigen::Vector2d px(40.0 + 70 * i, 30.0 + 50 * i);
        Eigen::Vector2d xn(0, 0);
        if (c.undistort_point(px, xn)) {
          REQUIRE(xn.allFinite());
          CHECK((c.project_normalized(xn) - px).norm() < 1e-6);
        }
        x.col(i) = Eigen::Vector3d(i % 3, (i * 7) % 5, 10.0 + i);
        uv.col(i) = px;
      }
      const auto r = solve_pnp_ransac(x, uv, c);
      if (r) CHECK(r.pose.is_finite());
    };
    check_model(cam);
    check_model(fe);
  }
  // Counts from a malformed file: none, too many, an odd number.
  const double many[40] = {};
  CHECK_FALSE(OpenCvCameraD(kPin, many, 40).validate());
  CHECK_FALSE(OpenCvCameraD(kPin, many, -3).validate());
  CHECK(OpenCvCameraD(kPin, static_cast<const double*>(nullptr), 5).validate());  // zeros: valid
  CHECK_FALSE(FisheyeCameraD(kPin, many, 5).validate());
  // A rational denominator reaching zero inside the image is a fold: pixels beyond it fail.
  const OpenCvCameraD pole(kPin, std::vector<double>{0, 0, 0, 0, 0, -2.0, 0, 0});
  REQUIRE(pole.validate());
  CHECK(pole.max_radius() < 0.71);
}

TEST_CASE("hostile lens: pixels NaN, huge or beyond the monotone region", "[hostile][lens]") {
  const OpenCvCameraD cam(kPin, std::vector<double>{-0.4, 0.05, 0.001, 0.001, 0});
  const FisheyeCameraD fe(kPin, std::array<double, 4>{-0.3, 0, 0, 0});
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(kNaN, 10), Eigen::Vector2d(10, kInf), Eigen::Vector2d(1e300, 1e300),
                                    Eigen::Vector2d(-1e12, 5), Eigen::Vector2d(320 + 600 * 5.0, 240)}) {
    Eigen::Vector2d xn(0, 0);
    CHECK_FALSE(cam.undistort_point(px, xn));
    CHECK_FALSE(fe.undistort_point(px, xn));
  }
  Eigen::Matrix2Xd px(2, 2);
  px << 100, 320 + 600 * 5.0, 100, 240;
  const auto rays = cam.undistort(px);
  REQUIRE_FALSE(rays);
  CHECK(contains(rays.error().message, "image point 1"));
  CHECK_FALSE(cam.undistort(Eigen::Matrix3Xd::Zero(3, 2)));
}

TEST_CASE("hostile lens: PnP and the pipeline refuse or skip what the lens cannot invert", "[hostile][lens]") {
  const auto& d = heatpose_hostile::demo();
  const OpenCvCameraD cam(kPin, std::vector<double>{-0.4, 0.05, 0.001, 0.001, 0});
  PoseD pose = PoseD::from_axis_angle(Eigen::Vector3d(0.2, 0.1, 0.3), Eigen::Vector3d(0, 0, 700));
  Eigen::Matrix2Xd uv = cam.project(pose.apply(d.keypoints));
  uv(0, 3) = 320 + 600 * 5.0;  // no ray reaches it
  const auto r = solve_pnp_ransac(d.keypoints, uv, cam);
  REQUIRE_FALSE(r);
  CHECK(contains(r.error().message, "solve_pnp_ransac: image point 3 cannot be undistorted"));
  CHECK_FALSE(epnp(d.keypoints, uv, cam));
  CHECK_FALSE(refine_pose(d.keypoints, uv, cam, pose));
  CHECK_FALSE(pose_covariance(d.keypoints, uv, cam, pose));
  // The pipeline stage drops that keypoint and solves from the others.
  ImageKeypoints<double> kp;
  kp.xy = uv;
  const auto est = pose_from_keypoints(kp, cam, d.keypoints);
  REQUIRE(est);
  CHECK_FALSE(est.used[3]);
  CHECK((est.pose.t - pose.t).norm() < 1e-6);
  // An invalid lens is an InvalidArgument naming the call, in every entry point.
  const OpenCvCameraD bad(kPin, std::vector<double>{0.1, 0.2, 0.3});
  const auto e = pose_from_keypoints(kp, bad, d.keypoints);
  REQUIRE_FALSE(e);
  CHECK(e.error().code == ErrorCode::InvalidArgument);
  CHECK(contains(e.error().message, "pose_from_keypoints: OpenCvCamera"));
  std::vector<float> maps(static_cast<std::size_t>(d.keypoints.cols()) * 64 * 64, 0.f);
  const TensorView<const float, 3> view(maps.data(), {d.keypoints.cols(), 64, 64});
  const auto crop = CropTransformD::from_box(Box<double>{200, 150, 200, 200}, CropOptions<double>{});
  REQUIRE(crop);
  const auto pe = estimate_pose(view, *crop, bad, d.keypoints);
  REQUIRE_FALSE(pe);
  CHECK(contains(pe.error().message, "estimate_pose: OpenCvCamera"));
  CHECK_FALSE(synth::render_mesh(d.mesh, pose, bad));
}
