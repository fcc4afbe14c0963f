// Lens-model benchmark (issue 28): heatpose's OpenCvCamera / FisheyeCamera against OpenCV
// in the same run (HEATPOSE_HAVE_OPENCV): projection parity with cv::projectPoints and
// cv::fisheye::projectPoints, the undistortion residual against cv::undistortPoints'
// default, robust PnP with the same distCoeffs on the same correspondences against
// cv::solvePnPRansac and cv::solvePnP (accuracy beside time, and the ratio), accuracy at the
// image centre against the corners, what ignoring the lens costs on the same frames, and the
// refinement's first-order lens weighting against refining through the exact model.
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <heatpose/core/fisheye_camera.hpp>
#include <heatpose/core/opencv_camera.hpp>
#include <heatpose/refine/refine_pose.hpp>
#include <heatpose/robust/pnp_ransac.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#if defined(HEATPOSE_HAVE_OPENCV)
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#endif

namespace {

using namespace heatpose;

const PinholeCameraD kPin = linemod_camera<double>();
// A strong barrel lens (rational, 8 values; one-to-one to r = 1.3, the image corner is at
// r = 0.71) and a fisheye; the RealSense-like lens of the issue.
const std::vector<double> kBarrel{-0.3, 0.1, 0.001, 0.002, -0.02, 0.05, 0.01, 0.002};
const std::vector<double> kRealSense{0.15, -0.35, 0.0012, -0.0018, 0.2};
const std::vector<double> kFisheyeK{0.08, -0.02, 0.004, -0.001};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
double now_us() {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Pixel grid over the whole 640x480 image, corners included.
std::vector<Eigen::Vector2d> grid() {
  std::vector<Eigen::Vector2d> g;
  for (double v = -0.5; v <= 479.5; v += 479.0 / 24)
    for (double u = -0.5; u <= 639.5; u += 639.0 / 32) g.emplace_back(u, v);
  return g;
}

struct Problem {
  Eigen::Matrix3Xd points;
  Eigen::Matrix2Xd pixels;
  PoseD truth;
};

/// n object points in a 200 mm cube at 700 mm whose projection centres on the image point
/// `target` (px), Gaussian noise `noise` px, the first `outliers` share moved anywhere.
template <typename Camera>
std::vector<Problem> make_problems(const Camera& cam, const Eigen::Vector2d& target, int count, int n, double noise,
                                   double outliers, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, noise);
  std::uniform_real_distribution<double> u(-1, 1), img_u(0, 639), img_v(0, 479);
  Eigen::Vector2d xn(0, 0);
  (void)cam.undistort_point(target, xn);
  std::vector<Problem> out;
  while (static_cast<int>(out.size()) < count) {
    Problem p;
    const Eigen::Vector4d q = Eigen::Vector4d::Random().normalized();
    p.truth.R = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).toRotationMatrix();
    p.truth.t = Eigen::Vector3d(xn.x(), xn.y(), 1.0) * 700.0;
    p.points.resize(3, n);
    p.pixels.resize(2, n);
    bool ok = true;
    for (int i = 0; i < n && ok; ++i) {
      p.points.col(i) = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 100.0;
      const Eigen::Vector3d c = p.truth.R * p.points.col(i) + p.truth.t;
      p.pixels.col(i) = cam.project(c) + Eigen::Vector2d(nd(rng), nd(rng));
      const Eigen::Vector2d px = p.pixels.col(i);
      Eigen::Vector2d back(0, 0);
      ok = px.x() > -0.5 && px.x() < 639.5 && px.y() > -0.5 && px.y() < 479.5 && cam.undistort_point(px, back);
      if (i < outliers * n) p.pixels.col(i) = Eigen::Vector2d(img_u(rng), img_v(rng));
    }
    if (ok) out.push_back(std::move(p));
  }
  return out;
}

struct Score {
  double rot_deg = 0, trans_mm = 0, us = 0;
  int failures = 0;
};

template <typename Solve>
Score score(const std::vector<Problem>& problems, Solve solve) {
  std::vector<double> rot, trans, times;
  Score s;
  for (const Problem& p : problems) {
    PoseD pose;
    const double t0 = now_us();
    const bool ok = solve(p, pose);
    times.push_back(now_us() - t0);
    if (!ok) {
      ++s.failures;
      continue;
    }
    const Eigen::AngleAxisd d(pose.R * p.truth.R.transpose());
    rot.push_back(std::abs(d.angle()) * 180.0 / 3.141592653589793);
    trans.push_back((pose.t - p.truth.t).norm());
  }
  s.rot_deg = median(rot), s.trans_mm = median(trans), s.us = median(times);
  return s;
}

void print_row(const char* name, const Score& s, double ref_us) {
  std::printf("  %-44s %9.3f %9.2f %9.1f %7.2fx %5d\n", name, s.rot_deg, s.trans_mm, s.us,
              ref_us > 0 ? s.us / ref_us : 1.0, s.failures);
}

#if defined(HEATPOSE_HAVE_OPENCV)
cv::Mat cv_k(const PinholeCameraD& c) { return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1); }
void to_cv(const Problem& p, std::vector<cv::Point3d>& obj, std::vector<cv::Point2d>& img) {
  obj.clear(), img.clear();
  for (Eigen::Index i = 0; i < p.points.cols(); ++i) {
    obj.emplace_back(p.points(0, i), p.points(1, i), p.points(2, i));
    img.emplace_back(p.pixels(0, i), p.pixels(1, i));
  }
}
PoseD from_cv(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  PoseD pose;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) pose.R(a, b) = r.at<double>(a, b);
    pose.t(a) = tvec.at<double>(a);
  }
  return pose;
}
#endif

void report_parity() {
  std::printf("\n## Projection and undistortion over the whole image (640x480, corners included)\n");
  std::printf("  %-28s %14s %16s %16s %12s %12s\n", "model", "proj vs OpenCV", "undist resid", "OpenCV default",
              "us/pt ours", "us/pt OpenCV");
  const auto g = grid();
  auto row = [&](const char* name, const auto& cam, const std::vector<double>& coeffs, bool fisheye) {
    double proj = -1, ours = 0, theirs = -1, t_ours = 0, t_cv = -1;
    std::vector<Eigen::Vector2d> rays;
    const double t0 = now_us();
    for (const auto& px : g) {
      Eigen::Vector2d xn(0, 0);
      if (cam.undistort_point(px, xn))
        rays.push_back(xn), ours = std::max(ours, (cam.project_normalized(xn) - px).norm());
    }
    t_ours = (now_us() - t0) / static_cast<double>(g.size());
#if defined(HEATPOSE_HAVE_OPENCV)
    std::vector<cv::Point3d> obj;
    for (const auto& r : rays) obj.emplace_back(r.x(), r.y(), 1.0);
    std::vector<cv::Point2d> img, src, und;
    const cv::Mat k = cv_k(cam.pinhole()), d(coeffs);
    if (fisheye)
      cv::fisheye::projectPoints(obj, img, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d);
    else
      cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d, img);
    proj = 0;
    for (std::size_t i = 0; i < rays.size(); ++i)
      proj = std::max(
          proj,
          (cam.project(Eigen::Vector3d(rays[i].x(), rays[i].y(), 1)) - Eigen::Vector2d(img[i].x, img[i].y)).norm());
    for (const auto& px : g) src.emplace_back(px.x(), px.y());
    const double t1 = now_us();
    if (fisheye)
      cv::fisheye::undistortPoints(src, und, k, d);
    else
      cv::undistortPoints(src, und, k, d);
    t_cv = (now_us() - t1) / static_cast<double>(g.size());
    theirs = 0;
    for (std::size_t i = 0; i < src.size(); ++i)
      theirs = std::max(theirs, (cam.project(Eigen::Vector3d(und[i].x, und[i].y, 1)) - g[i]).norm());
#else
    (void)coeffs, (void)fisheye;
#endif
    std::printf("  %-28s %14.2e %16.2e %16.2e %12.3f %12.3f\n", name, proj, ours, theirs, t_ours, t_cv);
  };
  for (int n : {4, 5, 8, 12, 14}) {
    std::vector<double> c{-0.3, 0.1, 0.001, 0.002, -0.02, 0.05, 0.01, 0.002, 0.001, -0.002, 0.003, 0.0005, 0.02, -0.03};
    c.resize(static_cast<std::size_t>(n));
    row(("OpenCV model, " + std::to_string(n) + " coefficients").c_str(), OpenCvCameraD(kPin, c), c, false);
  }
  row("RealSense-like (5)", OpenCvCameraD(kPin, kRealSense), kRealSense, false);
  row("fisheye (k1..k4)", FisheyeCameraD(kPin, kFisheyeK), kFisheyeK, true);
}

template <typename Camera>
void report_pnp(const char* lens_name, const Camera& cam, const std::vector<double>& coeffs, bool fisheye) {
  std::printf("\n## %s: PnP on n = 50 correspondences, 1 px noise, 200 mm object at 700 mm\n", lens_name);
  std::printf("  %-44s %9s %9s %9s %8s %5s\n", "", "rot deg", "trans mm", "us", "vs ours", "fail");
  const struct {
    const char* name;
    Eigen::Vector2d at;
  } places[] = {{"centre", Eigen::Vector2d(320, 240)}, {"corner", Eigen::Vector2d(75, 60)}};
  for (double outliers : {0.0, 0.3}) {
    for (const auto& place : places) {
      const auto problems = make_problems(cam, place.at, 200, 50, 1.0, outliers, 7);
      std::printf(" %s, %.0f%% outliers:\n", place.name, 100 * outliers);
      PnpRansacOptionsD opt;
      const Score ours = score(problems, [&](const Problem& p, PoseD& pose) {
        const auto r = solve_pnp_ransac(p.points, p.pixels, cam, opt);
        pose = r.pose;
        return static_cast<bool>(r);
      });
      print_row("heatpose solve_pnp_ransac (lens)", ours, ours.us);
      const Score ignored = score(problems, [&](const Problem& p, PoseD& pose) {
        const auto r = solve_pnp_ransac(p.points, p.pixels, cam.pinhole(), opt);
        pose = r.pose;
        return static_cast<bool>(r);
      });
      print_row("heatpose, lens ignored (pinhole K only)", ignored, ours.us);
#if defined(HEATPOSE_HAVE_OPENCV)
      const cv::Mat k = cv_k(cam.pinhole()), d(coeffs);
      std::vector<cv::Point3d> obj;
      std::vector<cv::Point2d> img, und;
      auto cv_ransac = [&](const Problem& p, PoseD& pose) {
        to_cv(p, obj, img);
        cv::Mat rvec, tvec;
        bool ok = false;
        if (fisheye) {  // OpenCV has no fisheye PnP: undistort to K's ideal px, then pinhole
          cv::fisheye::undistortPoints(img, und, k, d, cv::noArray(), k);
          ok = cv::solvePnPRansac(obj, und, k, cv::noArray(), rvec, tvec, false, 1000, 3.0f, 0.999);
        } else {
          ok = cv::solvePnPRansac(obj, img, k, d, rvec, tvec, false, 1000, 3.0f, 0.999);
        }
        if (ok) pose = from_cv(rvec, tvec);
        return ok;
      };
      print_row(fisheye ? "cv::fisheye::undistortPoints + solvePnPRansac" : "cv::solvePnPRansac (distCoeffs)",
                score(problems, cv_ransac), ours.us);
      if (outliers == 0.0) {
        auto cv_iter = [&](const Problem& p, PoseD& pose) {
          to_cv(p, obj, img);
          cv::Mat rvec, tvec;
          bool ok = false;
          if (fisheye) {
            cv::fisheye::undistortPoints(img, und, k, d, cv::noArray(), k);
            ok = cv::solvePnP(obj, und, k, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
          } else {
            ok = cv::solvePnP(obj, img, k, d, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
          }
          if (ok) pose = from_cv(rvec, tvec);
          return ok;
        };
        print_row(fisheye ? "cv::fisheye::undistortPoints + solvePnP" : "cv::solvePnP ITERATIVE (distCoeffs)",
                  score(problems, cv_iter), ours.us);
      }
#else
      (void)coeffs, (void)fisheye;
#endif
    }
  }
}

/// The refinement's first-order weighting (each keypoint's lens Jacobian at its undistorted
/// position) against Gauss-Newton on the exact reprojection error through the lens (central
/// differences), both started at the truth, on 300 problems near the image corner.
template <typename Camera>
void report_first_order(const char* lens_name, const Camera& cam) {
  const auto problems = make_problems(cam, Eigen::Vector2d(75, 60), 300, 50, 1.0, 0.0, 1);
  auto residuals = [&](const Problem& p, const PoseD& pose) {
    Eigen::VectorXd r(2 * p.points.cols());
    for (Eigen::Index i = 0; i < p.points.cols(); ++i)
      r.segment<2>(2 * i) = cam.project(Eigen::Vector3d(pose.R * p.points.col(i) + pose.t)) - p.pixels.col(i);
    return r;
  };
  auto step = [](const PoseD& pose, const Eigen::Matrix<double, 6, 1>& d) {
    PoseD q = pose;
    q.R = PoseD::from_axis_angle(Eigen::Vector3d(d.head<3>())).R * pose.R;
    q.t = pose.t + d.tail<3>();
    return q;
  };
  std::vector<double> first, exact, apart;
  for (const Problem& p : problems) {
    RefineOptionsD o;
    o.max_iterations = 50;
    o.cost_tolerance = 1e-14;
    const auto f = refine_pose(p.points, p.pixels, cam, p.truth, o);
    if (!f) continue;
    PoseD e = p.truth;
    for (int it = 0; it < 30; ++it) {
      const Eigen::VectorXd r = residuals(p, e);
      Eigen::MatrixXd j(r.size(), 6);
      for (int a = 0; a < 6; ++a) {
        Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
        d(a) = a < 3 ? 1e-7 : 1e-5;
        j.col(a) = (residuals(p, step(e, d)) - residuals(p, step(e, -d))) / (2 * d(a));
      }
      const Eigen::Matrix<double, 6, 1> d = -(j.transpose() * j).ldlt().solve(j.transpose() * r);
      e = step(e, d);
      if (d.norm() < 1e-12) break;
    }
    first.push_back((f->pose.t - p.truth.t).norm());
    exact.push_back((e.t - p.truth.t).norm());
    apart.push_back((f->pose.t - e.t).norm());
  }
  std::printf("  %-52s %10.4f %10.4f %12.5f\n", lens_name, median(first), median(exact), median(apart));
}

void BM_UndistortBarrel(benchmark::State& state) {
  const OpenCvCameraD cam(kPin, kBarrel);
  const auto g = grid();
  for (auto _ : state)
    for (const auto& px : g) {
      Eigen::Vector2d xn(0, 0);
      benchmark::DoNotOptimize(cam.undistort_point(px, xn));
      benchmark::DoNotOptimize(xn);
    }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(g.size()));
}
BENCHMARK(BM_UndistortBarrel);

void BM_PnpRansacBarrel(benchmark::State& state) {
  const OpenCvCameraD cam(kPin, kBarrel);
  const auto problems = make_problems(cam, Eigen::Vector2d(75, 60), 20, 50, 1.0, 0.3, 3);
  std::size_t i = 0;
  for (auto _ : state) {
    const Problem& p = problems[i++ % problems.size()];
    benchmark::DoNotOptimize(solve_pnp_ransac(p.points, p.pixels, cam));
  }
}
BENCHMARK(BM_PnpRansacBarrel);

}  // namespace

int main(int argc, char** argv) {
  bool report_only = false;
  std::vector<char*> args{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--report-only")
      report_only = true;
    else
      args.push_back(argv[i]);
  }
  std::printf("# Lens models (LINEMOD intrinsics; medians over 200 problems; times per call, us)\n");
  report_parity();
  report_pnp("strong barrel lens (OpenCV model, 8 coefficients)", OpenCvCameraD(kPin, kBarrel), kBarrel, false);
  report_pnp("RealSense-like lens (OpenCV model, 5 coefficients)", OpenCvCameraD(kPin, kRealSense), kRealSense, false);
  report_pnp("fisheye lens (cv::fisheye, k1..k4)", FisheyeCameraD(kPin, kFisheyeK), kFisheyeK, true);
  std::printf("\n## Refinement near the corner: first-order lens weighting vs exact through the lens (median mm)\n");
  std::printf("  %-52s %10s %10s %12s\n", "lens", "first", "exact", "apart");
  report_first_order("strong barrel lens (8 coefficients)", OpenCvCameraD(kPin, kBarrel));
  report_first_order("RealSense-like lens (5 coefficients)", OpenCvCameraD(kPin, kRealSense));
  report_first_order("fisheye lens", FisheyeCameraD(kPin, kFisheyeK));
  if (report_only) return 0;
  int bargc = static_cast<int>(args.size());
  benchmark::Initialize(&bargc, args.data());
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
