// Hostile input to the PnP solvers and robust PnP: shapes that disagree, too few or
// non-finite points, degenerate geometry, cameras and options out of range, and poses that
// overflow float.
#include <catch2/catch.hpp>

#include <heatpose/refine/refine_pose.hpp>
#include <heatpose/robust/pnp_ransac.hpp>
#include <heatpose/robust/rigid_ransac.hpp>
#include <heatpose/solvers/epnp.hpp>
#include <heatpose/solvers/p3p.hpp>
#include <heatpose/solvers/rigid.hpp>

#include <limits>
#include <random>

#include "hostile/hostile_support.hpp"

using namespace heatpose;
using heatpose_hostile::contains;

namespace {

struct Problem {
  Eigen::Matrix3Xd points;
  Eigen::Matrix2Xd pixels;
  PinholeCameraD camera{600, 600, 320, 240};
  PoseD truth;
};

Problem make_problem(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-50, 50);
  Problem p;
  p.truth = PoseD::from_axis_angle(Eigen::Vector3d(0.3, -0.2, 0.1), Eigen::Vector3d(10, -5, 600));
  p.points.resize(3, n);
  p.pixels.resize(2, n);
  for (int i = 0; i < n; ++i) {
    p.points.col(i) << u(rng), u(rng), u(rng);
    p.pixels.col(i) = p.camera.project(p.truth.R * p.points.col(i) + p.truth.t);
  }
  return p;
}

}  // namespace

TEST_CASE("hostile PnP: shapes, counts, NaN and cameras are errors naming the argument", "[pnp][errors]") {
  const Problem p = make_problem(20, 1);
  REQUIRE(epnp(p.points, p.pixels, p.camera));
  // Dynamic matrices of the wrong shape: checked in release too, before any element is read.
  const Eigen::MatrixXd four_rows = Eigen::MatrixXd::Random(4, 20);
  const Eigen::MatrixXd pixels_dyn = p.pixels;
  CHECK(contains(epnp(four_rows, pixels_dyn, p.camera).error().message, "3xN"));
  const Eigen::MatrixXd three_rows_pixels = Eigen::MatrixXd::Random(3, 20);
  CHECK(contains(epnp(p.points, three_rows_pixels, p.camera).error().message, "2xN"));
  CHECK(contains(epnp(p.points, p.pixels.leftCols(12), p.camera).error().message, "image_points"));
  CHECK(contains(solve_pnp_ransac(p.points, p.pixels.leftCols(12), p.camera).error().message, "image_points"));
  CHECK(contains(refine_pose(p.points.leftCols(5), p.pixels, p.camera, p.truth).error().message, "image_points"));
  CHECK(contains(epnp(p.points.leftCols(3), p.pixels.leftCols(3), p.camera).error().message, "at least 4"));
  Eigen::Matrix3Xd nan_points = p.points;
  nan_points(0, 7) = std::numeric_limits<double>::quiet_NaN();
  CHECK(contains(epnp(nan_points, p.pixels, p.camera).error().message, "object point 7"));
  Eigen::Matrix2Xd inf_pixels = p.pixels;
  inf_pixels(1, 4) = std::numeric_limits<double>::infinity();
  CHECK(contains(solve_pnp_ransac(p.points, inf_pixels, p.camera).error().message, "image point 4"));
  for (const PinholeCameraD camera : {PinholeCameraD{0, 600, 320, 240}, PinholeCameraD{600, -1, 320, 240},
                                      PinholeCameraD{600, 600, std::numeric_limits<double>::quiet_NaN(), 240}}) {
    CHECK_FALSE(epnp(p.points, p.pixels, camera));
    CHECK_FALSE(solve_pnp_ransac(p.points, p.pixels, camera));
    CHECK(p3p(p.points.leftCols(3), p.pixels.leftCols(3), camera).count == 0);
  }
  // P3P of the wrong shape gives no solutions (it has no error channel), never a read past the end.
  const Eigen::MatrixXd two_points = p.points.leftCols(2);
  const Eigen::MatrixXd two_pixels = p.pixels.leftCols(2);
  CHECK(p3p(two_points, two_pixels, p.camera).count == 0);
  CHECK(p3p_bearings<double>(two_points, Eigen::MatrixXd::Identity(3, 3)).count == 0);
  // Rigid alignment of disagreeing shapes and weights.
  const Eigen::Matrix3Xd moved = p.points;
  CHECK(contains(kabsch(p.points, moved.leftCols(10)).error().message, "dst"));
  CHECK(kabsch(p.points, moved));
}

TEST_CASE("hostile PnP: degenerate geometry and options out of range", "[pnp][errors]") {
  Problem p = make_problem(20, 2);
  // All points coincide, or lie on one line: Degenerate or NoConsensus, never a pose.
  Problem same = p;
  same.points.colwise() = p.points.col(0);
  for (int i = 0; i < 20; ++i) same.pixels.col(i) = p.pixels.col(0);
  CHECK_FALSE(epnp(same.points, same.pixels, p.camera));
  CHECK_FALSE(solve_pnp_ransac(same.points, same.pixels, p.camera));
  Problem line = p;
  for (int i = 0; i < 20; ++i) {
    line.points.col(i) << 3.0 * i, -2.0 * i, 1.0 * i;
    line.pixels.col(i) = p.camera.project(p.truth.R * line.points.col(i) + p.truth.t);
  }
  CHECK_FALSE(epnp(line.points, line.pixels, p.camera));
  CHECK_FALSE(solve_pnp_ransac(line.points, line.pixels, p.camera));
  // Options: each invalid value is named.
  auto fails = [&](const PnpRansacOptionsD& o, const char* part) {
    const auto r = solve_pnp_ransac(p.points, p.pixels, p.camera, o);
    REQUIRE_FALSE(r);
    CAPTURE(r.error().message);
    CHECK(r.error().code == ErrorCode::InvalidArgument);
    CHECK(contains(r.error().message, part));
  };
  PnpRansacOptionsD o;
  o.threshold_px = std::numeric_limits<double>::quiet_NaN();
  fails(o, "threshold_px");
  o = {};
  o.ransac.confidence = std::numeric_limits<double>::quiet_NaN();
  fails(o, "confidence");
  o = {};
  o.ransac.min_iterations = 50;
  o.ransac.max_iterations = 10;
  fails(o, "iterations");
  o = {};
  o.solver = MinimalSolver::EPnP;
  o.epnp_sample_size = 3;
  fails(o, "epnp_sample_size");
  o = {};
  o.ransac.final_threshold_scale = -1;
  fails(o, "final_threshold_scale");
  // Weights and information matrices that are negative, NaN or not positive definite.
  std::vector<double> weights(20, 1.0);
  weights[3] = -1;
  PointTerms<double> terms;
  terms.weights = weights.data();
  CHECK_FALSE(solve_pnp_ransac(p.points, p.pixels, p.camera, PnpRansacOptionsD{}, terms));
  std::vector<Eigen::Matrix2d> info(20, Eigen::Matrix2d::Identity());
  info[5] << 1, 2, 2, 1;  // indefinite
  PointTerms<double> info_terms;
  info_terms.information = info.data();
  CHECK_FALSE(solve_pnp_ransac(p.points, p.pixels, p.camera, PnpRansacOptionsD{}, info_terms));
  RefineOptionsD refine;
  refine.max_iterations = -1;
  CHECK(contains(refine_pose(p.points, p.pixels, p.camera, p.truth, refine).error().message, "max_iterations"));
  PoseD nan_pose = p.truth;
  nan_pose.t.x() = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(refine_pose(p.points, p.pixels, p.camera, nan_pose));
}

TEST_CASE("hostile PnP: float never returns a pose that overflowed", "[pnp][errors]") {
  // Points 1e36 away in float: the double solution exists, its float cast is infinite.
  Problem p = make_problem(12, 3);
  const Eigen::Matrix3Xf far = (p.points * 1e36).cast<float>();
  const Eigen::Matrix2Xf pixels = p.pixels.cast<float>();
  const PinholeCameraF camera{600, 600, 320, 240};
  const auto e = epnp(far, pixels, camera);
  if (e) CHECK(e->is_finite());
  const auto r = solve_pnp_ransac(far, pixels, camera);
  if (r) CHECK(r.pose.is_finite());
  const auto solutions = p3p(far.leftCols(3), pixels.leftCols(3), camera);
  for (int i = 0; i < solutions.count; ++i) CHECK(solutions[i].is_finite());
}
