// Tests for include/heatpose/metrics: every metric against a brute-force or closed-form
// oracle (tests/support/metrics_support.hpp), in float and double, plus the bad inputs.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "heatpose/metrics/accuracy_table.hpp"
#include "heatpose/metrics/add.hpp"
#include "heatpose/metrics/adds.hpp"
#include "heatpose/metrics/bop.hpp"
#include "heatpose/metrics/bop_results.hpp"
#include "heatpose/metrics/errors.hpp"
#include "heatpose/metrics/object_model.hpp"
#include "heatpose/metrics/recall.hpp"
#include "heatpose/sampling/surface.hpp"
#include "heatpose/synth/shapes.hpp"
#include "support/metrics_support.hpp"
#include "support/test_support.hpp"

using heatpose::Pose;
using heatpose_test::tol;
using metrics_test::Points;

namespace {

template <typename Scalar>
Pose<Scalar> perturbed(const Pose<Scalar>& p, std::mt19937& rng, double angle_rad, double shift) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  const Eigen::Vector3d dt = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * shift;
  const Eigen::Matrix3d dR = Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix();
  return Pose<Scalar>((dR * p.R.template cast<double>()).template cast<Scalar>(),
                      (p.t.template cast<double>() + dt).template cast<Scalar>());
}

template <typename Scalar>
Eigen::Matrix<Scalar, 3, 3> rot_z(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix().cast<Scalar>();
}

}  // namespace

// ---------------------------------------------------------------------------------------
// ADD and ADD-S

TEMPLATE_TEST_CASE("add_error matches the literal per-point loop", "[metrics][add]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(11);
  const Points<Scalar> p = heatpose_test::random_points<Scalar>(rng, 500);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
    const Pose<Scalar> est = perturbed(gt, rng, 0.2 * trial / 20.0, 3.0 * trial);
    const auto e = heatpose::add_error(p, est, gt);
    REQUIRE(e);
    const double oracle = metrics_test::brute_add(p, est, gt);
    CHECK(static_cast<double>(*e) == Approx(oracle).epsilon(tol<Scalar>(1e-12, 2e-4)).margin(tol<Scalar>(1e-9, 5e-3)));
  }
}

TEMPLATE_TEST_CASE("ADD of a pure translation error is |dt| for any point set", "[metrics][add]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(12);
  const Points<Scalar> p = heatpose_test::random_points<Scalar>(rng, 300);
  const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
  Pose<Scalar> est = gt;
  est.t += Eigen::Matrix<Scalar, 3, 1>(Scalar(3), Scalar(-4), Scalar(12));  // |dt| = 13
  CHECK(static_cast<double>(*heatpose::add_error(p, est, gt)) == Approx(13.0).epsilon(tol<Scalar>(1e-12, 1e-5)));
  // The same for a 4-point "keypoint" subset: translation errors do not depend on the points.
  CHECK(static_cast<double>(*heatpose::add_error(p.leftCols(4), est, gt)) ==
        Approx(13.0).epsilon(tol<Scalar>(1e-12, 1e-5)));
}

TEMPLATE_TEST_CASE("adds_error matches the O(N^2) nearest-neighbour loop", "[metrics][adds]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(13);
  const Points<Scalar> p = heatpose_test::random_points<Scalar>(rng, 400);
  auto model = heatpose::ObjectModel<Scalar>::create(p);
  REQUIRE(model);
  for (int trial = 0; trial < 12; ++trial) {
    const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
    const Pose<Scalar> est = perturbed(gt, rng, 0.5 * trial / 12.0, 2.0 * trial);
    const double oracle = metrics_test::brute_adds(p, est, gt);
    const auto free_fn = heatpose::adds_error(p, est, gt);
    const auto reused = model->adds(est, gt);
    REQUIRE(free_fn);
    REQUIRE(reused);
    CHECK(static_cast<double>(*free_fn) ==
          Approx(oracle).epsilon(tol<Scalar>(1e-10, 1e-4)).margin(tol<Scalar>(1e-9, 2e-3)));
    CHECK(static_cast<double>(*reused) ==
          Approx(oracle).epsilon(tol<Scalar>(1e-10, 1e-4)).margin(tol<Scalar>(1e-9, 2e-3)));
    CHECK(*reused <= *model->add(est, gt) + Scalar(tol<Scalar>(1e-9, 1e-3)));  // ADD-S <= ADD always
  }
}

TEMPLATE_TEST_CASE("ADD-S: surfaces, far-off estimates and the kd-tree fallback agree with brute force",
                   "[metrics][adds]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(15);
  const auto object = heatpose::synth::demo_object<Scalar>();
  const auto surface = heatpose::sample_surface(object, 1500, {4});
  REQUIRE(surface);
  const Points<Scalar>& p = surface->points;
  auto model = heatpose::ObjectModel<Scalar>::create(p);
  REQUIRE(model);
  const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
  // From a fine pose to one far from the object (every query then needs the kd-tree), and
  // one whose queries start near the surface and drift away (the block widens, then falls back).
  for (const double shift : {0.0, 1.0, 8.0, 40.0, 300.0, 5000.0}) {
    for (const double angle : {0.0, 0.05, 0.6}) {
      const Pose<Scalar> est = perturbed(gt, rng, angle, shift);
      const double oracle = metrics_test::brute_adds(p, est, gt);
      const auto free_fn = heatpose::adds_error(p, est, gt);
      const auto reused = model->adds(est, gt);
      REQUIRE(free_fn);
      REQUIRE(reused);
      const double tol = heatpose_test::tol<Scalar>(1e-10, 2e-5) * std::max(1.0, oracle);
      CHECK(static_cast<double>(*free_fn) == Approx(oracle).margin(tol));
      CHECK(static_cast<double>(*reused) == Approx(oracle).margin(tol));
    }
  }
  // A copied model keeps scoring the same.
  const heatpose::ObjectModel<Scalar> copy = *model;
  const Pose<Scalar> est = perturbed(gt, rng, 0.1, 3.0);
  CHECK(*copy.adds(est, gt) == *model->adds(est, gt));
}

TEMPLATE_TEST_CASE("a 180-degree symmetric object: ADD-S near 0, ADD large", "[metrics][adds][add]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(14);
  const Points<Scalar> p = metrics_test::half_turn_symmetric_points<Scalar>(rng, 200);
  const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
  // The estimate turned by 180 degrees about the object's own z axis: the same surface.
  const Pose<Scalar> est(gt.R * rot_z<Scalar>(3.14159265358979323846), gt.t);
  const auto adds = heatpose::adds_error(p, est, gt);
  const auto add = heatpose::add_error(p, est, gt);
  REQUIRE(adds);
  REQUIRE(add);
  CHECK(static_cast<double>(*adds) < tol<Scalar>(1e-9, 1e-3));
  // Each point moves to its mirror: ADD = mean 2 * (distance to the z axis).
  double lever = 0;
  for (Eigen::Index i = 0; i < p.cols(); ++i) lever += 2.0 * p.col(i).template head<2>().template cast<double>().norm();
  CHECK(static_cast<double>(*add) == Approx(lever / static_cast<double>(p.cols())).epsilon(tol<Scalar>(1e-10, 1e-4)));
  CHECK(*add > Scalar(30));
  // ObjectModel picks ADD-S for a symmetric object.
  heatpose::ObjectModelOptions<Scalar> options;
  options.symmetric = true;
  auto model = heatpose::ObjectModel<Scalar>::create(p, options);
  REQUIRE(model);
  CHECK(static_cast<double>(*model->add_or_adds(est, gt)) < tol<Scalar>(1e-9, 1e-3));
}

TEMPLATE_TEST_CASE("identical poses give zero for every metric", "[metrics]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(15);
  const Points<Scalar> p = heatpose_test::random_points<Scalar>(rng, 200);
  const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
  const auto cam = heatpose::linemod_camera<Scalar>();
  CHECK(*heatpose::add_error(p, gt, gt) == Scalar(0));
  CHECK(*heatpose::adds_error(p, gt, gt) == Approx(0).margin(tol<Scalar>(1e-12, 1e-4)));
  CHECK(*heatpose::mssd_error(p, gt, gt) == Scalar(0));
  CHECK(*heatpose::mspd_error(p, gt, gt, cam) == Scalar(0));
  CHECK(*heatpose::projection_error_2d(p, gt, gt, cam) == Scalar(0));
  CHECK(heatpose::rotation_error_deg(gt, gt) == Approx(0).margin(tol<Scalar>(1e-12, 1e-3)));
  CHECK(heatpose::translation_error(gt, gt) == Scalar(0));
  CHECK(heatpose::cm_degree_correct(gt, gt));
}

TEMPLATE_TEST_CASE("metrics reject empty, misshapen and non-finite input", "[metrics][errors]", float, double) {
  using Scalar = TestType;
  using MatX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  std::mt19937 rng(16);
  const Points<Scalar> p = heatpose_test::random_points<Scalar>(rng, 20);
  const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
  const auto cam = heatpose::linemod_camera<Scalar>();
  const Points<Scalar> empty(3, 0);
  const MatX two_rows = MatX::Zero(2, 5);
  Points<Scalar> with_nan = p;
  with_nan(1, 7) = std::numeric_limits<Scalar>::quiet_NaN();
  Pose<Scalar> bad = gt;
  bad.t.x() = std::numeric_limits<Scalar>::infinity();

  auto expect_invalid = [](const auto& result, const std::string& needle) {
    REQUIRE_FALSE(result);
    CHECK(result.error().code == heatpose::ErrorCode::InvalidArgument);
    CHECK_THAT(result.error().message, Catch::Contains(needle));
  };
  expect_invalid(heatpose::add_error(empty, gt, gt), "no points");
  expect_invalid(heatpose::adds_error(empty, gt, gt), "no points");
  expect_invalid(heatpose::add_error(two_rows, gt, gt), "3xN");
  expect_invalid(heatpose::adds_error(two_rows, gt, gt), "3xN");
  expect_invalid(heatpose::add_error(with_nan, gt, gt), "point 7");
  expect_invalid(heatpose::adds_error(with_nan, gt, gt), "point 7");
  expect_invalid(heatpose::add_error(p, bad, gt), "estimated pose");
  expect_invalid(heatpose::adds_error(p, gt, bad), "true pose");
  expect_invalid(heatpose::mssd_error(empty, gt, gt), "no points");
  expect_invalid(heatpose::mspd_error(with_nan, gt, gt, cam), "point 7");
  expect_invalid(heatpose::projection_error_2d(two_rows, gt, gt, cam), "3xN");
  expect_invalid(heatpose::mspd_error(p, gt, gt, heatpose::PinholeCamera<Scalar>{0, 1, 0, 0}), "focal");
  expect_invalid(heatpose::ObjectModel<Scalar>::create(empty), "no points");
  expect_invalid(heatpose::ObjectModel<Scalar>::create(with_nan), "point 7");
  const auto same = heatpose::ObjectModel<Scalar>::create(Points<Scalar>::Ones(3, 10));
  REQUIRE_FALSE(same);
  CHECK(same.error().code == heatpose::ErrorCode::Degenerate);
  auto model = heatpose::ObjectModel<Scalar>::create(p);
  REQUIRE(model);
  expect_invalid(model->add(bad, gt), "estimated pose");
  expect_invalid(model->adds(gt, bad), "true pose");
  CHECK_FALSE(heatpose::cm_degree_correct(bad, gt));
}

// ---------------------------------------------------------------------------------------
// ObjectModel

TEMPLATE_TEST_CASE("ObjectModel: exact diameter, and copies/moves keep a valid tree", "[metrics][model]", float,
                   double) {
  using Scalar = TestType;
  std::mt19937 rng(17);
  const Points<Scalar> p = heatpose_test::random_points<Scalar>(rng, 150);
  double diameter = 0;
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    for (Eigen::Index j = 0; j < p.cols(); ++j)
      diameter = std::max(diameter, (p.col(i) - p.col(j)).template cast<double>().norm());
  auto created = heatpose::ObjectModel<Scalar>::create(p);
  REQUIRE(created);
  CHECK(static_cast<double>(created->diameter()) == Approx(diameter).epsilon(tol<Scalar>(1e-12, 1e-5)));
  CHECK(static_cast<double>(created->threshold()) == Approx(0.1 * diameter).epsilon(tol<Scalar>(1e-12, 1e-5)));

  const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
  const Pose<Scalar> est = perturbed(gt, rng, 0.3, 5.0);
  const Scalar reference = *created->adds(est, gt);

  heatpose::ObjectModel<Scalar> moved = std::move(*created);
  CHECK(*moved.adds(est, gt) == reference);
  heatpose::ObjectModel<Scalar> copy = moved;
  CHECK(&copy.points() != &moved.points());
  CHECK(&copy.tree().points() == &copy.points());  // the copy's tree indexes the copy
  CHECK(*copy.adds(est, gt) == reference);
  {
    heatpose::ObjectModel<Scalar> scratch = copy;
    moved = scratch;  // copy-assign, then let the source die
  }
  CHECK(*moved.adds(est, gt) == reference);
  std::vector<heatpose::ObjectModel<Scalar>> models;
  for (int k = 0; k < 5; ++k) models.push_back(copy);  // reallocation moves them
  for (const auto& m : models) CHECK(*m.adds(est, gt) == reference);

  heatpose::ObjectModelOptions<Scalar> given;
  given.diameter = Scalar(123.5);
  CHECK(heatpose::ObjectModel<Scalar>::create(p, given)->diameter() == Scalar(123.5));
}

TEMPLATE_TEST_CASE("ADD over keypoints vs over vertices", "[metrics][add][keypoints]", float, double) {
  using Scalar = TestType;
  // Interior points of a cube and its 8 corners ("keypoints" at the extremities, as FPS
  // picks them). Rotating about the centre moves every point by 2 sin(a/2) r_perp, and
  // the corners have the largest r_perp, so ADD over them must be larger.
  std::mt19937 rng(18);
  const Points<Scalar> vertices = heatpose_test::random_points<Scalar>(rng, 400, 40.0);
  Points<Scalar> corners(3, 8);
  for (int k = 0; k < 8; ++k)
    corners.col(k) = Eigen::Vector3d((k & 1) ? 40 : -40, (k & 2) ? 40 : -40, (k & 4) ? 40 : -40).cast<Scalar>();
  const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
  for (int trial = 0; trial < 5; ++trial) {
    const Pose<Scalar> est(perturbed(gt, rng, 0.1, 0.0).R, gt.t);
    CHECK(*heatpose::add_error(corners, est, gt) > *heatpose::add_error(vertices, est, gt));
  }
}

// ---------------------------------------------------------------------------------------
// Rotation / translation / 5cm5deg / projection

TEMPLATE_TEST_CASE("rotation_error_deg is the relative angle, exact near 0 and 180", "[metrics][errors]", float,
                   double) {
  using Scalar = TestType;
  std::mt19937 rng(19);
  for (double angle_deg : {0.001, 0.01, 0.5, 5.0, 45.0, 90.0, 135.0, 179.0, 179.99}) {
    const Eigen::Matrix<Scalar, 3, 3> Rg = heatpose_test::random_rotation<Scalar>(rng);
    std::normal_distribution<double> n(0.0, 1.0);
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const Eigen::Matrix<Scalar, 3, 3> Re =
        (Eigen::AngleAxisd(angle_deg * 3.14159265358979323846 / 180.0, axis).toRotationMatrix() *
         Rg.template cast<double>())
            .template cast<Scalar>();
    // Float: rotation entries carry ~6e-8 rounding, i.e. ~1e-5 degrees of angle noise.
    CHECK(static_cast<double>(heatpose::rotation_error_deg<Scalar>(Re, Rg)) ==
          Approx(angle_deg).margin(tol<Scalar>(1e-9, 2e-4)));
    CHECK(static_cast<double>(heatpose::rotation_error_deg<Scalar>(Rg, Re)) ==
          Approx(angle_deg).margin(tol<Scalar>(1e-9, 2e-4)));
  }
}

TEMPLATE_TEST_CASE("translation error and the 5cm5deg criterion", "[metrics][errors]", float, double) {
  using Scalar = TestType;
  const Pose<Scalar> gt(Eigen::Matrix<Scalar, 3, 3>::Identity(), Eigen::Matrix<Scalar, 3, 1>(10, 20, 700));
  Pose<Scalar> est = gt;
  est.t += Eigen::Matrix<Scalar, 3, 1>(Scalar(30), Scalar(0), Scalar(-40));
  CHECK(heatpose::translation_error(est, gt) == Approx(50.0));
  CHECK_FALSE(heatpose::cm_degree_correct(est, gt));  // exactly 5 cm: not < 5 cm
  est.t = gt.t + Eigen::Matrix<Scalar, 3, 1>(Scalar(30), Scalar(0), Scalar(-39));
  CHECK(heatpose::cm_degree_correct(est, gt));
  est.R = rot_z<Scalar>(4.9 * 3.14159265358979323846 / 180.0);
  CHECK(heatpose::cm_degree_correct(est, gt));
  est.R = rot_z<Scalar>(5.1 * 3.14159265358979323846 / 180.0);
  CHECK_FALSE(heatpose::cm_degree_correct(est, gt));
  heatpose::CmDegreeOptions<Scalar> metres;  // 2 cm, 2 deg in metres
  metres.max_translation = Scalar(0.02);
  metres.max_rotation_deg = Scalar(2);
  const Pose<Scalar> gt_m(Eigen::Matrix<Scalar, 3, 3>::Identity(), Eigen::Matrix<Scalar, 3, 1>(0, 0, Scalar(0.7)));
  Pose<Scalar> est_m = gt_m;
  est_m.t.x() += Scalar(0.019);
  CHECK(heatpose::cm_degree_correct(est_m, gt_m, metres));
}

TEMPLATE_TEST_CASE("projection_error_2d matches projecting each point", "[metrics][proj]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(20);
  const Points<Scalar> p = heatpose_test::random_points<Scalar>(rng, 300);
  const auto cam = heatpose::linemod_camera<double>();
  for (int trial = 0; trial < 10; ++trial) {
    const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
    const Pose<Scalar> est = perturbed(gt, rng, 0.05, 4.0);
    double sum = 0;
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
      const Eigen::Vector3d x = p.col(i).template cast<double>();
      sum += (metrics_test::project_d(est.R.template cast<double>() * x + est.t.template cast<double>(), cam) -
              metrics_test::project_d(gt.R.template cast<double>() * x + gt.t.template cast<double>(), cam))
                 .norm();
    }
    const auto e = heatpose::projection_error_2d(p, est, gt, cam.cast<Scalar>());
    REQUIRE(e);
    CHECK(static_cast<double>(*e) ==
          Approx(sum / 300.0).epsilon(tol<Scalar>(1e-10, 1e-3)).margin(tol<Scalar>(1e-9, 1e-3)));
  }
  // An estimate behind the camera is maximally wrong; a truth behind it is bad input.
  const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
  Pose<Scalar> behind = gt;
  behind.t.z() = -gt.t.z();
  const auto inf = heatpose::projection_error_2d(p, behind, gt, cam.cast<Scalar>());
  REQUIRE(inf);
  CHECK(std::isinf(*inf));
  const auto err = heatpose::projection_error_2d(p, gt, behind, cam.cast<Scalar>());
  REQUIRE_FALSE(err);
  CHECK_THAT(err.error().message, Catch::Contains("behind the camera"));
}

// ---------------------------------------------------------------------------------------
// BOP: symmetries, MSSD, MSPD, COU

TEST_CASE("symmetry_transformations follows bop_toolkit's discretisation", "[metrics][bop]") {
  using heatpose::ContinuousSymmetry;
  const auto only_identity = heatpose::symmetry_transformations<double>({});
  REQUIRE(only_identity);
  REQUIRE(only_identity->size() == 1);
  CHECK(only_identity->front().R.isIdentity(0));

  const Pose<double> flip(Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                          Eigen::Vector3d(0, 0, 4));
  const auto discrete = heatpose::symmetry_transformations<double>({flip});
  REQUIRE(discrete);
  CHECK(discrete->size() == 2);

  ContinuousSymmetry<double> axis_z;
  axis_z.axis = Eigen::Vector3d(0, 0, 2);  // not unit: normalised as bop_toolkit does
  axis_z.offset = Eigen::Vector3d(5, -3, 0);
  const auto both = heatpose::symmetry_transformations<double>({flip}, {axis_z});
  REQUIRE(both);
  const int steps = static_cast<int>(std::ceil(3.14159265358979323846 / 0.01));  // 315
  REQUIRE(both->size() == static_cast<std::size_t>(2 * steps));
  // Continuous part k: rotation by 2 pi k / steps about the line through the offset: it
  // fixes every point of that line, and c o d = (R_c R_d, R_c t_d + t_c), d outer.
  for (int k = 0; k < steps; ++k) {
    const Pose<double>& c = (*both)[static_cast<std::size_t>(k)];
    CHECK(heatpose::rotation_error_deg<double>(c.R, Eigen::Matrix3d::Identity()) ==
          Approx(std::min(360.0 * k / steps, 360.0 - 360.0 * k / steps)).margin(1e-9));
    const Eigen::Vector3d on_axis(5, -3, 17);
    CHECK((c * on_axis - on_axis).norm() < 1e-12);
    const Pose<double>& cd = (*both)[static_cast<std::size_t>(steps + k)];
    CHECK((cd.R - c.R * flip.R).norm() < 1e-12);
    CHECK((cd.t - (c.R * flip.t + c.t)).norm() < 1e-12);
  }
  CHECK(heatpose::symmetry_transformations<double>({flip}, {axis_z}, 0.5)->size() == 2 * 7);  // ceil(pi/0.5)

  ContinuousSymmetry<double> zero_axis;
  zero_axis.axis = Eigen::Vector3d::Zero();
  CHECK_FALSE(heatpose::symmetry_transformations<double>({}, {zero_axis}));
  CHECK_FALSE(heatpose::symmetry_transformations<double>({}, {axis_z}, 0.0));
  CHECK_FALSE(heatpose::symmetry_transformations<double>({}, {axis_z}, 1e-9));
  Pose<double> shear = flip;
  shear.R(0, 1) = 0.5;
  const auto not_rigid = heatpose::symmetry_transformations<double>({shear});
  REQUIRE_FALSE(not_rigid);
  CHECK_THAT(not_rigid.error().message, Catch::Contains("discrete symmetry 0"));
}

TEMPLATE_TEST_CASE("MSSD and MSPD match the brute-force min-max over symmetries", "[metrics][bop]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(21);
  const Points<Scalar> p = metrics_test::half_turn_symmetric_points<Scalar>(rng, 100);
  const auto cam = heatpose::linemod_camera<double>();
  std::vector<Pose<Scalar>> syms;
  for (int k = 0; k < 24; ++k)  // many candidate symmetries so the pruning is exercised
    syms.emplace_back(rot_z<Scalar>(2 * 3.14159265358979323846 * k / 24.0), Eigen::Matrix<Scalar, 3, 1>::Zero());
  for (int trial = 0; trial < 8; ++trial) {
    const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
    const Pose<Scalar> est = perturbed(gt, rng, 0.4 * trial / 8.0, 1.5 * trial);
    const double mssd = metrics_test::brute_mssd(p, est, gt, syms);
    const double mspd = metrics_test::brute_mspd(p, est, gt, cam, syms);
    CHECK(static_cast<double>(*heatpose::mssd_error(p, est, gt, syms)) ==
          Approx(mssd).epsilon(tol<Scalar>(1e-10, 1e-4)).margin(tol<Scalar>(1e-9, 2e-3)));
    CHECK(static_cast<double>(*heatpose::mspd_error(p, est, gt, cam.cast<Scalar>(), syms)) ==
          Approx(mspd).epsilon(tol<Scalar>(1e-10, 1e-3)).margin(tol<Scalar>(1e-9, 2e-3)));
    // No symmetries = identity only = the maximum point distance.
    CHECK(static_cast<double>(*heatpose::mssd_error(p, est, gt)) ==
          Approx(metrics_test::brute_mssd(p, est, gt, {Pose<Scalar>()}))
              .epsilon(tol<Scalar>(1e-10, 1e-4))
              .margin(tol<Scalar>(1e-9, 2e-3)));
    heatpose::ObjectModelOptions<Scalar> options;
    options.symmetries = syms;
    auto model = heatpose::ObjectModel<Scalar>::create(p, options);
    REQUIRE(model);
    CHECK(static_cast<double>(*model->mssd(est, gt)) ==
          Approx(mssd).epsilon(tol<Scalar>(1e-10, 1e-4)).margin(tol<Scalar>(1e-9, 2e-3)));
    CHECK(static_cast<double>(*model->mspd(est, gt, cam.cast<Scalar>())) ==
          Approx(mspd).epsilon(tol<Scalar>(1e-10, 1e-3)).margin(tol<Scalar>(1e-9, 2e-3)));
  }
  // A 180-degree turn of the symmetric object: MSSD is 0 with the half-turn symmetry.
  const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
  const Pose<Scalar> turned(gt.R * rot_z<Scalar>(3.14159265358979323846), gt.t);
  CHECK(static_cast<double>(*heatpose::mssd_error(p, turned, gt, syms)) < tol<Scalar>(1e-9, 1e-3));
  CHECK(static_cast<double>(*heatpose::mssd_error(p, turned, gt)) > 50.0);
}

TEMPLATE_TEST_CASE("MSSD with a discretised continuous symmetry is within the BOP step", "[metrics][bop]", float,
                   double) {
  using Scalar = TestType;
  // A ring of radius 40 about the z axis: any turn about z maps it onto itself up to the
  // ring's own sampling; the discretisation leaves at most 2 r sin(pi / n) of MSSD.
  Points<Scalar> ring(3, 720);
  for (int k = 0; k < 720; ++k) {
    const double a = 2 * 3.14159265358979323846 * k / 720.0;
    ring.col(k) = Eigen::Vector3d(40 * std::cos(a), 40 * std::sin(a), (k % 2) ? 10 : -10).cast<Scalar>();
  }
  heatpose::ContinuousSymmetry<Scalar> about_z;
  const auto syms = heatpose::symmetry_transformations<Scalar>({}, {about_z});
  REQUIRE(syms);
  const double n = std::ceil(3.14159265358979323846 / 0.01);
  const double bound = 2 * 40 * std::sin(3.14159265358979323846 / n) + 1e-3;
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> angle(0, 6.283185307179586);
  for (int trial = 0; trial < 6; ++trial) {
    const Pose<Scalar> gt = heatpose_test::random_pose<Scalar>(rng);
    const Pose<Scalar> est(gt.R * rot_z<Scalar>(angle(rng)), gt.t);
    CHECK(static_cast<double>(*heatpose::mssd_error(ring, est, gt, *syms)) <= bound);
  }
}

TEST_CASE("cou_mask and cou_box are 1 - IoU", "[metrics][bop]") {
  // Integer masks (non-zero = inside), as BOP stores them; bool arrays work the same.
  Eigen::ArrayXXi a = Eigen::ArrayXXi::Zero(4, 5);
  Eigen::ArrayXXi b = a;
  CHECK(*heatpose::cou_mask(a, b) == 1.0);  // both empty
  a.block(0, 0, 2, 2).setConstant(1);       // 4 px
  b.block(1, 1, 2, 2).setConstant(7);       // 4 px, overlap 1
  CHECK(*heatpose::cou_mask(a, b) == Approx(1.0 - 1.0 / 7.0));
  CHECK(*heatpose::cou_mask(a, a) == 0.0);
  const Eigen::ArrayXXi wrong = Eigen::ArrayXXi::Zero(3, 5);
  CHECK_FALSE(heatpose::cou_mask(a, wrong));
  using B = heatpose::Box<double>;
  CHECK(heatpose::cou_box(B{0, 0, 2, 2}, B{1, 1, 2, 2}) == Approx(1.0 - 1.0 / 7.0));
  CHECK(heatpose::cou_box(B{0, 0, 2, 2}, B{2, 0, 2, 2}) == 1.0);  // touching only
  CHECK(heatpose::cou_box(B{0, 0, 2, 2}, B{0, 0, 2, 2}) == 0.0);
  CHECK(heatpose::cou_box(B{0, 0, 2, 2}, B{0, 0, std::nan(""), 2}) == 1.0);
}

// ---------------------------------------------------------------------------------------
// Recall, VOCap AUC, tables

TEMPLATE_TEST_CASE("accuracy and recall_curve count errors strictly below each threshold", "[metrics][recall]", float,
                   double) {
  using Scalar = TestType;
  std::mt19937 rng(23);
  std::exponential_distribution<double> ex(0.1);
  std::vector<Scalar> errors;
  for (int i = 0; i < 500; ++i) errors.push_back(static_cast<Scalar>(std::floor(ex(rng))));  // many ties
  errors.push_back(std::numeric_limits<Scalar>::infinity());
  errors.push_back(std::numeric_limits<Scalar>::quiet_NaN());
  const std::vector<Scalar> thresholds{Scalar(7), Scalar(0), Scalar(3), Scalar(100), Scalar(1e30)};
  const auto curve = heatpose::recall_curve(errors, thresholds);
  REQUIRE(curve);
  REQUIRE(curve->size() == thresholds.size());
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    std::size_t below = 0;
    for (Scalar e : errors) below += (e < thresholds[k]) ? 1u : 0u;
    const double expected = static_cast<double>(below) / static_cast<double>(errors.size());
    CHECK((*curve)[k].threshold == thresholds[k]);
    CHECK((*curve)[k].recall == Approx(expected).epsilon(1e-15));
    CHECK(*heatpose::accuracy(errors, thresholds[k]) == Approx(expected).epsilon(1e-15));
  }
  CHECK((*curve)[1].recall == 0.0);
  CHECK((*curve)[4].recall == Approx(500.0 / 502.0));  // inf and NaN are never correct
  const auto ar = heatpose::average_recall(errors, thresholds);
  REQUIRE(ar);
  double mean = 0;
  for (const auto& pt : *curve) mean += pt.recall / 5.0;
  CHECK(*ar == Approx(mean));
  const auto lin = heatpose::linear_thresholds(Scalar(0), Scalar(10), 11);
  REQUIRE(lin.size() == 11);
  CHECK(lin[3] == Approx(3.0));
  CHECK(lin.back() == Scalar(10));

  CHECK_FALSE(heatpose::accuracy(std::vector<Scalar>{}, Scalar(1)));
  CHECK_FALSE(heatpose::recall_curve(std::vector<Scalar>{}, thresholds));
  CHECK_FALSE(heatpose::recall_curve(std::vector<Scalar>{Scalar(-1)}, thresholds));
  CHECK_FALSE(heatpose::average_recall(errors, std::vector<Scalar>{}));
}

TEMPLATE_TEST_CASE("vocap_auc equals PoseCNN's MATLAB VOCap", "[metrics][auc]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(24);
  std::exponential_distribution<double> ex(1.0 / 30.0);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<Scalar> errors;
    std::vector<double> as_double;
    for (int i = 0; i < 300 + 100 * trial; ++i) {
      double e = ex(rng);
      if (i % 17 == 0) e = std::round(e);  // ties
      if (i % 41 == 0) e = 0;              // zero errors
      if (i % 53 == 0) e = 100;            // exactly at the limit
      errors.push_back(static_cast<Scalar>(e));
      as_double.push_back(static_cast<double>(static_cast<Scalar>(e)));
    }
    const auto auc = heatpose::vocap_auc(errors, Scalar(100));
    REQUIRE(auc);
    CHECK(*auc == Approx(metrics_test::matlab_vocap(as_double, 100.0)).epsilon(1e-12));
  }
  // Closed forms.
  CHECK(*heatpose::vocap_auc(std::vector<Scalar>{Scalar(0), Scalar(0)}, Scalar(100)) == 1.0);
  CHECK(*heatpose::vocap_auc(std::vector<Scalar>{Scalar(150), Scalar(1e9)}, Scalar(100)) == 0.0);
  CHECK(*heatpose::vocap_auc(std::vector<Scalar>{Scalar(50), std::numeric_limits<Scalar>::infinity()}, Scalar(100)) ==
        Approx(0.5));
  CHECK(*heatpose::vocap_auc(std::vector<Scalar>{Scalar(42)}, Scalar(100)) == Approx(1.0));  // PoseCNN's step quirk
  CHECK_FALSE(heatpose::vocap_auc(std::vector<Scalar>{}, Scalar(100)));
  CHECK_FALSE(heatpose::vocap_auc(std::vector<Scalar>{Scalar(1)}, Scalar(0)));
  CHECK_FALSE(heatpose::vocap_auc(std::vector<Scalar>{Scalar(-1)}, Scalar(100)));
}

TEST_CASE("AccuracyTable: per-object rows and the mean over objects", "[metrics][table]") {
  heatpose::AccuracyTable table;
  for (int i = 0; i < 10; ++i) table.add(1, i < 9 ? 1.0 : 50.0, 10.0);                                      // 90 %
  for (int i = 0; i < 2; ++i) table.add(10, i == 0 ? 2.0 : std::numeric_limits<double>::infinity(), 10.0);  // 50 %
  table.add(10, std::nan(""), 10.0);  // NaN counts as wrong: 1/3
  table.set_name(1, "ape");
  table.set_metric(10, "ADD-S");
  const auto rows = table.rows();
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].object_id == 1);
  CHECK(rows[0].name == "ape");
  CHECK(rows[0].accuracy() == Approx(0.9));
  CHECK(rows[0].mean_error() == Approx((9.0 + 50.0) / 10.0));
  CHECK(rows[1].accuracy() == Approx(1.0 / 3.0));
  CHECK(rows[1].mean_error() == Approx(2.0));
  CHECK(table.mean_accuracy() == Approx((0.9 + 1.0 / 3.0) / 2.0));
  CHECK(table.overall_accuracy() == Approx(10.0 / 13.0));
  const std::string md = table.to_markdown("ADD(-S) < 0.1d");
  CHECK_THAT(md, Catch::Contains("| 1 | ape |  | 10 | 90.00 |"));
  CHECK_THAT(md, Catch::Contains("ADD-S"));
  CHECK_THAT(md, Catch::Contains("**61.67**"));
  CHECK(heatpose::AccuracyTable().mean_accuracy() == 0.0);
}

// ---------------------------------------------------------------------------------------
// BOP results CSV

TEMPLATE_TEST_CASE("BOP results CSV round-trips exactly", "[metrics][csv]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(25);
  std::vector<heatpose::BopEstimate<Scalar>> estimates;
  for (int i = 0; i < 20; ++i) {
    heatpose::BopEstimate<Scalar> e;
    e.scene_id = i / 5;
    e.im_id = i * 3;
    e.obj_id = 1 + i % 4;
    e.score = static_cast<Scalar>(0.05 * i);
    e.pose = heatpose_test::random_pose<Scalar>(rng);
    e.time = i % 2 ? Scalar(-1) : Scalar(0.125);
    estimates.push_back(e);
  }
  const std::string text = heatpose::format_bop_results_csv(estimates);
  const auto parsed = heatpose::parse_bop_results_csv<Scalar>(text, "est.csv");
  REQUIRE(parsed);
  REQUIRE(parsed->size() == estimates.size());
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    CHECK((*parsed)[i].scene_id == estimates[i].scene_id);
    CHECK((*parsed)[i].im_id == estimates[i].im_id);
    CHECK((*parsed)[i].obj_id == estimates[i].obj_id);
    CHECK((*parsed)[i].score == estimates[i].score);
    CHECK((*parsed)[i].pose.R == estimates[i].pose.R);
    CHECK((*parsed)[i].pose.t == estimates[i].pose.t);
    CHECK((*parsed)[i].time == estimates[i].time);
  }
}

TEST_CASE("malformed BOP results CSV names the file and line", "[metrics][csv]") {
  const std::string header = "scene_id,im_id,obj_id,score,R,t,time\n";
  const std::string good = "1,2,3,0.9,1 0 0 0 1 0 0 0 1,10 20 700,0.5\n";
  auto message = [](const std::string& text) {
    const auto r = heatpose::parse_bop_results_csv<double>(text, "res.csv");
    REQUIRE_FALSE(r);
    CHECK(r.error().code == heatpose::ErrorCode::ParseError);
    return r.error().message;
  };
  CHECK_THAT(message(""), Catch::StartsWith("res.csv:1:"));
  CHECK_THAT(message("scene,im\n" + good), Catch::StartsWith("res.csv:1: expected the header"));
  CHECK_THAT(message(header + good + "1,2,3,0.9,1 0 0 0 1 0 0 0 1,10 20 700\n"),
             Catch::StartsWith("res.csv:3: expected 7 comma-separated fields, got 6"));
  CHECK_THAT(message(header + "\n" + good + "1,2,3,0.9,1 0 0 0 1 0 0 0,10 20 700,0.5\n"),
             Catch::StartsWith("res.csv:4: R must be 9"));
  CHECK_THAT(message(header + "1,2,3,0.9,1 0 0 0 1 0 0 0 1,10 nan 700,0.5\n"),
             Catch::StartsWith("res.csv:2: t must be 3"));
  CHECK_THAT(message(header + "x,2,3,0.9,1 0 0 0 1 0 0 0 1,10 20 700,0.5\n"), Catch::StartsWith("res.csv:2: scene_id"));
  CHECK_THAT(message(header + "1,2,3,high,1 0 0 0 1 0 0 0 1,10 20 700,0.5\n"), Catch::StartsWith("res.csv:2: score"));
  CHECK_THAT(message(header + "1,2,3,0.9,1 0 0 0 2 0 0 0 1,10 20 700,0.5\n"),
             Catch::StartsWith("res.csv:2: R is not a rotation"));
  CHECK_THAT(message(header + "1,2,3,0.9,1 0 0 0 1 0 0 0 1,10 20 700,0.5 s\n"), Catch::StartsWith("res.csv:2: time"));
  // CRLF and blank lines are fine.
  const auto crlf = heatpose::parse_bop_results_csv<double>(
      "scene_id,im_id,obj_id,score,R,t,time\r\n\r\n" + std::string("1,2,3,0.9,1 0 0 0 1 0 0 0 1,10 20 700,0.5\r\n"));
  REQUIRE(crlf);
  REQUIRE(crlf->size() == 1);
  CHECK((*crlf)[0].pose.t.z() == 700.0);
  const auto missing = heatpose::read_bop_results_csv<double>("/nonexistent/dir/results.csv");
  REQUIRE_FALSE(missing);
  CHECK(missing.error().code == heatpose::ErrorCode::IoError);
  CHECK_THAT(missing.error().message, Catch::Contains("/nonexistent/dir/results.csv"));
}
