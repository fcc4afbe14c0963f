// Hostile input to the metrics: empty and non-finite point sets, poses that are not
// rotations, symmetries that are not, errors and thresholds out of range, malformed
// BOP results files.
#include <catch2/catch.hpp>

#include <heatpose/metrics/add.hpp>
#include <heatpose/metrics/adds.hpp>
#include <heatpose/metrics/bop.hpp>
#include <heatpose/metrics/bop_results.hpp>
#include <heatpose/metrics/errors.hpp>
#include <heatpose/metrics/object_model.hpp>
#include <heatpose/metrics/recall.hpp>

#include <limits>
#include <string>
#include <vector>

#include "hostile/hostile_support.hpp"

using namespace heatpose;
using heatpose_hostile::contains;
using heatpose_hostile::demo;

TEST_CASE("hostile metrics: ADD, ADD-S and projection reject what would give a wrong number", "[metrics][errors]") {
  const auto& d = demo();
  const PoseD truth(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 800));
  PoseD skewed = truth;
  skewed.R(0, 1) = 0.2;  // not a rotation: ADD-S in the estimate's frame would differ from brute force
  const auto adds = adds_error(d.mesh.vertices, skewed, truth);
  REQUIRE_FALSE(adds);
  CHECK(contains(adds.error().message, "not orthogonal"));
  CHECK(adds_error(d.mesh.vertices, truth, truth));  // a rotation is accepted

  const Eigen::Matrix3Xd empty(3, 0);
  CHECK_FALSE(add_error(empty, truth, truth));
  CHECK_FALSE(adds_error(empty, truth, truth));
  Eigen::Matrix3Xd nan_points = d.mesh.vertices;
  nan_points(2, 9) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(add_error(nan_points, truth, truth));
  CHECK_FALSE(adds_error(nan_points, truth, truth));
  PoseD nan_pose = truth;
  nan_pose.R(1, 1) = std::numeric_limits<double>::infinity();
  CHECK_FALSE(add_error(d.mesh.vertices, nan_pose, truth));
  CHECK_FALSE(add_error(d.mesh.vertices, truth, nan_pose));
  const Eigen::MatrixXd four_rows = Eigen::MatrixXd::Random(4, 10);
  CHECK_FALSE(add_error(four_rows, truth, truth));
  // The true pose puts the object behind the camera: the 2D projection error is undefined.
  const PoseD behind(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -800));
  CHECK_FALSE(projection_error_2d(d.mesh.vertices, truth, behind, d.camera));
}

TEST_CASE("hostile metrics: object models, symmetries, recalls and thresholds", "[metrics][errors]") {
  const auto& d = demo();
  CHECK_FALSE(ObjectModel<double>::create(Eigen::Matrix3Xd(3, 0)));
  const Eigen::Matrix3Xd same = Eigen::Matrix3Xd::Ones(3, 10);
  const auto coincident = ObjectModel<double>::create(same);
  REQUIRE_FALSE(coincident);
  CHECK(coincident.error().code == ErrorCode::Degenerate);
  ObjectModelOptions<double> options;
  options.diameter = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(ObjectModel<double>::create(d.mesh.vertices, options));

  std::vector<PoseD> discrete(1);
  discrete[0].R(0, 0) = 2;  // not a rotation
  CHECK(contains(symmetry_transformations<double>(discrete, {}).error().message, "discrete symmetry 0"));
  std::vector<ContinuousSymmetry<double>> continuous(1);
  continuous[0].axis.setZero();
  CHECK_FALSE(symmetry_transformations<double>({}, continuous));

  const std::vector<double> errors = {0.1, 0.2, 0.3};
  CHECK_FALSE(accuracy(std::vector<double>{}, 0.5));
  CHECK_FALSE(accuracy(std::vector<double>{0.1, -0.2}, 0.5));
  CHECK_FALSE(accuracy(errors, std::numeric_limits<double>::quiet_NaN()));
  CHECK_FALSE(average_recall(errors, std::vector<double>{}));
  // A NaN error (a failed estimate) counts as wrong, never as correct.
  const auto nan_curve = recall_curve(std::vector<double>{std::numeric_limits<double>::quiet_NaN(), 0.1}, errors);
  REQUIRE(nan_curve);
  CHECK((*nan_curve)[2].recall == 0.5);
  // An infinite error (a failed estimate) is legal and never correct.
  const auto with_inf = accuracy(std::vector<double>{0.1, std::numeric_limits<double>::infinity()}, 0.5);
  REQUIRE(with_inf);
  CHECK(*with_inf == 0.5);
}

TEST_CASE("hostile metrics: malformed BOP results files are errors naming the line", "[metrics][errors]") {
  const std::string header = "scene_id,im_id,obj_id,score,R,t,time\n";
  const char* bodies[] = {
      "1,2,3,0.9,1 0 0 0 1 0 0 0,0 0 500,0.1\n",      // R with 8 numbers
      "1,2,3,0.9,1 0 0 0 1 0 0 0 1,0 0,0.1\n",        // t with 2 numbers
      "1,2,x,0.9,1 0 0 0 1 0 0 0 1,0 0 500,0.1\n",    // obj_id not a number
      "1,2,3,0.9,1 0 0 0 1 0 0 0 1,0 0 nan,0.1\n",    // NaN translation
      "1,2,3,0.9,1 0 0 0 1 0 0 0 1\n",                // too few fields
      "1,2,3,0.9,1 0 0 0 1 0 0 0 1,0 0 1e999,0.1\n",  // overflow
  };
  for (const char* body : bodies) {
    CAPTURE(body);
    const auto parsed = parse_bop_results_csv<double>(header + body);
    REQUIRE_FALSE(parsed);
    CHECK(contains(parsed.error().message, ":2:"));  // <source>:<line>:
  }
  CHECK_FALSE(read_bop_results_csv<double>("/nonexistent/results.csv"));
}
