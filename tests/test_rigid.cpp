// Kabsch / Umeyama and rigid RANSAC.
#include <catch2/catch.hpp>

#include <heatpose/robust/rigid_ransac.hpp>
#include <heatpose/solvers/rigid.hpp>

#include <limits>
#include <random>
#include <vector>

#include "support/test_support.hpp"

using namespace heatpose;
using heatpose_test::tol;

TEMPLATE_TEST_CASE("kabsch/umeyama: exact recovery, planar sets, scale", "[rigid]", float, double) {
  using S = TestType;
  std::mt19937_64 rng(2);
  for (int n : {3, 4, 10, 500}) {
    for (int planar = 0; planar < 2; ++planar) {
      Eigen::Matrix<S, 3, Eigen::Dynamic> src = heatpose_test::random_points<S>(rng, n);
      if (planar) src.row(1).setZero();
      const Pose<S> truth = heatpose_test::random_pose<S>(rng);
      const Eigen::Matrix<S, 3, Eigen::Dynamic> dst = truth.apply(src);
      const auto k = kabsch(src, dst);
      REQUIRE(k);
      CHECK((k->R - truth.R).norm() < tol<S>(1e-10, 1e-4));
      CHECK((k->t - truth.t).norm() < tol<S>(1e-8, 0.05));
      const Eigen::Matrix<S, 3, Eigen::Dynamic> scaled = (S(2.5) * (truth.R * src)).colwise() + truth.t;
      const auto u = heatpose::umeyama(src, scaled);  // qualified: ADL also finds Eigen::umeyama
      REQUIRE(u);
      CHECK(u->scale == Approx(2.5).epsilon(tol<S>(1e-10, 1e-4)));
      CHECK((u->pose.R - truth.R).norm() < tol<S>(1e-10, 1e-4));
    }
  }
}

TEST_CASE("kabsch: weighted fit equals the fit on duplicated points; reflections excluded", "[rigid]") {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0.0, 2.0);
  const Eigen::Matrix3Xd src = heatpose_test::random_points<double>(rng, 6);
  const PoseD truth = heatpose_test::random_pose<double>(rng);
  Eigen::Matrix3Xd dst = truth.apply(src);
  for (Eigen::Index i = 0; i < dst.size(); ++i) dst.data()[i] += noise(rng);
  Eigen::VectorXd w(6);
  w << 1, 2, 3, 1, 1, 2;
  Eigen::Matrix3Xd s_dup(3, 10), d_dup(3, 10);
  int c = 0;
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < static_cast<int>(w(i)); ++k, ++c) {
      s_dup.col(c) = src.col(i);
      d_dup.col(c) = dst.col(i);
    }
  const auto a = kabsch(src, dst, w);
  const auto b = kabsch(s_dup, d_dup);
  REQUIRE(a);
  REQUIRE(b);
  CHECK((a->R - b->R).norm() < 1e-10);
  CHECK((a->t - b->t).norm() < 1e-8);
  CHECK(a->R.determinant() == Approx(1.0));
  // A mirrored target still gives a rotation (det +1), not a reflection.
  Eigen::Matrix3Xd mirrored = src;
  mirrored.row(0) *= -1;
  const auto m = kabsch(src, mirrored);
  REQUIRE(m);
  CHECK(m->R.determinant() == Approx(1.0));
}

TEST_CASE("kabsch: degenerate and invalid input", "[rigid][errors]") {
  Eigen::Matrix3Xd line(3, 5);
  for (int i = 0; i < 5; ++i) line.col(i) = Eigen::Vector3d(i, i, i);
  auto r = kabsch(line, line);
  REQUIRE_FALSE(r);
  CHECK(r.error().code == ErrorCode::Degenerate);
  CHECK(r.error().message.find("collinear") != std::string::npos);
  const Eigen::Matrix3Xd same = Eigen::Matrix3Xd::Ones(3, 4);
  CHECK_FALSE(kabsch(same, same));
  CHECK_FALSE(kabsch(line.leftCols(2), line.leftCols(2)));
  Eigen::Matrix3Xd nan = Eigen::Matrix3Xd::Random(3, 5);
  nan(2, 3) = std::numeric_limits<double>::quiet_NaN();
  r = kabsch(nan, nan);
  REQUIRE_FALSE(r);
  CHECK(r.error().code == ErrorCode::InvalidArgument);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(5);
  const Eigen::Matrix3Xd ok = Eigen::Matrix3Xd::Random(3, 5);
  CHECK_FALSE(kabsch(ok, ok, zero));
}

TEST_CASE("solve_rigid_ransac: 3D-3D with outliers, determinism, failure", "[rigid][ransac]") {
  std::mt19937_64 rng(6);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> u(-300, 300);
  for (double ratio : {0.3, 0.5, 0.7}) {
    const int n = 50;
    const Eigen::Matrix3Xd src = heatpose_test::random_points<double>(rng, n);
    const PoseD truth = heatpose_test::random_pose<double>(rng);
    Eigen::Matrix3Xd dst = truth.apply(src);
    const int outliers = static_cast<int>(ratio * n);
    for (int i = 0; i < n; ++i) {
      if (i < outliers)
        dst.col(i) += Eigen::Vector3d(u(rng), u(rng), u(rng)) + Eigen::Vector3d(50, 0, 0);
      else
        dst.col(i) += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    }
    const auto r = solve_rigid_ransac(src, dst);
    INFO("ratio " << ratio);
    REQUIRE(r);
    CHECK(heatpose_test::rotation_error_deg<double>(r.pose.R, truth.R) < 1.0);
    CHECK((r.pose.t - truth.t).norm() < 5.0);
    for (int i = 0; i < outliers; ++i) CHECK_FALSE(r.inliers(i));
    CHECK(r.num_inliers >= n - outliers - 2);
    const auto again = solve_rigid_ransac(src, dst);
    CHECK(again.pose.R == r.pose.R);
  }
  Eigen::Matrix3Xd a = heatpose_test::random_points<double>(rng, 10);
  Eigen::Matrix3Xd b = heatpose_test::random_points<double>(rng, 10) * 5.0;
  RigidRansacOptions<double> opt;
  opt.threshold = 1.0;
  opt.ransac.min_inliers = 6;
  const auto fail = solve_rigid_ransac(a, b, opt);
  CHECK_FALSE(fail);
  CHECK(fail.error().code == ErrorCode::NoConsensus);
  // The message counts the inliers of the best transform against all points and the limit.
  const std::string expected_tail = " inliers of 10 at 1.000000 (model units), fewer than the 6 required";
  CHECK(fail.error().message.rfind("solve_rigid_ransac: best transform has ", 0) == 0);
  CHECK(fail.error().message.find(expected_tail) != std::string::npos);
  CHECK(fail.num_inliers < 6);
  CHECK(fail.inliers.count() == fail.num_inliers);
  CHECK_FALSE(solve_rigid_ransac(a.leftCols(3), b.leftCols(3)));
  // Options out of range are InvalidArgument naming the option, in every build.
  RigidRansacOptions<double> bad;
  bad.threshold = 0;
  auto r = solve_rigid_ransac(a, b, bad);
  REQUIRE_FALSE(r);
  CHECK(r.error().code == ErrorCode::InvalidArgument);
  CHECK(r.error().message.find("threshold") != std::string::npos);
  bad = RigidRansacOptions<double>{};
  bad.ransac.confidence = 2;
  r = solve_rigid_ransac(a, b, bad);
  REQUIRE_FALSE(r);
  CHECK(r.error().message.find("ransac.confidence") != std::string::npos);
  // src and dst of different sizes: an error, not an assertion.
  r = solve_rigid_ransac(a, b.leftCols(9));
  REQUIRE_FALSE(r);
  CHECK(r.error().message.find("3xN") != std::string::npos);
}
