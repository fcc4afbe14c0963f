// Hostile input to keypoint selection: FPS, CPS, curvature and surface sampling with empty,
// non-finite, overflowing and degenerate point sets and out-of-range counts and options.
#include <catch2/catch.hpp>

#include <heatpose/sampling/cps.hpp>
#include <heatpose/sampling/curvature.hpp>
#include <heatpose/sampling/fps.hpp>
#include <heatpose/sampling/surface.hpp>

#include <limits>
#include <random>

#include "hostile/hostile_support.hpp"

using namespace heatpose;
using heatpose_hostile::contains;
using heatpose_hostile::demo;

TEST_CASE("hostile sampling: overflowing coordinates and absurd counts are errors", "[sampling][errors]") {
  Eigen::Matrix3Xd huge(3, 100);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-8e307, 8e307);  // finite, but the squared range overflows
  for (Eigen::Index i = 0; i < huge.size(); ++i) huge.data()[i] = u(rng);
  const auto fps = farthest_point_sampling(huge, 10);
  REQUIRE_FALSE(fps);
  CHECK(contains(fps.error().message, "overflows"));
  Eigen::Matrix3Xf huge_f = (huge / 1e270).cast<float>();  // +-8e37: finite floats, squares overflow
  REQUIRE(huge_f.allFinite());
  CHECK_FALSE(farthest_point_sampling(huge_f, 10));
  const auto surface = sample_surface(demo().mesh, Eigen::Index(1) << 40, SurfaceSampleOptions{1});
  REQUIRE_FALSE(surface);
  CHECK(contains(surface.error().message, "exceeds the maximum"));
}

TEST_CASE("hostile sampling: empty, NaN, k out of range, bad start and degenerate clouds", "[sampling][errors]") {
  const Eigen::Matrix3Xd empty(3, 0);
  Eigen::Matrix3Xd cloud = Eigen::Matrix3Xd::Random(3, 50);
  CHECK_FALSE(farthest_point_sampling(empty, 1));
  CHECK(contains(farthest_point_sampling(cloud, 51).error().message, "exceeds"));
  CHECK_FALSE(farthest_point_sampling(cloud, -1));
  FpsOptions start;
  start.start_index = 50;
  CHECK(contains(farthest_point_sampling(cloud, 3, start).error().message, "start_index"));
  start.start_index = -2;
  CHECK_FALSE(farthest_point_sampling(cloud, 3, start));
  Eigen::MatrixXd four_rows = Eigen::MatrixXd::Random(4, 10);  // a dynamic matrix of the wrong shape
  CHECK(contains(farthest_point_sampling(four_rows, 3).error().message, "3xN"));
  cloud(2, 17) = std::numeric_limits<double>::infinity();
  CHECK(contains(farthest_point_sampling(cloud, 3).error().message, "non-finite"));
  CHECK_FALSE(curvature_point_sampling(cloud, 3));
  CHECK_FALSE(point_curvature<double>(cloud, 30));
  cloud(2, 17) = 0;
  CHECK(contains(point_curvature<double>(cloud, 2).error().message, "knn"));
  // A tree over other points than the ones asked about.
  const Eigen::Matrix3Xd other = cloud;
  const KdTree<double> tree(other);
  CHECK(contains(point_curvature<double>(cloud, 10, &tree).error().message, "tree"));
  // Degenerate but legal: all points equal, two distinct points, collinear points.
  const Eigen::Matrix3Xd same = Eigen::Matrix3Xd::Ones(3, 20);
  const auto picks = farthest_point_sampling(same, 5);
  REQUIRE(picks);
  CHECK(picks->size() == 5);
  const auto flat = point_curvature<double>(same, 5);
  REQUIRE(flat);
  CHECK(flat->allFinite());
  Eigen::Matrix3Xd line(3, 30);
  for (int i = 0; i < 30; ++i) line.col(i) << i, 2.0 * i, 0;
  const auto on_line = curvature_point_sampling(line, 4);
  REQUIRE(on_line);
  CHECK(on_line->size() == 4);
  // Surface sampling: no faces, an index out of range, NaN vertices, zero area, count < 0.
  MeshD mesh = demo().mesh;
  CHECK_FALSE(sample_surface(mesh, -1));
  MeshD no_faces = mesh;
  no_faces.faces.resize(3, 0);
  CHECK(contains(sample_surface(no_faces, 10).error().message, "no faces"));
  MeshD bad_index = mesh;
  bad_index.faces(1, 0) = static_cast<int>(mesh.vertices.cols());
  CHECK(contains(sample_surface(bad_index, 10).error().message, "out of range"));
  MeshD nan_vertex = mesh;
  nan_vertex.vertices(0, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(sample_surface(nan_vertex, 10));
  MeshD zero_area = mesh;
  zero_area.vertices.setZero();
  CHECK(contains(sample_surface(zero_area, 10).error().message, "area"));
}
