// PnP benchmark: EPnP, P3P, refinement and RANSAC, with accuracy beside time, and the same
// problems through OpenCV (cv::solvePnP EPNP / SQPNP / ITERATIVE, cv::solvePnPRansac) when
// HEATPOSE_HAVE_OPENCV is set, and P3P through PoseLib (poselib::p3p, Ding et al. 2023, and
// poselib::p3p_lambdatwist) when HEATPOSE_HAVE_POSELIB is set: an installed PoseLib found by
// find_package(PoseLib), e.g. built from its public source with -DCMAKE_INSTALL_PREFIX=/opt/poselib
// and configured here with -DCMAKE_PREFIX_PATH=/opt/poselib. Report: median / p90 rotation (deg) and translation (mm)
// errors, share of wrong poses (> 5 deg or > 50 mm... see kWrong*), median time, ratio.
#include <benchmark/benchmark.h>

#include <heatpose/refine/refine_pose.hpp>
#include <heatpose/robust/pnp_ransac.hpp>
#include <heatpose/solvers/epnp.hpp>
#include <heatpose/solvers/p3p.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "support/test_support.hpp"

#if defined(HEATPOSE_HAVE_OPENCV)
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#endif
#if defined(HEATPOSE_HAVE_POSELIB)
#include <PoseLib/robust.h>
#include <PoseLib/solvers/p3p.h>
#include <PoseLib/solvers/p3p_lambdatwist.h>
#endif

namespace {

using namespace heatpose;
constexpr double kWrongDeg = 5.0;
constexpr double kWrongMm = 50.0;  // 5 cm

/// Where the object points come from: uniform in a cube of side 2 * half (mm) whose centre
/// sits at a depth in [z_min, z_max] near the optical axis.
struct Scene {
  std::string name;
  double half = 50.0;
  double z_min = 600.0, z_max = 1200.0;
};

/// The reference setting: sized so that cv::solvePnP EPNP's median rotation error at
/// n = 50, 2 px is about the 0.65 deg the issue quotes (a LINEMOD-sized object). `--half H`
/// overrides its half size for calibration.
Scene g_reference{"reference", 100.0, 600.0, 1200.0};
/// A harder one: half the size, so twice the relative noise.
const Scene kSmall{"small", 50.0, 600.0, 1200.0};

struct Problem {
  Eigen::Matrix3Xd points;
  Eigen::Matrix2Xd pixels;
  PoseD truth;
  int num_outliers = 0;  ///< the first num_outliers correspondences are wrong
};

std::vector<Problem> make_problems(const Scene& scene, int count, int n, double outliers, double noise, bool planar,
                                   std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto cam = linemod_camera<double>();
  std::normal_distribution<double> nd(0.0, noise);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Problem> out;
  for (int k = 0; k < count; ++k) {
    Problem p;
    p.points = heatpose_test::random_points<double>(rng, n, scene.half);
    if (planar) p.points.row(2).setZero();
    p.truth = heatpose_test::random_pose<double>(rng, scene.z_min, scene.z_max);
    p.pixels = cam.project(p.truth.apply(p.points));
    p.num_outliers = static_cast<int>(outliers * n + 0.5);
    for (int i = 0; i < n; ++i) {
      if (i < p.num_outliers) {
        p.pixels.col(i) = Eigen::Vector2d(u(rng) * 640, u(rng) * 480);
      } else {
        p.pixels(0, i) += nd(rng);
        p.pixels(1, i) += nd(rng);
      }
    }
    out.push_back(p);
  }
  return out;
}

/// The statistical floor: LM started at the truth on the true inliers only, i.e. the local
/// least-squares optimum a perfect outlier filter would reach.
bool oracle_solve(const Problem& p, PoseD& pose) {
  const Eigen::Index first = p.num_outliers, count = p.points.cols() - first;
  const auto r = refine_pose(p.points.rightCols(count), p.pixels.rightCols(count), linemod_camera<double>(), p.truth);
  if (!r) return false;
  pose = r->pose;
  return true;
}

struct Stats {
  double median_us = 0, med_rot = 0, p90_rot = 0, med_t = 0, p90_t = 0, wrong = 0;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

/// Runs `solve` on every problem `reps` times; the time is the median over repetitions of
/// the mean per-call time.
Stats run(const std::vector<Problem>& problems, int reps, const std::function<bool(const Problem&, PoseD&)>& solve) {
  std::vector<double> times, rot, tr;
  int wrong = 0;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (const Problem& p : problems) {
      PoseD pose;
      const bool ok = solve(p, pose);
      benchmark::DoNotOptimize(pose);
      if (r == 0) {
        const double e = ok ? heatpose_test::rotation_error_deg<double>(pose.R, p.truth.R) : 180.0;
        const double et = ok ? (pose.t - p.truth.t).norm() : 1e9;
        rot.push_back(e);
        tr.push_back(et);
        wrong += (e > kWrongDeg || et > kWrongMm) ? 1 : 0;
      }
    }
    times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() /
                    static_cast<double>(problems.size()));
  }
  Stats s;
  s.median_us = quantile(times, 0.5);
  s.med_rot = quantile(rot, 0.5);
  s.p90_rot = quantile(rot, 0.9);
  s.med_t = quantile(tr, 0.5);
  s.p90_t = quantile(tr, 0.9);
  s.wrong = 100.0 * wrong / static_cast<double>(problems.size());
  return s;
}

void print_row(const std::string& name, const Stats& s, const Stats* ours) {
  std::printf("| %-34s | %9.1f | %6.3f | %6.3f | %6.2f | %6.2f | %5.1f%% |", name.c_str(), s.median_us, s.med_rot,
              s.p90_rot, s.med_t, s.p90_t, s.wrong);
  if (ours)
    std::printf(" %6.3f |", ours->median_us / s.median_us);
  else
    std::printf("        |");
  std::printf("\n");
}

#if defined(HEATPOSE_HAVE_OPENCV)
cv::Mat camera_matrix() {
  const auto c = linemod_camera<double>();
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}
bool cv_solve(const Problem& p, PoseD& pose, int flags, bool ransac, int iterations = 100) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (Eigen::Index i = 0; i < p.points.cols(); ++i) {
    obj.emplace_back(p.points(0, i), p.points(1, i), p.points(2, i));
    img.emplace_back(p.pixels(0, i), p.pixels(1, i));
  }
  cv::Mat rvec, tvec;
  bool ok = false;
  if (ransac)
    ok = cv::solvePnPRansac(obj, img, camera_matrix(), cv::noArray(), rvec, tvec, false, iterations, 8.0f, 0.99,
                            cv::noArray(), flags);
  else
    ok = cv::solvePnP(obj, img, camera_matrix(), cv::noArray(), rvec, tvec, false, flags);
  if (!ok || rvec.empty()) return false;
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) pose.R(a, b) = r.at<double>(a, b);
    pose.t(a) = tvec.at<double>(a);
  }
  return pose.is_finite();
}
#endif

void header(const char* title) {
  std::printf("\n### %s\n\n", title);
  std::printf("| %-34s | %9s | %6s | %6s | %6s | %6s | %6s | %6s |\n", "method", "time us", "rot50", "rot90", "t50mm",
              "t90mm", "wrong", "ours/x");
  std::printf("|%s|---:|---:|---:|---:|---:|---:|---:|\n", std::string(36, '-').c_str());
}

/// P3P alone: 20 000 noise-free triples of the reference scene as unit bearings, every solver
/// timed in interleaved rounds (the time is the median over rounds of the mean per call), with
/// the rotation error of the solution nearest the truth and, for each peer, the share of
/// triples where it returns the same solutions as p3p_ding (same count, each pose within 1e-6).
void report_p3p(int rounds) {
  const auto cam = linemod_camera<double>();
  const auto problems = make_problems(g_reference, 20000, 3, 0.0, 0.0, false, 23);
  const std::size_t n = problems.size();
  std::vector<std::array<Eigen::Vector3d, 3>> xs(n), ys(n);
  for (std::size_t k = 0; k < n; ++k)
    for (int i = 0; i < 3; ++i) {
      xs[k][static_cast<std::size_t>(i)] = problems[k].points.col(i);
      ys[k][static_cast<std::size_t>(i)] = cam.ray(Eigen::Vector2d(problems[k].pixels.col(i))).normalized();
    }
  struct Solver {
    std::string name;
    std::function<int(std::size_t, PoseD*)> solve;  // the poses of triple k (up to 4)
    std::vector<double> ns;
  };
  std::vector<Solver> solvers;
  solvers.push_back({"heatpose p3p_ding (default)",
                     [&](std::size_t k, PoseD* out) { return p3p_ding(xs[k].data(), ys[k].data(), out); },
                     {}});
  solvers.push_back({"heatpose p3p_lambda_twist",
                     [&](std::size_t k, PoseD* out) { return p3p_lambda_twist(xs[k].data(), ys[k].data(), out); },
                     {}});
#if defined(HEATPOSE_HAVE_POSELIB)
  std::vector<std::vector<Eigen::Vector3d>> pl_x(n), pl_X(n);
  for (std::size_t k = 0; k < n; ++k) {
    pl_x[k].assign(ys[k].begin(), ys[k].end());
    pl_X[k].assign(xs[k].begin(), xs[k].end());
  }
  std::vector<poselib::CameraPose> pl_out;
  pl_out.reserve(4);
  const auto from_poselib = [&](PoseD* out) {
    for (std::size_t i = 0; i < pl_out.size(); ++i) {
      out[i].R = pl_out[i].R();
      out[i].t = pl_out[i].t;
    }
    return static_cast<int>(pl_out.size());
  };
  solvers.push_back({"poselib::p3p (Ding et al.)",
                     [&](std::size_t k, PoseD* out) {
                       poselib::p3p(pl_x[k], pl_X[k], &pl_out);
                       return from_poselib(out);
                     },
                     {}});
  solvers.push_back({"poselib::p3p_lambdatwist",
                     [&](std::size_t k, PoseD* out) {
                       poselib::p3p_lambdatwist(pl_x[k], pl_X[k], &pl_out);
                       return from_poselib(out);
                     },
                     {}});
#endif
  // Timing: each round runs every solver over all triples (direct calls, no std::function in
  // the loop for heatpose; PoseLib's vectors are prepared outside the timed loop).
  PoseD out[4];
  for (int round = 0; round < rounds; ++round)
    for (std::size_t v = 0; v < solvers.size(); ++v) {
      int total = 0;
      const auto t0 = std::chrono::steady_clock::now();
      if (v == 0) {
        for (std::size_t k = 0; k < n; ++k) total += p3p_ding(xs[k].data(), ys[k].data(), out);
      } else if (v == 1) {
        for (std::size_t k = 0; k < n; ++k) total += p3p_lambda_twist(xs[k].data(), ys[k].data(), out);
      } else {
#if defined(HEATPOSE_HAVE_POSELIB)
        for (std::size_t k = 0; k < n; ++k)
          total +=
              v == 2 ? poselib::p3p(pl_x[k], pl_X[k], &pl_out) : poselib::p3p_lambdatwist(pl_x[k], pl_X[k], &pl_out);
#endif
      }
      benchmark::DoNotOptimize(total);
      solvers[v].ns.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                              static_cast<double>(n));
    }
  std::printf("\n### P3P alone: 20000 noise-free triples (reference scene), %d interleaved rounds\n\n", rounds);
  std::printf("| %-30s | %9s | %10s | %10s | %13s | %8s |\n", "solver", "ns/call", "solutions", "rot50 deg",
              "same as ding", "x/ding");
  std::printf("|%s|---:|---:|---:|---:|---:|\n", std::string(32, '-').c_str());
  const double ding_ns = quantile(solvers[0].ns, 0.5);
  for (Solver& solver : solvers) {
    std::vector<double> rot;
    int solutions = 0, same = 0;
    for (std::size_t k = 0; k < n; ++k) {
      PoseD mine[4], theirs[4];
      const int a = solver.solve(k, theirs), b = p3p_ding(xs[k].data(), ys[k].data(), mine);
      solutions += a;
      double best = 180.0;
      for (int i = 0; i < a; ++i)
        best = std::min(best, heatpose_test::rotation_error_deg<double>(theirs[i].R, problems[k].truth.R));
      rot.push_back(best);
      bool equal = a == b;
      for (int i = 0; equal && i < a; ++i) {
        bool hit = false;
        for (int j = 0; j < b; ++j)
          hit = hit || ((theirs[i].R - mine[j].R).norm() < 1e-6 && (theirs[i].t - mine[j].t).norm() < 1e-6 * 1000);
        equal = hit;
      }
      same += equal ? 1 : 0;
    }
    const double ns = quantile(solver.ns, 0.5);
    std::printf("| %-30s | %9.1f | %10d | %10.2e | %12.2f%% | %8.3f |\n", solver.name.c_str(), ns, solutions,
                quantile(rot, 0.5), 100.0 * same / static_cast<double>(n), ns / ding_ns);
  }
}

void report(const Scene& scene, int reps) {
  const auto cam = linemod_camera<double>();
  const double noise = 2.0;
  std::printf("\n## Scene \"%s\": points uniform in a %.0f mm cube at %.0f-%.0f mm\n", scene.name.c_str(),
              2 * scene.half, scene.z_min, scene.z_max);
  for (int n : {8, 50, 200}) {
    for (int planar = 0; planar < 2; ++planar) {
      const auto problems = make_problems(scene, 1000, n, 0.0, noise, planar != 0, 17u + static_cast<unsigned>(n));
      std::string title = "Non-robust PnP, n = " + std::to_string(n) + (planar ? ", planar" : "") + ", noise 2 px";
      header(title.c_str());
      const Stats ours = run(problems, reps, [&](const Problem& p, PoseD& pose) {
        const auto r = epnp(p.points, p.pixels, cam);
        if (r) pose = *r;
        return static_cast<bool>(r);
      });
      print_row("heatpose epnp", ours, nullptr);
      EpnpOptions<double> opt;
      opt.refine_iterations = 5;
      print_row("heatpose epnp + LM (5 it)",
                run(problems, reps,
                    [&](const Problem& p, PoseD& pose) {
                      const auto r = epnp(p.points, p.pixels, cam, opt);
                      if (r) pose = *r;
                      return static_cast<bool>(r);
                    }),
                nullptr);
      print_row("oracle: LM from the truth", run(problems, 1, oracle_solve), nullptr);
#if defined(HEATPOSE_HAVE_OPENCV)
      print_row("cv::solvePnP EPNP",
                run(problems, reps,
                    [](const Problem& p, PoseD& pose) { return cv_solve(p, pose, cv::SOLVEPNP_EPNP, false); }),
                &ours);
      print_row("cv::solvePnP SQPNP",
                run(problems, reps,
                    [](const Problem& p, PoseD& pose) { return cv_solve(p, pose, cv::SOLVEPNP_SQPNP, false); }),
                &ours);
      print_row("cv::solvePnP ITERATIVE",
                run(problems, reps,
                    [](const Problem& p, PoseD& pose) { return cv_solve(p, pose, cv::SOLVEPNP_ITERATIVE, false); }),
                &ours);
#endif
    }
  }
  // RANSAC: n = 50 from 30% to 90% outliers, n = 200 at 70-90% (100 problems there).
  const std::vector<std::pair<int, double>> robust_cases{{50, 0.3}, {50, 0.5},  {50, 0.7},  {50, 0.8},
                                                         {50, 0.9}, {200, 0.7}, {200, 0.8}, {200, 0.9}};
  for (const auto& [n, outliers] : robust_cases) {
    const auto problems = make_problems(scene, n == 50 ? 200 : 100, n, outliers, noise, false, 99);
    std::string title = "RANSAC, n = " + std::to_string(n) + ", " +
                        std::to_string(static_cast<int>(outliers * 100 + 0.5)) + "% outliers, noise 2 px";
    header(title.c_str());
    PnpRansacOptions<double> opt;
    opt.threshold_px = 5.0;  // 2.45 sigma for sigma = 2 px
    double ours_samples = 0;
    const Stats ours = run(problems, reps, [&](const Problem& p, PoseD& pose) {
      const auto r = solve_pnp_ransac(p.points, p.pixels, cam, opt);
      pose = r.pose;
      ours_samples += r.iterations;
      return static_cast<bool>(r);
    });
    ours_samples /= static_cast<double>(reps) * static_cast<double>(problems.size());
    print_row("heatpose solve_pnp_ransac (P3P)", ours, nullptr);
    std::printf("|   (minimal samples per call: %.0f; us per sample: %.3f) | | | | | | | |\n", ours_samples,
                ours.median_us / ours_samples);
    print_row("oracle: LM from the truth, true inliers", run(problems, 1, oracle_solve), nullptr);
#if defined(HEATPOSE_HAVE_POSELIB)
    {
      // PoseLib's LO-RANSAC under heatpose's stopping rule: the same confidence (0.999), no
      // trial multiplier (PoseLib's default 3), heatpose's 10 / 10000 iteration bounds (PoseLib:
      // 1000 / 100000), the same threshold in px; PoseLib's own bundle adjustment afterwards.
      // Its all-inlier probability is hypergeometric (without replacement), heatpose's binomial:
      // at n = 50 PoseLib plans ~10-20% more samples for the same inlier count, so the per-sample
      // times are the fairer comparison of the two loops.
      poselib::AbsolutePoseOptions pl;
      pl.max_error = opt.threshold_px;
      pl.ransac.success_prob = opt.ransac.confidence;
      pl.ransac.dyn_num_trials_mult = 1.0;
      pl.ransac.min_iterations = static_cast<std::size_t>(opt.ransac.min_iterations);
      pl.ransac.max_iterations = static_cast<std::size_t>(opt.ransac.max_iterations);
      const poselib::Camera pl_camera("PINHOLE", {cam.fx, cam.fy, cam.cx, cam.cy}, 640, 480);
      std::vector<std::vector<Eigen::Vector2d>> p2(problems.size());
      std::vector<std::vector<Eigen::Vector3d>> p3(problems.size());
      for (std::size_t k = 0; k < problems.size(); ++k)
        for (Eigen::Index i = 0; i < problems[k].points.cols(); ++i) {
          p2[k].push_back(problems[k].pixels.col(i));
          p3[k].push_back(problems[k].points.col(i));
        }
      double pl_samples = 0;
      std::vector<char> inliers;
      const Stats theirs = run(problems, reps, [&](const Problem& p, PoseD& pose) {
        const std::size_t k = static_cast<std::size_t>(&p - problems.data());
        poselib::Image image(poselib::CameraPose(), pl_camera);
        const poselib::RansacStats stats = poselib::estimate_absolute_pose(p2[k], p3[k], pl, &image, &inliers);
        pl_samples += static_cast<double>(stats.iterations);
        pose.R = image.pose.R();
        pose.t = image.pose.t;
        return stats.num_inliers > 3;
      });
      pl_samples /= static_cast<double>(reps) * static_cast<double>(problems.size());
      print_row("poselib::estimate_absolute_pose", theirs, &ours);
      std::printf(
          "|   (minimal samples per call: %.0f; us per sample: %.3f; ours / theirs per sample: %.3f) | | | | | | | |\n",
          pl_samples, theirs.median_us / pl_samples, (ours.median_us / ours_samples) / (theirs.median_us / pl_samples));
    }
#endif
#if defined(HEATPOSE_HAVE_OPENCV)
    if (n != 50 || outliers > 0.75) continue;  // OpenCV's rows: the original three cases
    cv::setNumThreads(1);
    print_row("cv::solvePnPRansac defaults",
              run(problems, reps,
                  [](const Problem& p, PoseD& pose) { return cv_solve(p, pose, cv::SOLVEPNP_ITERATIVE, true, 100); }),
              &ours);
    print_row("cv::solvePnPRansac P3P",
              run(problems, reps,
                  [](const Problem& p, PoseD& pose) { return cv_solve(p, pose, cv::SOLVEPNP_P3P, true, 100); }),
              &ours);
    if (outliers > 0.6)
      print_row(
          "cv::solvePnPRansac 1000 iterations",
          run(problems, reps,
              [](const Problem& p, PoseD& pose) { return cv_solve(p, pose, cv::SOLVEPNP_ITERATIVE, true, 1000); }),
          &ours);
#endif
  }
}

void BM_p3p(benchmark::State& state) {
  const auto problems = make_problems(g_reference, 64, 3, 0.0, 0.0, false, 5);
  const auto cam = linemod_camera<double>();
  std::size_t k = 0;
  for (auto _ : state) {
    const Problem& p = problems[k++ % problems.size()];
    benchmark::DoNotOptimize(p3p(p.points, p.pixels, cam));
  }
}
BENCHMARK(BM_p3p);

void BM_epnp(benchmark::State& state) {
  const auto problems = make_problems(g_reference, 64, static_cast<int>(state.range(0)), 0.0, 2.0, false, 6);
  const auto cam = linemod_camera<double>();
  std::size_t k = 0;
  for (auto _ : state) {
    const Problem& p = problems[k++ % problems.size()];
    benchmark::DoNotOptimize(epnp(p.points, p.pixels, cam));
  }
}
BENCHMARK(BM_epnp)->Arg(8)->Arg(50)->Arg(200);

void BM_refine(benchmark::State& state) {
  const auto problems = make_problems(g_reference, 64, static_cast<int>(state.range(0)), 0.0, 2.0, false, 7);
  const auto cam = linemod_camera<double>();
  std::size_t k = 0;
  for (auto _ : state) {
    const Problem& p = problems[k++ % problems.size()];
    benchmark::DoNotOptimize(refine_pose(p.points, p.pixels, cam, p.truth));
  }
}
BENCHMARK(BM_refine)->Arg(8)->Arg(50)->Arg(200);

void BM_ransac(benchmark::State& state) {
  const auto problems = make_problems(g_reference, 64, static_cast<int>(state.range(0)), 0.3, 2.0, false, 8);
  const auto cam = linemod_camera<double>();
  PnpRansacOptions<double> opt;
  opt.threshold_px = 5.0;
  std::size_t k = 0;
  for (auto _ : state) {
    const Problem& p = problems[k++ % problems.size()];
    benchmark::DoNotOptimize(solve_pnp_ransac(p.points, p.pixels, cam, opt));
  }
}
BENCHMARK(BM_ransac)->Arg(8)->Arg(50)->Arg(200);

}  // namespace

int main(int argc, char** argv) {
  int reps = 5;
  bool report_only = false, small = true, p3p_only = false;
  std::vector<char*> args{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a(argv[i]);
    if (a == "--report-only")
      report_only = true;
    else if (a == "--reference-only")
      small = false;
    else if (a == "--p3p-only")
      p3p_only = true;
    else if (a == "--half" && i + 1 < argc)
      g_reference.half = std::atof(argv[++i]);
    else
      args.push_back(argv[i]);
  }
  std::printf(
      "# PnP report (LINEMOD intrinsics, Gaussian pixel noise; wrong = rotation > %.0f deg or "
      "translation > %.0f mm; time = median of %d repetitions of the mean per call)\n",
      kWrongDeg, kWrongMm, reps);
  report_p3p(9);
  if (p3p_only) return 0;
  report(g_reference, reps);
  if (small) report(kSmall, reps);
  if (report_only) return 0;
  int bargc = static_cast<int>(args.size());
  benchmark::Initialize(&bargc, args.data());
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
