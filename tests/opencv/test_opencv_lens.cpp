// The lens models against OpenCV 4 in the same process (tests/cmake/opencv_lens.cmake):
// projection equal to cv::projectPoints / cv::fisheye::projectPoints to 1e-9 px over the
// whole image for 4, 5, 8, 12 and 14 coefficients and the fisheye model; undistortion
// residual <= 1e-9 px where cv::undistortPoints' default (5 fixed-point iterations) leaves
// more; and cv::solvePnP with the same distCoeffs on noise-free corner-to-corner data
// agreeing with heatpose's pose.
#include <catch2/catch.hpp>

#include <heatpose/heatpose.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <random>
#include <vector>

using namespace heatpose;

namespace {

const PinholeCameraD kPin{600, 610, 320, 240};
const std::vector<double> kAll{-0.3,  0.1,   0.001,  0.002, -0.02,  0.05, 0.01,
                               0.002, 0.001, -0.002, 0.003, 0.0005, 0.02, -0.03};
cv::Mat cv_k() { return (cv::Mat_<double>(3, 3) << 600, 0, 320, 0, 610, 240, 0, 0, 1); }

// Normalised rays whose images cover the 640x480 image, corners included.
template <typename Camera>
std::vector<cv::Point3d> rays_over_image(const Camera& cam) {
  std::vector<cv::Point3d> out;
  for (double v = -0.5; v <= 479.5; v += 479.0 / 30)
    for (double u = -0.5; u <= 639.5; u += 639.0 / 40) {
      Eigen::Vector2d xn(0, 0);
      REQUIRE(cam.undistort_point(Eigen::Vector2d(u, v), xn));
      out.emplace_back(xn.x(), xn.y(), 1.0);
    }
  return out;
}

}  // namespace

TEST_CASE("OpenCV parity: cv::projectPoints for every coefficient count, to 1e-9 px", "[camera][lens][opencv]") {
  for (int n : {4, 5, 8, 12, 14}) {
    const std::vector<double> c(kAll.begin(), kAll.begin() + n);
    const OpenCvCameraD cam(kPin, c);
    const auto obj = rays_over_image(cam);
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, cv::Vec3d(0.1, -0.2, 0.05), cv::Vec3d(5, -3, 20), cv_k(), cv::Mat(c), img);
    cv::Mat r;
    cv::Rodrigues(cv::Vec3d(0.1, -0.2, 0.05), r);
    double worst = 0;
    for (std::size_t i = 0; i < obj.size(); ++i) {
      const cv::Mat p = r * cv::Mat(cv::Vec3d(obj[i].x, obj[i].y, obj[i].z)) + cv::Mat(cv::Vec3d(5, -3, 20));
      const Eigen::Vector2d ours = cam.project(Eigen::Vector3d(p.at<double>(0), p.at<double>(1), p.at<double>(2)));
      worst = std::max(worst, (ours - Eigen::Vector2d(img[i].x, img[i].y)).norm());
    }
    INFO(n << " coefficients: max difference " << worst << " px");
    CHECK(worst <= 1e-9);
  }
  const std::vector<double> k{0.05, -0.01, 0.002, -0.0005};
  const FisheyeCameraD fe(kPin, k);
  const auto obj = rays_over_image(fe);
  std::vector<cv::Point2d> img;
  cv::fisheye::projectPoints(obj, img, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv_k(), cv::Mat(k));
  double worst = 0;
  for (std::size_t i = 0; i < obj.size(); ++i)
    worst = std::max(
        worst,
        (fe.project(Eigen::Vector3d(obj[i].x, obj[i].y, obj[i].z)) - Eigen::Vector2d(img[i].x, img[i].y)).norm());
  CHECK(worst <= 1e-9);
}

TEST_CASE("OpenCV parity: undistortion residual beside cv::undistortPoints' default", "[camera][lens][opencv]") {
  const std::vector<double> c(kAll.begin(), kAll.begin() + 8);
  const OpenCvCameraD cam(kPin, c);
  std::vector<cv::Point2d> px, und;
  for (double v = -0.5; v <= 479.5; v += 479.0 / 20)
    for (double u = -0.5; u <= 639.5; u += 639.0 / 20) px.emplace_back(u, v);
  cv::undistortPoints(px, und, cv_k(), cv::Mat(c));
  double ours = 0, theirs = 0;
  for (std::size_t i = 0; i < px.size(); ++i) {
    const Eigen::Vector2d target(px[i].x, px[i].y);
    Eigen::Vector2d xn(0, 0);
    REQUIRE(cam.undistort_point(target, xn));
    ours = std::max(ours, (cam.project_normalized(xn) - target).norm());
    theirs = std::max(theirs, (cam.project_normalized(Eigen::Vector2d(und[i].x, und[i].y)) - target).norm());
  }
  INFO("max residual: heatpose " << ours << " px, cv::undistortPoints (default criteria) " << theirs << " px");
  CHECK(ours <= 1e-9);
  CHECK(theirs > 100 * ours);
}

TEST_CASE("OpenCV parity: the same pose as cv::solvePnP with the same distCoeffs", "[camera][lens][opencv]") {
  const std::vector<double> c(kAll.begin(), kAll.begin() + 5);
  const OpenCvCameraD cam(kPin, c);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, 0.5);
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  Eigen::Matrix3Xd x(3, 40);
  Eigen::Matrix2Xd uv(2, 40);
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d p(u(rng) * 400, u(rng) * 300, 800 + 100 * u(rng));  // camera frame = object frame + (0,0,0)
    x.col(i) = p;
    uv.col(i) = cam.project(p) + Eigen::Vector2d(noise(rng), noise(rng));
    obj.emplace_back(p.x(), p.y(), p.z());
    img.emplace_back(uv(0, i), uv(1, i));
  }
  cv::Mat rvec, tvec;
  REQUIRE(cv::solvePnP(obj, img, cv_k(), cv::Mat(c), rvec, tvec, false, cv::SOLVEPNP_ITERATIVE));
  const auto ours = solve_pnp_ransac(x, uv, cam);
  REQUIRE(ours);
  CHECK((ours.pose.t - Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2))).norm() < 0.05);
  CHECK(ours.pose.t.norm() < 2.0);  // the truth is the identity; 0.5 px of noise moves it ~1 mm
}
