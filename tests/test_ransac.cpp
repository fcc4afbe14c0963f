// Generic RANSAC engine, PROSAC and solve_pnp_ransac: recovery under outliers, determinism,
// inlier flags for the returned pose, failures.
#include <catch2/catch.hpp>

#include <heatpose/robust/pnp_ransac.hpp>

#include <algorithm>
#include <limits>
#include <random>
#include <vector>

#include "support/test_support.hpp"

using namespace heatpose;
using heatpose_test::rotation_error_deg;

namespace {

struct Problem {
  Eigen::Matrix3Xd points;
  Eigen::Matrix2Xd pixels;
  PoseD truth;
  std::vector<bool> outlier;
};

Problem make_problem(std::mt19937_64& rng, int n, double outlier_ratio, double noise_px, double half = 50.0,
                     bool planar = false) {
  const auto cam = linemod_camera<double>();
  Problem pb;
  pb.points = heatpose_test::random_points<double>(rng, n, half);
  if (planar) pb.points.row(2).setZero();
  pb.truth = heatpose_test::random_pose<double>(rng);
  pb.pixels = cam.project(pb.truth.apply(pb.points));
  std::normal_distribution<double> noise(0.0, noise_px);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  pb.outlier.assign(static_cast<std::size_t>(n), false);
  const int num_out = static_cast<int>(outlier_ratio * n + 0.5);
  for (int i = 0; i < n; ++i) {
    if (i < num_out) {
      // Far from the true projection: a wrong keypoint somewhere in the image.
      Eigen::Vector2d o;
      do {
        o = Eigen::Vector2d(u(rng) * 640 - 0.5, u(rng) * 480 - 0.5);
      } while ((o - pb.pixels.col(i)).norm() < 20);
      pb.pixels.col(i) = o;
      pb.outlier[static_cast<std::size_t>(i)] = true;
    } else {
      pb.pixels(0, i) += noise(rng);
      pb.pixels(1, i) += noise(rng);
    }
  }
  return pb;
}

/// A 1D line-fitting estimator y = a x + b: exercises the generic engine independently.
struct LineEstimator {
  using Model = Eigen::Vector2d;
  static constexpr int kMaxSampleSize = 2;
  static constexpr int kMaxModels = 1;
  const std::vector<Eigen::Vector2d>* data = nullptr;
  int num_data() const { return static_cast<int>(data->size()); }
  int sample_size() const { return 2; }
  int solve_minimal(const int* s, Model* models) const {
    const Eigen::Vector2d p = (*data)[static_cast<std::size_t>(s[0])], q = (*data)[static_cast<std::size_t>(s[1])];
    if (std::abs(q.x() - p.x()) < 1e-12) return 0;
    const double a = (q.y() - p.y()) / (q.x() - p.x());
    models[0] = Model(a, p.y() - a * p.x());
    return 1;
  }
  double residual_squared(const Model& m, int i) const {
    const Eigen::Vector2d p = (*data)[static_cast<std::size_t>(i)];
    const double r = p.y() - (m(0) * p.x() + m(1));
    return r * r;
  }
  bool refine(const int* idx, int count, Model& m) const {
    Eigen::MatrixXd a(count, 2);
    Eigen::VectorXd b(count);
    for (int k = 0; k < count; ++k) {
      const Eigen::Vector2d p = (*data)[static_cast<std::size_t>(idx[k])];
      a(k, 0) = p.x();
      a(k, 1) = 1;
      b(k) = p.y();
    }
    m = a.colPivHouseholderQr().solve(b);
    return m.allFinite();
  }
};

}  // namespace

TEST_CASE("ransac engine: line fit with 60% outliers, LO reaches the inlier least squares", "[ransac][engine]") {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-10, 10);
  std::vector<Eigen::Vector2d> data;
  for (int i = 0; i < 40; ++i) data.emplace_back(u(rng), 0.0);
  for (int i = 0; i < 60; ++i) data.emplace_back(u(rng), u(rng) * 5);
  for (int i = 0; i < 40; ++i)
    data[static_cast<std::size_t>(i)].y() = 2.0 * data[static_cast<std::size_t>(i)].x() - 1.0 + 0.01 * u(rng);
  LineEstimator est;
  est.data = &data;
  RansacOptions<double> s;
  s.min_iterations = 0;
  const auto r = ransac(est, s, 0.2);
  REQUIRE(r.found);
  CHECK(r.model(0) == Approx(2.0).margin(0.01));
  CHECK(r.model(1) == Approx(-1.0).margin(0.05));
  CHECK(r.num_inliers >= 40);
  // The oracle: least squares on exactly the true inliers.
  std::vector<int> idx(40);
  for (int i = 0; i < 40; ++i) idx[static_cast<std::size_t>(i)] = i;
  Eigen::Vector2d ls;
  REQUIRE(est.refine(idx.data(), 40, ls));
  if (r.num_inliers == 40) CHECK((r.model - ls).norm() < 1e-9);
}

TEST_CASE("ransac engine: adaptive stopping follows the formula", "[ransac][engine]") {
  // All inliers: nothing more to draw; fewer inliers than a sample: the cap.
  CHECK(detail::ransac_required_iterations(50, 50, 3, 0.999, 1000) == 0);
  CHECK(detail::ransac_required_iterations(0, 50, 3, 0.999, 1000) == 1000);
  CHECK(detail::ransac_required_iterations(2, 50, 3, 0.999, 1000) == 1000);
  // Drawn without replacement: P = 25 * 24 * 23 / (50 * 49 * 48) = 0.117347, and
  // log(0.001) / log(1 - P) = 55.3; with 1000 points P -> 0.125 and 51.7 (the binomial limit).
  CHECK(detail::ransac_required_iterations(25, 50, 3, 0.999, 1000) == 56);
  CHECK(detail::ransac_required_iterations(500, 1000, 3, 0.999, 1000) == 52);
  // 5 of 50: P = 5.1e-4, 13536 samples, over the cap.
  CHECK(detail::ransac_required_iterations(5, 50, 3, 0.999, 10000) == 10000);
  CHECK(detail::ransac_required_iterations(5, 50, 3, 0.999, 20000) == 13536);
}

TEST_CASE("ransac engine: PROSAC draws from the best-ranked prefix first", "[ransac][prosac]") {
  detail::ProsacSampler sampler(100, 3, 5000);
  detail::RansacRng rng(3);
  int ranks[3];
  sampler.draw(1, rng, ranks);
  std::sort(ranks, ranks + 3);
  CHECK(ranks[0] == 0);
  CHECK(ranks[1] == 1);
  CHECK(ranks[2] == 2);
  int max_rank_early = 0;
  for (int t = 2; t <= 20; ++t) {
    sampler.draw(t, rng, ranks);
    for (int k = 0; k < 3; ++k) {
      max_rank_early = std::max(max_rank_early, ranks[k]);
      CHECK(ranks[k] >= 0);
      CHECK(ranks[k] < 100);
    }
    CHECK(ranks[0] != ranks[1]);
    CHECK(ranks[1] != ranks[2]);
    CHECK(ranks[0] != ranks[2]);
  }
  CHECK(max_rank_early < 20);  // T_n grows as C(n, 3): 20 draws stay in a short prefix
  int max_rank_late = 0;
  for (int t = 21; t <= 6000; ++t) {
    sampler.draw(t, rng, ranks);
    for (int k = 0; k < 3; ++k) max_rank_late = std::max(max_rank_late, ranks[k]);
  }
  CHECK(max_rank_late == 99);  // uniform over everything after T_N
}

TEST_CASE("solve_pnp_ransac: recovers the pose at 30, 50, 70 and 80% outliers", "[ransac][pnp]") {
  const auto cam = linemod_camera<double>();
  for (double ratio : {0.3, 0.5, 0.7, 0.8}) {
    std::mt19937_64 rng(100 + static_cast<std::uint64_t>(ratio * 10));
    const int trials = ratio >= 0.8 ? 10 : 20;
    int right = 0;
    for (int trial = 0; trial < trials; ++trial) {
      const Problem pb = make_problem(rng, 100, ratio, 0.7);
      const auto r = solve_pnp_ransac(pb.points, pb.pixels, cam);
      INFO("ratio " << ratio << " trial " << trial << ": " << (r ? "" : r.error().message));
      if (!r) continue;
      CHECK(r.pose.is_finite());
      const bool ok = rotation_error_deg<double>(r.pose.R, pb.truth.R) < 2.0 && (r.pose.t - pb.truth.t).norm() < 20.0;
      right += ok ? 1 : 0;
      if (ok) {
        int false_pos = 0;
        for (int i = 0; i < 100; ++i) false_pos += (r.inliers(i) && pb.outlier[static_cast<std::size_t>(i)]) ? 1 : 0;
        CHECK(false_pos <= 3);  // a random outlier may land within 3 px of its projection
      }
    }
    INFO("ratio " << ratio);
    CHECK(right >= trials - (ratio >= 0.8 ? 1 : 0));
  }
}

TEST_CASE("solve_pnp_ransac: inlier flags belong to the returned pose", "[ransac][pnp]") {
  const auto cam = linemod_camera<double>();
  std::mt19937_64 rng(42);
  const Problem pb = make_problem(rng, 60, 0.4, 1.0);
  PnpRansacOptions<double> opt;
  const auto r = solve_pnp_ransac(pb.points, pb.pixels, cam, opt);
  REQUIRE(r);
  const Eigen::Matrix2Xd proj = cam.project(r.pose.apply(pb.points));
  int count = 0;
  for (int i = 0; i < 60; ++i) {
    const bool in = (proj.col(i) - pb.pixels.col(i)).norm() < opt.threshold_px;
    CHECK(in == static_cast<bool>(r.inliers(i)));
    count += in ? 1 : 0;
  }
  CHECK(count == r.num_inliers);
  CHECK(r.inlier_rms_px < opt.threshold_px);
}

TEST_CASE("solve_pnp_ransac: same seed, same result; EPnP hypotheses; PROSAC with scores", "[ransac][pnp]") {
  const auto cam = linemod_camera<double>();
  std::mt19937_64 rng(8);
  const Problem pb = make_problem(rng, 50, 0.5, 1.0);
  PnpRansacOptions<double> opt;
  opt.ransac.seed = 1234;
  const auto a = solve_pnp_ransac(pb.points, pb.pixels, cam, opt);
  const auto b = solve_pnp_ransac(pb.points, pb.pixels, cam, opt);
  REQUIRE(a);
  REQUIRE(b);
  CHECK(a.pose.R == b.pose.R);
  CHECK(a.pose.t == b.pose.t);
  CHECK(a.iterations == b.iterations);
  CHECK((a.inliers == b.inliers).all());

  for (int size : {4, 5}) {
    PnpRansacOptions<double> e;
    e.solver = MinimalSolver::EPnP;
    e.epnp_sample_size = size;
    const auto r = solve_pnp_ransac(pb.points, pb.pixels, cam, e);
    REQUIRE(r);
    CHECK(rotation_error_deg<double>(r.pose.R, pb.truth.R) < 2.0);
  }

  // Scores that rank inliers first: PROSAC needs far fewer samples than uniform sampling.
  std::vector<double> scores(50);
  for (int i = 0; i < 50; ++i)
    scores[static_cast<std::size_t>(i)] = pb.outlier[static_cast<std::size_t>(i)] ? 0.2 : 0.9;
  PointTerms<double> terms;
  terms.weights = scores.data();
  PnpRansacOptions<double> p = opt;
  p.ransac.min_iterations = 0;
  const auto pr = solve_pnp_ransac(pb.points, pb.pixels, cam, p, terms);
  REQUIRE(pr);
  CHECK(rotation_error_deg<double>(pr.pose.R, pb.truth.R) < 2.0);
  p.ransac.sampling = Sampling::Uniform;
  const auto ur = solve_pnp_ransac(pb.points, pb.pixels, cam, p, terms);
  REQUIRE(ur);
  CHECK(pr.iterations <= ur.iterations);
}

TEST_CASE("solve_pnp_ransac: float gives float-accurate results", "[ransac][pnp]") {
  std::mt19937_64 rng(77);
  const Problem pb = make_problem(rng, 50, 0.3, 0.0);
  const Eigen::Matrix3Xf pf = pb.points.cast<float>();
  const Eigen::Matrix2Xf uf = pb.pixels.cast<float>();
  const auto r = solve_pnp_ransac(pf, uf, linemod_camera<float>());
  REQUIRE(r);
  CHECK((r.pose.R.cast<double>() - pb.truth.R).norm() < 1e-4);
  CHECK((r.pose.t.cast<double>() - pb.truth.t).norm() < 0.05);
}

TEST_CASE("solve_pnp_ransac: failures say why", "[ransac][pnp][errors]") {
  const auto cam = linemod_camera<double>();
  std::mt19937_64 rng(5);
  Problem pb = make_problem(rng, 20, 0.0, 0.0);
  auto r = solve_pnp_ransac(pb.points.leftCols(3), pb.pixels.leftCols(3), cam);
  CHECK_FALSE(r);
  CHECK(r.error().code == ErrorCode::InvalidArgument);
  pb.pixels(0, 4) = std::numeric_limits<double>::quiet_NaN();
  r = solve_pnp_ransac(pb.points, pb.pixels, cam);
  CHECK_FALSE(r);
  CHECK(r.error().message.find("image point 4") != std::string::npos);
  // Pure noise: no consensus.
  std::uniform_real_distribution<double> u(0, 640);
  Eigen::Matrix2Xd junk(2, 20);
  for (Eigen::Index i = 0; i < junk.size(); ++i) junk.data()[i] = u(rng);
  PnpRansacOptions<double> opt;
  opt.ransac.max_iterations = 300;
  opt.ransac.min_inliers = 10;
  r = solve_pnp_ransac(pb.points, junk, cam, opt);
  CHECK_FALSE(r);
  CHECK(r.error().code == ErrorCode::NoConsensus);
  CHECK(r.pose.is_finite());
  // Collinear object points: no sample gives a pose.
  Eigen::Matrix3Xd line(3, 10);
  for (int i = 0; i < 10; ++i) line.col(i) = Eigen::Vector3d(i, 2 * i, 3 * i);
  r = solve_pnp_ransac(line, cam.project((line.colwise() + Eigen::Vector3d(0, 0, 800)).eval()), cam);
  CHECK_FALSE(r);
  CHECK(r.error().code == ErrorCode::NoConsensus);
}

TEST_CASE("solve_pnp_ransac: the final pose is the least-squares optimum on the true inliers", "[ransac][pnp]") {
  // Oracle: LM on exactly the true inliers, started from the returned pose. With the refit
  // limited to points within T (2.5 sigma), the true inliers farthest from the centre were
  // lost whenever the hypothesis was slightly off in rotation, and the median rotation error
  // was 17% above this optimum.
  const auto cam = linemod_camera<double>();
  PnpRansacOptions<double> opt;
  opt.threshold_px = 5.0;  // 2.5 sigma
  for (double ratio : {0.3, 0.7}) {
    std::mt19937_64 rng(500 + static_cast<std::uint64_t>(ratio * 10));
    int optimal = 0;
    const int trials = 40;
    for (int trial = 0; trial < trials; ++trial) {
      const Problem pb = make_problem(rng, 50, ratio, 2.0, 100.0);
      const auto r = solve_pnp_ransac(pb.points, pb.pixels, cam, opt);
      REQUIRE(r);
      Eigen::Matrix3Xd in_p(3, 0);
      Eigen::Matrix2Xd in_uv(2, 0);
      for (int i = 0; i < 50; ++i)
        if (!pb.outlier[static_cast<std::size_t>(i)]) {
          in_p.conservativeResize(3, in_p.cols() + 1);
          in_uv.conservativeResize(2, in_uv.cols() + 1);
          in_p.col(in_p.cols() - 1) = pb.points.col(i);
          in_uv.col(in_uv.cols() - 1) = pb.pixels.col(i);
        }
      const auto best = refine_pose(in_p, in_uv, cam, r.pose);
      REQUIRE(best);
      optimal += rotation_error_deg<double>(best->pose.R, r.pose.R) < 1e-3 ? 1 : 0;
    }
    INFO("outlier ratio " << ratio << ": " << optimal << " of " << trials << " at the optimum");
    CHECK(optimal >= trials - 1);  // a true inlier beyond 2 T (5 sigma) is a 1-in-10^5 event
  }
}

TEST_CASE("solve_pnp_ransac: planar objects with outliers, including the mirror pose", "[ransac][pnp][planar]") {
  // Oracle: LM from the truth on the true inliers. A wrong pose is allowed only where the
  // data prefer it (the planar ambiguity), never where the pose next to the truth fits better.
  const auto cam = linemod_camera<double>();
  std::mt19937_64 rng(77);
  PnpRansacOptions<double> opt;
  opt.threshold_px = 5.0;
  int right = 0, missed = 0;
  const int trials = 40;
  for (int trial = 0; trial < trials; ++trial) {
    const Problem pb = make_problem(rng, 50, 0.3, 2.0, 100.0, true);
    const auto r = solve_pnp_ransac(pb.points, pb.pixels, cam, opt);
    REQUIRE(r);
    const bool ok = rotation_error_deg<double>(r.pose.R, pb.truth.R) < 5.0 && (r.pose.t - pb.truth.t).norm() < 50.0;
    right += ok ? 1 : 0;
    if (!ok) {
      Eigen::Matrix3Xd in_p(3, 0);
      Eigen::Matrix2Xd in_uv(2, 0);
      for (int i = 0; i < 50; ++i)
        if (!pb.outlier[static_cast<std::size_t>(i)]) {
          in_p.conservativeResize(3, in_p.cols() + 1);
          in_uv.conservativeResize(2, in_uv.cols() + 1);
          in_p.col(in_p.cols() - 1) = pb.points.col(i);
          in_uv.col(in_uv.cols() - 1) = pb.pixels.col(i);
        }
      const auto near_truth = refine_pose(in_p, in_uv, cam, pb.truth);
      const auto at_result = refine_pose(in_p, in_uv, cam, r.pose, RefineOptions<double>{});
      REQUIRE(near_truth);
      REQUIRE(at_result);
      missed += at_result->initial_cost > 1.0001 * near_truth->final_cost ? 1 : 0;
    }
  }
  INFO(right << " of " << trials << " right, " << missed << " left a better-fitting pose behind");
  CHECK(missed == 0);
  CHECK(right >= trials * 9 / 10);
}

namespace {
struct FinalLine : LineEstimator {
  static constexpr int kMaxAlternatives = 1;
  mutable int final_calls = 0;
  mutable int final_points = 0;
  bool refine_final(const int* idx, int count, Model& m) const {
    ++final_calls;
    final_points = count;
    return refine(idx, count, m);
  }
  int alternatives(const Model& m, Model* out) const {
    out[0] = -m;
    return 1;
  }
};
}  // namespace

TEST_CASE("ransac engine: the final refinement and an estimator's alternatives", "[ransac][engine]") {
  // A line estimator whose refine_final is exact least squares on the given points and whose
  // alternative is the mirrored line y = -a x - b: the engine must take the final fit on the
  // points within final_threshold_scale x T, and an alternative only when it scores better.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-10, 10);
  std::vector<Eigen::Vector2d> data;
  for (int i = 0; i < 30; ++i) {
    const double x = u(rng);
    data.emplace_back(x, 0.5 * x + 2.0 + 0.02 * u(rng));
  }
  for (int i = 0; i < 20; ++i) data.emplace_back(u(rng), 40 + u(rng));  // far outliers
  FinalLine est;
  est.data = &data;
  RansacOptions<double> opt;
  opt.final_threshold_scale = 2.0;
  const auto r = ransac(est, opt, 0.5);
  REQUIRE(r.found);
  CHECK(est.final_calls >= 1);
  // The wide set is exactly the points within 1.0 of the returned line (all 30 inliers here).
  int wide = 0;
  for (int i = 0; i < est.num_data(); ++i) wide += est.residual_squared(r.model, i) < 1.0 ? 1 : 0;
  CHECK(est.final_points == wide);
  CHECK(wide == 30);
  // Least squares on the 30 true inliers is the oracle of the final fit.
  std::vector<int> idx(30);
  for (int i = 0; i < 30; ++i) idx[static_cast<std::size_t>(i)] = i;
  Eigen::Vector2d ls;
  REQUIRE(est.refine(idx.data(), 30, ls));
  CHECK((r.model - ls).norm() < 1e-9);
  CHECK(r.model(0) == Approx(0.5).margin(0.01));  // the mirrored line scores worse: not taken

  // Engine options out of range are named.
  RansacOptions<double> bad;
  bad.confidence = 1.0;
  CHECK(bad.validate("x").error().message.find("ransac.confidence") != std::string::npos);
  bad = RansacOptions<double>{};
  bad.max_iterations = 0;
  CHECK(bad.validate("x").error().message.find("iterations") != std::string::npos);
  bad = RansacOptions<double>{};
  bad.final_threshold_scale = 0.5;
  CHECK(bad.validate("x").error().message.find("final_threshold_scale") != std::string::npos);
  CHECK(RansacOptions<double>{}.validate("x"));
}

TEST_CASE("ransac helpers: PROSAC ranking and inlier statistics", "[ransac][engine]") {
  const double scores[6] = {0.2, 0.9, 0.5, 0.9, 0.1, 0.5};
  const std::vector<int> ranking = ransac_ranking(scores, 6);
  CHECK(ranking == std::vector<int>{1, 3, 2, 5, 0, 4});  // descending, ties in index order
  std::vector<Eigen::Vector2d> data = {{0, 0}, {1, 1}, {2, 2.5}, {3, 3}, {4, 10}};
  LineEstimator est;
  est.data = &data;
  InlierMask mask(5);
  const InlierStats stats = ransac_inliers(est, Eigen::Vector2d(1, 0), 1.0, mask);
  // Residuals 0, 0, 0.5, 0, 6: four inliers, RMS sqrt(0.25 / 4).
  CHECK(stats.count == 4);
  CHECK(stats.rms == Approx(std::sqrt(0.25 / 4)));
  CHECK((mask == (InlierMask(5) << true, true, true, true, false).finished()).all());
}

TEST_CASE("solve_pnp_ransac: options are validated in every build", "[ransac][pnp][errors]") {
  const auto cam = linemod_camera<double>();
  std::mt19937_64 rng(21);
  const Problem pb = make_problem(rng, 40, 0.3, 1.0);
  auto message = [&](const PnpRansacOptions<double>& o) {
    const auto r = solve_pnp_ransac(pb.points, pb.pixels, cam, o);
    REQUIRE_FALSE(r);
    CHECK(r.error().code == ErrorCode::InvalidArgument);
    return r.error().message;
  };
  PnpRansacOptions<double> o;
  o.threshold_px = -1;
  CHECK(message(o).find("threshold_px") != std::string::npos);
  o = PnpRansacOptions<double>{};
  o.solver = MinimalSolver::EPnP;
  o.epnp_sample_size = 6;
  CHECK(message(o).find("epnp_sample_size") != std::string::npos);
  o = PnpRansacOptions<double>{};
  o.ransac.confidence = std::numeric_limits<double>::quiet_NaN();
  CHECK(message(o).find("ransac.confidence") != std::string::npos);
  o = PnpRansacOptions<double>{};
  o.ransac.max_iterations = 0;
  CHECK(message(o).find("iterations") != std::string::npos);
}

TEST_CASE("AbsolutePoseEstimator::msac_score equals the per-point MSAC loop, bound and lens included", "[ransac]") {
  // The generic loop (ransac.hpp's fallback), transcribed: sum of min(r^2, t2), +inf once the
  // running sum exceeds the bound, inliers counted by r^2 < t2.
  const auto generic = [](const heatpose::AbsolutePoseEstimator& est, const heatpose::PoseD& pose, double t2,
                          double bound, int& inliers) {
    double score = 0;
    inliers = 0;
    for (int i = 0; i < est.num_data(); ++i) {
      const double r2 = est.residual_squared(pose, i);
      if (r2 < t2) {
        score += r2;
        ++inliers;
      } else {
        score += t2;
      }
      if (score > bound) return std::numeric_limits<double>::infinity();
    }
    return score;
  };
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + trial % 23;  // below, at and across the 8-point blocks
    Eigen::Matrix3Xd x(3, n);
    Eigen::Matrix2Xd uv(2, n);
    std::vector<Eigen::Matrix2d> lens(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      x.col(i) = Eigen::Vector3d(100 * u(rng), 100 * u(rng), 100 * u(rng));
      uv.col(i) = Eigen::Vector2d(320 + 300 * u(rng), 240 + 200 * u(rng));
      lens[static_cast<std::size_t>(i)] << 1 + 0.1 * u(rng), 0.05 * u(rng), 0.05 * u(rng), 1 + 0.1 * u(rng);
    }
    heatpose::AbsolutePoseEstimator est;
    est.problem.x = x.data();
    est.problem.uv = uv.data();
    est.problem.n = n;
    est.problem.fx = 572.4, est.problem.fy = 573.6, est.problem.cx = 325.3, est.problem.cy = 242.0;
    if (trial % 2) est.problem.distortion = lens.data();
    // Poses in front of, around (some points behind the camera) and on the object.
    heatpose::PoseD pose;
    pose.R = Eigen::AngleAxisd(3 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    pose.t = Eigen::Vector3d(20 * u(rng), 20 * u(rng), trial % 3 == 0 ? 50 * u(rng) : 300 + 200 * u(rng));
    for (const double t2 : {1.0, 25.0, 1e4}) {
      int all = 0;
      const double full = generic(est, pose, t2, std::numeric_limits<double>::infinity(), all);
      for (const double bound : {std::numeric_limits<double>::infinity(), full, 0.5 * full, 0.0}) {
        int a = -1, b = -1;
        const double expected = generic(est, pose, t2, bound, a);
        const double got = est.msac_score(pose, t2, bound, b);
        CHECK(got == expected);  // bit-identical: the same arithmetic, point by point
        if (std::isfinite(expected)) CHECK(a == b);
      }
    }
  }
}
