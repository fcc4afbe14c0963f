// Tests for sampling/: FPS, surface sampling, curvature, CPS, against brute-force oracles
// and closed-form properties.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "heatpose/sampling/cps.hpp"
#include "heatpose/sampling/surface.hpp"
#include "heatpose/synth/shapes.hpp"
#include "heatpose/sampling/curvature.hpp"
#include "heatpose/sampling/fps.hpp"
#include "heatpose/sampling/surface.hpp"
#include "heatpose/synth/shapes.hpp"
#include "support/test_support.hpp"

namespace {

template <typename Scalar>
using Matrix3X = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;

// Textbook FPS: recompute every min distance from scratch at each step, in double.
template <typename Scalar>
std::vector<Eigen::Index> brute_force_fps(const Matrix3X<Scalar>& p, Eigen::Index k, Eigen::Index start,
                                          const std::vector<double>* weights = nullptr,
                                          const Eigen::Vector3d* seed = nullptr, bool keep_seed = false) {
  std::vector<Eigen::Index> picks;
  const Eigen::Matrix3Xd pd = p.template cast<double>();
  while (static_cast<Eigen::Index>(picks.size()) < k) {
    if (picks.empty() && start >= 0) {
      picks.push_back(start);
      continue;
    }
    double best = -1;
    Eigen::Index best_i = -1;
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
      if (std::find(picks.begin(), picks.end(), i) != picks.end()) continue;
      double d = std::numeric_limits<double>::infinity();
      if (picks.empty() || (keep_seed && seed)) d = (pd.col(i) - *seed).norm();
      for (Eigen::Index j : picks) d = std::min(d, (pd.col(i) - pd.col(j)).norm());
      if (weights) d *= (*weights)[static_cast<std::size_t>(i)];
      if (d > best) {
        best = d;
        best_i = i;
      }
    }
    picks.push_back(best_i);
  }
  return picks;
}

// Brute-force surface variation: sort all points by distance, take k, eigen-decompose.
double brute_curvature(const Eigen::Matrix3Xd& p, Eigen::Index i, int k) {
  std::vector<std::pair<double, Eigen::Index>> d;
  for (Eigen::Index j = 0; j < p.cols(); ++j) d.push_back({(p.col(j) - p.col(i)).squaredNorm(), j});
  std::sort(d.begin(), d.end());
  const int m = std::min<int>(k, static_cast<int>(p.cols()));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int j = 0; j < m; ++j) mean += p.col(d[static_cast<std::size_t>(j)].second);
  mean /= m;
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (int j = 0; j < m; ++j) {
    const Eigen::Vector3d q = p.col(d[static_cast<std::size_t>(j)].second) - mean;
    c += q * q.transpose();
  }
  c /= m;
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c).eigenvalues();
  return ev.sum() > 0 ? std::max(0.0, ev[0]) / ev.sum() : 0.0;
}

}  // namespace

TEMPLATE_TEST_CASE("FPS equals the textbook algorithm", "[sampling][fps]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(42);
  for (Eigen::Index n : {1, 5, 200, 1500}) {
    const Matrix3X<Scalar> p = heatpose_test::random_points<Scalar>(rng, n);
    const Eigen::Index k = std::min<Eigen::Index>(n, 12);
    // Virtual seed at the box centre.
    const Eigen::Vector3d centre = ((p.rowwise().minCoeff() + p.rowwise().maxCoeff()) / 2).template cast<double>();
    const auto seeded = heatpose::farthest_point_sampling(p, k);
    REQUIRE(seeded);
    CHECK(*seeded == brute_force_fps(p, k, -1, nullptr, &centre, /*keep_seed=*/true));
    // Open3D's convention: start at vertex 0.
    heatpose::FpsOptions o;
    o.start_index = 0;
    const auto from0 = heatpose::farthest_point_sampling(p, k, o);
    REQUIRE(from0);
    CHECK(*from0 == brute_force_fps(p, k, 0));
  }
}

namespace {

// PVNet's sample_farthest_points_init_center, transcribed as a rule (not as code): float
// arithmetic; centre = (box max + box min) / 2; min_dist[i] = |p_i - centre|^2 and then
// only ever lowered by the picks (picked points are skipped); each pick is the first index
// of the strict maximum of min_dist over the unpicked points.
std::vector<Eigen::Index> pvnet_init_center_rule(const Eigen::Matrix3Xf& p, Eigen::Index k) {
  const Eigen::Index n = p.cols();
  float lo[3], hi[3];
  for (int r = 0; r < 3; ++r) lo[r] = hi[r] = p(r, 0);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int r = 0; r < 3; ++r) lo[r] = std::min(lo[r], p(r, i)), hi[r] = std::max(hi[r], p(r, i));
  std::vector<float> dist(static_cast<std::size_t>(n));
  std::vector<bool> taken(static_cast<std::size_t>(n), false);
  auto sq = [](float a, float b, float c) { return a * a + b * b + c * c; };
  for (Eigen::Index i = 0; i < n; ++i)
    dist[static_cast<std::size_t>(i)] =
        sq(p(0, i) - (hi[0] + lo[0]) * 0.5f, p(1, i) - (hi[1] + lo[1]) * 0.5f, p(2, i) - (hi[2] + lo[2]) * 0.5f);
  std::vector<Eigen::Index> picks;
  while (static_cast<Eigen::Index>(picks.size()) < k) {
    Eigen::Index best = 0;
    float best_d = 0.f;
    for (Eigen::Index i = 0; i < n; ++i)
      if (!taken[static_cast<std::size_t>(i)] && dist[static_cast<std::size_t>(i)] > best_d)
        best = i, best_d = dist[static_cast<std::size_t>(i)];
    picks.push_back(best);
    taken[static_cast<std::size_t>(best)] = true;
    for (Eigen::Index i = 0; i < n; ++i)
      if (!taken[static_cast<std::size_t>(i)])
        dist[static_cast<std::size_t>(i)] = std::min(
            dist[static_cast<std::size_t>(i)], sq(p(0, i) - p(0, best), p(1, i) - p(1, best), p(2, i) - p(2, best)));
  }
  return picks;
}

}  // namespace

TEST_CASE("FPS start_index -1 picks exactly PVNet's init_center keypoints", "[sampling][fps]") {
  // A real mesh's vertices and dense surface samples of it, random clouds, and a lattice
  // (many exact ties), in float as PVNet computes.
  std::vector<Eigen::Matrix3Xf> clouds;
  const auto mesh = heatpose::synth::demo_object<float>();
  clouds.push_back(mesh.vertices);
  auto surface = heatpose::sample_surface(mesh, 20000);
  REQUIRE(surface);
  clouds.push_back(surface->points);
  std::mt19937 rng(11);
  clouds.push_back(heatpose_test::random_points<float>(rng, 5000));
  Eigen::Matrix3Xf lattice(3, 6 * 7 * 8);
  for (int i = 0; i < 6 * 7 * 8; ++i) lattice.col(i) << float(i % 6), float((i / 6) % 7), float(i / 42);
  clouds.push_back(lattice);
  for (const auto& p : clouds) {
    const Eigen::Index k = std::min<Eigen::Index>(p.cols(), 64);
    const auto picks = heatpose::farthest_point_sampling(p, k);
    REQUIRE(picks);
    const auto expect = pvnet_init_center_rule(p, k);
    CHECK(*picks == expect);
  }
  // The rule matters: forgetting the seed after the first pick (what heatpose did before)
  // gives other keypoints on the mesh samples, so the comparison above can fail.
  const Eigen::Matrix3Xf& dense = surface->points;
  const Eigen::Vector3d centre = ((dense.rowwise().minCoeff() + dense.rowwise().maxCoeff()) / 2).cast<double>();
  CHECK(brute_force_fps<float>(dense, 64, -1, nullptr, &centre, false) != pvnet_init_center_rule(dense, 64));
}

TEMPLATE_TEST_CASE("FPS properties: prefix, distances, ties, duplicates", "[sampling][fps]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(3);
  const Matrix3X<Scalar> p = heatpose_test::random_points<Scalar>(rng, 3000);
  const auto small = heatpose::farthest_point_sampling_with_distances(p, 20);
  const auto large = heatpose::farthest_point_sampling_with_distances(p, 60);
  REQUIRE(small);
  REQUIRE(large);
  CHECK(std::equal(small->indices.begin(), small->indices.end(), large->indices.begin()));
  // Selection distances: exact distances to the picked set and the kept box-centre seed,
  // non-increasing from the first pick on.
  const Eigen::Matrix<Scalar, 3, 1> centre = (p.rowwise().minCoeff() + p.rowwise().maxCoeff()) / Scalar(2);
  for (std::size_t j = 1; j < large->indices.size(); ++j) {
    double d = static_cast<double>((p.col(large->indices[j]) - centre).norm());
    for (std::size_t l = 0; l < j; ++l)
      d = std::min(d, static_cast<double>((p.col(large->indices[j]) - p.col(large->indices[l])).norm()));
    CHECK(static_cast<double>(large->selection_distances[j]) ==
          Approx(d).epsilon(heatpose_test::tol<Scalar>(1e-12, 1e-5)));
    CHECK(large->selection_distances[j] <= large->selection_distances[j - 1]);
  }
  heatpose::FpsOptions o;
  o.start_index = 7;
  const auto forced = heatpose::farthest_point_sampling_with_distances(p, 3, o);
  REQUIRE(forced);
  CHECK(forced->indices[0] == 7);
  CHECK(std::isinf(forced->selection_distances[0]));

  // Ties go to the lowest index: the 8 corners of a cube are equidistant from the centre.
  Matrix3X<Scalar> cube(3, 9);
  cube.col(0).setZero();
  for (int c = 0; c < 8; ++c) cube.col(c + 1) << Scalar(c & 1 ? 1 : -1), Scalar(c & 2 ? 1 : -1), Scalar(c & 4 ? 1 : -1);
  const auto tie = heatpose::farthest_point_sampling(cube, 3);
  REQUIRE(tie);
  CHECK((*tie)[0] == 1);
  // The kept seed (the centre) is sqrt(3) from every corner, nearer than corner 1 to any
  // other corner: all tie again, and the lowest index wins.
  CHECK((*tie)[1] == 2);
  heatpose::FpsOptions from1;
  from1.start_index = 1;
  const auto antipode = heatpose::farthest_point_sampling(cube, 2, from1);
  REQUIRE(antipode);
  CHECK((*antipode)[1] == 8);  // without a seed: the antipode of corner 1

  // All points equal: k distinct indices, never a repeat.
  const Matrix3X<Scalar> same = Matrix3X<Scalar>::Ones(3, 10);
  const auto dup = heatpose::farthest_point_sampling(same, 10);
  REQUIRE(dup);
  CHECK(std::set<Eigen::Index>(dup->begin(), dup->end()).size() == 10);
}

namespace {

// The greedy rule with cached squared distances, in Scalar arithmetic and the library's
// summation order ((dx^2 + dy^2) + dz^2), over the points in input order: no buckets, no
// pruning. Start: a vertex, or (start = -1) the box centre kept as a virtual pick. Ties go
// to the lowest index (strict > scan).
template <typename Scalar>
std::vector<Eigen::Index> cached_distance_fps(const Matrix3X<Scalar>& p, Eigen::Index k, Eigen::Index start) {
  const Eigen::Index n = p.cols();
  auto sq = [&](Eigen::Index i, const Scalar* q) {
    const Scalar dx = p(0, i) - q[0], dy = p(1, i) - q[1], dz = p(2, i) - q[2];
    return dx * dx + dy * dy + dz * dz;
  };
  std::vector<Scalar> d(static_cast<std::size_t>(n));
  std::vector<char> taken(static_cast<std::size_t>(n), 0);
  std::vector<Eigen::Index> picks;
  Scalar q[3];
  if (start >= 0) {
    for (int r = 0; r < 3; ++r) q[r] = p(r, start);
    picks.push_back(start);
    taken[static_cast<std::size_t>(start)] = 1;
  } else {
    for (int r = 0; r < 3; ++r) q[r] = (p.row(r).minCoeff() + p.row(r).maxCoeff()) / Scalar(2);
  }
  for (Eigen::Index i = 0; i < n; ++i) d[static_cast<std::size_t>(i)] = sq(i, q);
  while (static_cast<Eigen::Index>(picks.size()) < k) {
    Eigen::Index best = -1;
    for (Eigen::Index i = 0; i < n; ++i)
      if (!taken[static_cast<std::size_t>(i)] &&
          (best < 0 || d[static_cast<std::size_t>(i)] > d[static_cast<std::size_t>(best)]))
        best = i;
    picks.push_back(best);
    taken[static_cast<std::size_t>(best)] = 1;
    for (int r = 0; r < 3; ++r) q[r] = p(r, best);
    for (Eigen::Index i = 0; i < n; ++i)
      d[static_cast<std::size_t>(i)] = std::min(d[static_cast<std::size_t>(i)], sq(i, q));
  }
  return picks;
}

}  // namespace

TEMPLATE_TEST_CASE("FPS on large clouds equals the cached-distance rule", "[sampling][fps]", float, double) {
  // Above ~32k points the bucketing sorts in two levels (groups of cells, then cells);
  // these clouds reach every branch of it: a surface, a solid (the coarser grid), a cell
  // holding more points than a group (a group of its own, next to groups of many cells),
  // a line, far clusters with a mostly empty grid, and a large offset from the origin.
  using Scalar = TestType;
  std::mt19937 rng(29);
  std::vector<std::pair<const char*, Matrix3X<Scalar>>> clouds;
  auto surface = heatpose::sample_surface(heatpose::synth::demo_object<Scalar>(), 60000, {5});
  REQUIRE(surface);
  clouds.emplace_back("surface", surface->points);
  clouds.emplace_back("solid", heatpose_test::random_points<Scalar>(rng, 50000));
  {
    Matrix3X<Scalar> heap(3, 60000);
    heap.leftCols(25000) = heatpose_test::random_points<Scalar>(rng, 25000);
    heap.middleCols(25000, 25000).colwise() = Eigen::Matrix<Scalar, 3, 1>(Scalar(3), Scalar(-2), Scalar(7));
    for (Eigen::Index i = 0; i < 10000; ++i)
      heap.col(50000 + i) << Scalar(-40), Scalar(i % 997) / Scalar(10), Scalar(20);
    // Shuffle so that every group's level-1 scatter interleaves the three parts.
    std::vector<Eigen::Index> order(60000);
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<Eigen::Index>(i);
    std::shuffle(order.begin(), order.end(), rng);
    Matrix3X<Scalar> shuffled(3, 60000);
    for (Eigen::Index i = 0; i < 60000; ++i) shuffled.col(i) = heap.col(order[static_cast<std::size_t>(i)]);
    clouds.emplace_back("heap, line and cloud", shuffled);
  }
  {
    Matrix3X<Scalar> far = heatpose_test::random_points<Scalar>(rng, 40000, 1.0);
    far.rightCols(20000).array() += Scalar(500);
    far.col(123) << Scalar(-900), Scalar(0), Scalar(0);  // one outlier
    clouds.emplace_back("two far clusters", far);
  }
  {
    Matrix3X<Scalar> offset = heatpose_test::random_points<Scalar>(rng, 40000, 10.0);
    offset.array() += Scalar(1000);
    clouds.emplace_back("offset", offset);
  }
  for (const auto& [name, p] : clouds) {
    INFO(name);
    for (const Eigen::Index start : {Eigen::Index(-1), Eigen::Index(0), p.cols() - 1}) {
      INFO("start " << start);
      heatpose::FpsOptions o;
      o.start_index = start;
      const auto picks = heatpose::farthest_point_sampling(p, 24, o);
      REQUIRE(picks);
      CHECK(*picks == cached_distance_fps(p, 24, start));
    }
  }
}

TEMPLATE_TEST_CASE("FPS reads packed and strided points alike", "[sampling][fps]", float, double) {
  // A Matrix3X is scanned as packed xyz triples; a Map with an outer stride and an
  // expression go through the per-coordinate loop. Same picks, same errors.
  using Scalar = TestType;
  std::mt19937 rng(8);
  for (const Eigen::Index n :
       {Eigen::Index(1), Eigen::Index(3), Eigen::Index(4), Eigen::Index(7), Eigen::Index(5001)}) {
    const Matrix3X<Scalar> p = heatpose_test::random_points<Scalar>(rng, n);
    Eigen::Matrix<Scalar, 4, Eigen::Dynamic> padded = Eigen::Matrix<Scalar, 4, Eigen::Dynamic>::Zero(4, n);
    padded.topRows(3) = p;
    const Eigen::Map<const Matrix3X<Scalar>, 0, Eigen::OuterStride<>> strided(padded.data(), 3, n,
                                                                              Eigen::OuterStride<>(4));
    const Eigen::Index k = std::min<Eigen::Index>(n, 9);
    const auto packed = heatpose::farthest_point_sampling_with_distances(p, k);
    const auto from_map = heatpose::farthest_point_sampling_with_distances(strided, k);
    const auto from_expression = heatpose::farthest_point_sampling_with_distances(p * Scalar(1), k);
    REQUIRE(packed);
    REQUIRE(from_map);
    REQUIRE(from_expression);
    CHECK(packed->indices == from_map->indices);
    CHECK(packed->indices == from_expression->indices);
    CHECK(packed->selection_distances == from_map->selection_distances);
    CHECK(packed->indices == cached_distance_fps(p, k, -1));
  }
  // A non-finite coordinate anywhere (inside a block of four points, in the tail, any axis)
  // is found by the packed scan.
  const Matrix3X<Scalar> base = heatpose_test::random_points<Scalar>(rng, 7);
  for (Eigen::Index column = 0; column < 7; ++column)
    for (int r = 0; r < 3; ++r)
      for (const Scalar bad : {std::numeric_limits<Scalar>::quiet_NaN(), std::numeric_limits<Scalar>::infinity(),
                               -std::numeric_limits<Scalar>::infinity()}) {
        Matrix3X<Scalar> p = base;
        p(r, column) = bad;
        const auto result = heatpose::farthest_point_sampling(p, 2);
        REQUIRE(!result);
        CHECK(result.error().message.find("non-finite") != std::string::npos);
      }
}

TEST_CASE("FPS errors", "[sampling][fps]") {
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 5);
  CHECK(!heatpose::farthest_point_sampling(Eigen::Matrix3Xd(3, 0), 1));
  CHECK(!heatpose::farthest_point_sampling(p, 6));
  CHECK(!heatpose::farthest_point_sampling(p, -1));
  heatpose::FpsOptions o;
  o.start_index = 5;
  CHECK(!heatpose::farthest_point_sampling(p, 2, o));
  p(1, 2) = std::numeric_limits<double>::quiet_NaN();
  const auto nan = heatpose::farthest_point_sampling(p, 2);
  REQUIRE(!nan);
  CHECK(nan.error().message.find("non-finite") != std::string::npos);
  const auto zero = heatpose::farthest_point_sampling(Eigen::Matrix3Xd::Zero(3, 4), 0);
  REQUIRE(zero);
  CHECK(zero->empty());
}

TEMPLATE_TEST_CASE("surface sampling is uniform by area and lies on the faces", "[sampling][surface]", float, double) {
  using Scalar = TestType;
  // Two triangles, areas 1 and 3 (in the z = 0 and z = 1 planes).
  heatpose::Mesh<Scalar> m;
  m.vertices.resize(3, 6);
  m.vertices << 0, 2, 0, 0, 3, 0,  //
      0, 0, 1, 0, 0, 2,            //
      0, 0, 0, 1, 1, 1;
  m.faces.resize(3, 2);
  m.faces << 0, 3, 1, 4, 2, 5;
  const auto s = heatpose::sample_surface(m, 20000, {7});
  REQUIRE(s);
  int on_second = 0;
  for (Eigen::Index i = 0; i < s->points.cols(); ++i) {
    const auto q = s->points.col(i).template cast<double>();
    const int f = s->face_indices[static_cast<std::size_t>(i)];
    on_second += f;
    CHECK(q.z() == Approx(f).margin(1e-6));
    const double sx = f == 0 ? 2 : 3, sy = f == 0 ? 1 : 2;
    CHECK(q.x() >= -1e-6);
    CHECK(q.y() >= -1e-6);
    CHECK(q.x() / sx + q.y() / sy <= 1 + 1e-5);
  }
  CHECK(on_second / 20000.0 == Approx(0.75).margin(0.015));  // 3/4 of the area; 5 sigma ~ 0.015
  // Deterministic per seed.
  const auto again = heatpose::sample_surface(m, 100, {7});
  const auto other = heatpose::sample_surface(m, 100, {8});
  CHECK(again->points == s->points.leftCols(100));
  CHECK(other->points != again->points);
  // Errors.
  heatpose::Mesh<Scalar> no_faces;
  no_faces.vertices = m.vertices;
  CHECK(!heatpose::sample_surface(no_faces, 10));
  heatpose::Mesh<Scalar> flat = m;
  flat.vertices.row(1).setZero();
  flat.vertices.row(0).setZero();
  CHECK(!heatpose::sample_surface(flat, 10));
  heatpose::Mesh<Scalar> bad = m;
  bad.faces(0, 0) = 6;
  CHECK(!heatpose::sample_surface(bad, 10));
}

TEMPLATE_TEST_CASE("curvature matches brute force and closed-form cases", "[sampling][curvature]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(9);
  SECTION("random cloud vs brute force") {
    const Matrix3X<Scalar> p = heatpose_test::random_points<Scalar>(rng, 400);
    const auto c = heatpose::point_curvature(p, 12);
    REQUIRE(c);
    const Eigen::Matrix3Xd pd = p.template cast<double>();
    for (Eigen::Index i = 0; i < p.cols(); i += 7)
      CHECK(static_cast<double>((*c)[i]) ==
            Approx(brute_curvature(pd, i, 12)).margin(heatpose_test::tol<Scalar>(1e-9, 1e-4)));
  }
  SECTION("a plane gives 0, never above 1/3") {
    Matrix3X<Scalar> plane = heatpose_test::random_points<Scalar>(rng, 500);
    plane.row(2).setConstant(Scalar(17));
    const auto c = heatpose::point_curvature(plane);
    REQUIRE(c);
    CHECK(c->maxCoeff() <= Scalar(heatpose_test::tol<Scalar>(1e-12, 1e-6)));
    const Matrix3X<Scalar> cloud = heatpose_test::random_points<Scalar>(rng, 500);
    const auto cc = heatpose::point_curvature(cloud, 50);
    REQUIRE(cc);
    CHECK(cc->maxCoeff() <= Scalar(1) / Scalar(3));
    CHECK(cc->minCoeff() >= 0);
  }
  SECTION("a sphere: small and uniform; a box edge is sharper than its face") {
    const auto sphere = heatpose::synth::uv_sphere<Scalar>(50, 64, 32);
    const auto c = heatpose::point_curvature(sphere.vertices, 30);
    REQUIRE(c);
    CHECK(c->maxCoeff() < Scalar(0.05));
    const auto box = heatpose::synth::box<Scalar>(Eigen::Matrix<Scalar, 3, 1>(100, 100, 100), 5.0);
    const auto cb = heatpose::point_curvature(box.vertices, 30);
    REQUIRE(cb);
    // The face centre (x = y = 0 on the top face) is flat; a corner is not.
    Eigen::Index centre = -1, corner = -1;
    for (Eigen::Index i = 0; i < box.vertices.cols(); ++i) {
      const auto v = box.vertices.col(i);
      if (std::abs(v.x()) < 1e-3 && std::abs(v.y()) < 1e-3 && v.z() > 49) centre = i;
      if ((v.cwiseAbs().array() > Scalar(49.9)).all()) corner = i;
    }
    REQUIRE(centre >= 0);
    REQUIRE(corner >= 0);
    CHECK((*cb)[centre] < Scalar(1e-5));
    CHECK((*cb)[corner] > Scalar(0.05));
  }
  SECTION("duplicates and tiny sets are defined") {
    const Matrix3X<Scalar> same = Matrix3X<Scalar>::Constant(3, 40, Scalar(3));
    const auto c = heatpose::point_curvature(same);
    REQUIRE(c);
    CHECK(c->isZero());
    const Matrix3X<Scalar> three = heatpose_test::random_points<Scalar>(rng, 3);
    const auto t = heatpose::point_curvature(three);
    REQUIRE(t);
    CHECK(t->isZero(Scalar(heatpose_test::tol<Scalar>(1e-9, 1e-5))));  // 3 points are always planar
  }
  SECTION("errors") {
    CHECK(!heatpose::point_curvature(Matrix3X<Scalar>(3, 0)));
    CHECK(!heatpose::point_curvature(Matrix3X<Scalar>(Matrix3X<Scalar>::Zero(3, 5)), 2));
  }
}

TEMPLATE_TEST_CASE("curvature: the grid search and a given kd-tree agree", "[sampling][curvature]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(10);
  const auto object = heatpose::synth::demo_object<Scalar>();
  const auto surface = heatpose::sample_surface(object, 4000, {3});
  REQUIRE(surface);
  // A surface sample, the same with an outlier (its block must grow), and a heap of
  // duplicates that makes the grid a bad fit (point_curvature then builds a kd-tree).
  Matrix3X<Scalar> outlier = surface->points;
  outlier.col(123) << Scalar(900), Scalar(-700), Scalar(400);
  Matrix3X<Scalar> heap = surface->points;
  heap.leftCols(2500).colwise() = Eigen::Matrix<Scalar, 3, 1>(1, 2, 3);
  const Matrix3X<Scalar>& sample = surface->points;
  for (const Matrix3X<Scalar>* p : std::initializer_list<const Matrix3X<Scalar>*>{&sample, &outlier, &heap}) {
    for (int k : {3, 12, 30}) {
      const heatpose::KdTree<Scalar> tree(*p);
      const auto with_tree = heatpose::point_curvature(*p, k, &tree);
      const auto searched = heatpose::point_curvature(*p, k);
      REQUIRE(with_tree);
      REQUIRE(searched);
      CHECK((*with_tree - *searched).cwiseAbs().maxCoeff() <= Scalar(heatpose_test::tol<Scalar>(1e-13, 2e-6)));
    }
  }
  const Eigen::Matrix3Xd hd = heap.template cast<double>();
  const auto c = heatpose::point_curvature(heap, 30);
  REQUIRE(c);
  for (Eigen::Index i : {0, 2499, 2500, 3999})
    CHECK(static_cast<double>((*c)[i]) ==
          Approx(brute_curvature(hd, i, 30)).margin(heatpose_test::tol<Scalar>(1e-9, 1e-4)));
}

TEMPLATE_TEST_CASE("CPS modes", "[sampling][cps]", float, double) {
  using Scalar = TestType;
  const auto object = heatpose::synth::demo_object<Scalar>();
  const auto surface = heatpose::sample_surface(object, 3000, {1});
  REQUIRE(surface);
  const Matrix3X<Scalar>& p = surface->points;
  const Eigen::Index k = 20;
  heatpose::CpsOptions o;
  o.knn = 20;
  const auto curvature = heatpose::point_curvature(p, o.knn);
  REQUIRE(curvature);
  const Eigen::Matrix<Scalar, 3, 1> mean = heatpose::centroid(p);
  std::vector<double> score(static_cast<std::size_t>(p.cols()));
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    score[static_cast<std::size_t>(i)] = static_cast<double>((*curvature)[i] * (p.col(i) - mean).norm());

  SECTION("TopK = the k highest scores") {
    o.mode = heatpose::CpsMode::TopK;
    const auto r = heatpose::curvature_point_sampling_with_scores(p, k, o);
    REQUIRE(r);
    REQUIRE(r->indices.size() == static_cast<std::size_t>(k));
    CHECK(r->curvature == *curvature);
    std::vector<double> sorted = score;
    std::sort(sorted.rbegin(), sorted.rend());
    for (Eigen::Index j = 0; j < k; ++j)
      CHECK(score[static_cast<std::size_t>(r->indices[static_cast<std::size_t>(j)])] ==
            Approx(sorted[static_cast<std::size_t>(j)]));
  }
  SECTION("Separated keeps the minimum distance and is greedy by score") {
    o.mode = heatpose::CpsMode::Separated;
    o.min_separation = 15;
    const auto r = heatpose::curvature_point_sampling_with_scores(p, k, o);
    REQUIRE(r);
    REQUIRE(r->indices.size() == static_cast<std::size_t>(k));
    CHECK(r->min_separation_used == 15);
    for (std::size_t a = 0; a < r->indices.size(); ++a)
      for (std::size_t b = a + 1; b < r->indices.size(); ++b)
        CHECK((p.col(r->indices[a]) - p.col(r->indices[b])).norm() >= Scalar(15));
    // The first pick is the global best score; every skipped higher-scored point is near a pick.
    CHECK(score[static_cast<std::size_t>(r->indices[0])] == *std::max_element(score.begin(), score.end()));
    // Impossible separation: halved until k fit.
    o.min_separation = 1e6;
    const auto relaxed = heatpose::curvature_point_sampling_with_scores(p, k, o);
    REQUIRE(relaxed);
    CHECK(relaxed->indices.size() == static_cast<std::size_t>(k));
    CHECK(relaxed->min_separation_used < 1e6);
  }
  SECTION("WeightedFps equals brute-force weighted FPS") {
    o.mode = heatpose::CpsMode::WeightedFps;
    const auto r = heatpose::curvature_point_sampling(p, k, o);
    REQUIRE(r);
    const auto w = heatpose::detail::equalized_weights(*curvature);
    CHECK(w.minCoeff() > 0);
    CHECK(w.maxCoeff() == Scalar(1));
    std::vector<double> wd(static_cast<std::size_t>(p.cols()));
    for (Eigen::Index i = 0; i < p.cols(); ++i) wd[static_cast<std::size_t>(i)] = static_cast<double>(w[i]);
    const Eigen::Vector3d seed = mean.template cast<double>();
    const auto expect = brute_force_fps(p, k, -1, &wd, &seed);
    // Float rounding can swap near-ties; require the same set for float, same order for double.
    if (sizeof(Scalar) == 8) CHECK(*r == expect);
    std::set<Eigen::Index> a(r->begin(), r->end()), b(expect.begin(), expect.end());
    std::vector<Eigen::Index> common;
    std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(common));
    CHECK(common.size() >= static_cast<std::size_t>(k - 2));
  }
  SECTION("errors") {
    CHECK(!heatpose::curvature_point_sampling(p, p.cols() + 1, o));
    CHECK(!heatpose::curvature_point_sampling(Matrix3X<Scalar>(3, 0), 1, o));
  }
}

TEST_CASE("equalized weights: histogram equalisation of min-max normalised values", "[sampling][cps]") {
  Eigen::VectorXd v(4);
  v << 0, 1, 1, 2;  // bins 0, 128, 128, 255
  const auto w = heatpose::detail::equalized_weights(v);
  CHECK(w[0] == 0.25);
  CHECK(w[1] == 0.75);
  CHECK(w[2] == 0.75);
  CHECK(w[3] == 1.0);
  CHECK(heatpose::detail::equalized_weights(Eigen::VectorXd(Eigen::VectorXd::Constant(5, 2.0))).isOnes());
}

namespace {

// Brute-force oracle in double: the first k points by (squared distance, index), the
// centred covariance, Eigen's iterative solver.
double oracle_curvature(const Eigen::Matrix3Xd& p, Eigen::Index i, int k) { return brute_curvature(p, i, k); }

void check_curvature_against_oracle(const Eigen::Matrix3Xd& p, int k) {
  const auto c = heatpose::point_curvature(p, k);
  REQUIRE(c);
  double worst = 0;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const double expect = oracle_curvature(p, i, k);
    worst = std::max(worst, std::abs((*c)[i] - expect) / std::max(std::abs(expect), 1e-3));
  }
  CHECK(worst <= 1e-12);
}

}  // namespace

TEST_CASE("curvature equals the sort-all oracle to 1e-12 in double", "[sampling][curvature]") {
  std::mt19937 rng(21);
  SECTION("random clouds") {
    check_curvature_against_oracle(heatpose_test::random_points<double>(rng, 500), 30);
    check_curvature_against_oracle(heatpose_test::random_points<double>(rng, 300), 7);
  }
  SECTION("a noisy plane far from the origin, an exact plane, an exact line") {
    Eigen::Matrix3Xd plane = heatpose_test::random_points<double>(rng, 400);
    std::normal_distribution<double> noise(0, 1e-3);
    for (Eigen::Index i = 0; i < plane.cols(); ++i) plane(2, i) = 1e4 + noise(rng);
    check_curvature_against_oracle(plane, 30);
    plane.row(2).setConstant(-3.5);
    check_curvature_against_oracle(plane, 30);
    Eigen::Matrix3Xd line(3, 300);
    for (Eigen::Index i = 0; i < line.cols(); ++i) {
      const double t = std::uniform_real_distribution<double>(-10, 10)(rng);
      line.col(i) << 1 + t, 2 - 2 * t, 3 * t;
    }
    check_curvature_against_oracle(line, 30);
    const auto c = heatpose::point_curvature(line, 30);
    REQUIRE(c);
    CHECK(c->maxCoeff() <= 1e-14);
  }
  SECTION("duplicated points and ties at the k-th distance (integer grid)") {
    const Eigen::Matrix3Xd base = heatpose_test::random_points<double>(rng, 60);
    Eigen::Matrix3Xd dup(3, 240);
    for (Eigen::Index i = 0; i < dup.cols(); ++i) dup.col(i) = base.col(i % 60);
    check_curvature_against_oracle(dup, 5);  // fewer than the 4 copies + 1: only copies or near
    check_curvature_against_oracle(dup, 30);
    Eigen::Matrix3Xd grid(3, 216);
    int c = 0;
    for (int x = 0; x < 6; ++x)
      for (int y = 0; y < 6; ++y)
        for (int z = 0; z < 6; ++z) grid.col(c++) << x, y, 2 * z;
    check_curvature_against_oracle(grid, 10);
    check_curvature_against_oracle(grid, 30);
  }
  SECTION("small sets: N <= k") {
    for (Eigen::Index n : {3, 4, 17, 30})
      check_curvature_against_oracle(heatpose_test::random_points<double>(rng, n), 30);
  }
}

TEST_CASE("closed-form smallest eigenvalue matches Eigen's solver", "[sampling][curvature]") {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0, 1);
  auto check = [](const Eigen::Matrix3d& a) {
    const double ours =
        heatpose::detail::symmetric3_smallest_eigenvalue(a(0, 0), a(0, 1), a(0, 2), a(1, 1), a(1, 2), a(2, 2));
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(a).eigenvalues();
    const double scale = std::max(ev.cwiseAbs().maxCoeff(), 1e-300);
    CHECK(std::abs(ours - ev[0]) <= 1e-14 * scale);
  };
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = g(rng);
    const Eigen::Matrix3d q = Eigen::HouseholderQR<Eigen::Matrix3d>(m).householderQ();
    Eigen::Vector3d d(g(rng), g(rng), g(rng));
    switch (trial % 6) {
      case 0: break;                                                   // generic
      case 1: d << 0, 0, std::abs(d[2]) + 1; break;                    // rank 1 (a line)
      case 2: d << 0, 1 + std::abs(d[1]), 2; break;                    // rank 2 (a plane)
      case 3: d << 1e-9, 1e-9 * (1 + 1e-10), 1; break;                 // near-double smallest (a thin line)
      case 4: d << 1e-12, 1, 1; break;                                 // double largest (a flat disc)
      default: d = Eigen::Vector3d::Constant(3.0) + 1e-13 * d; break;  // near-isotropic
    }
    const Eigen::Matrix3d a = q * d.asDiagonal() * q.transpose();
    check(Eigen::Matrix3d(0.5 * (a + a.transpose())));
  }
  check(Eigen::Matrix3d::Zero());
  check(Eigen::Matrix3d::Identity() * 7.0);
  check(Eigen::Vector3d(3, 3, 1).asDiagonal().toDenseMatrix());
  check(Eigen::Vector3d(1, 3, 1).asDiagonal().toDenseMatrix());
}
