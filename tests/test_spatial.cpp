// Tests for spatial/kdtree.hpp and spatial/points.hpp against brute-force oracles.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "heatpose/spatial/kdtree.hpp"
#include "heatpose/spatial/uniform_grid.hpp"
#include "heatpose/spatial/points.hpp"
#include "support/test_support.hpp"

namespace {

template <typename Scalar>
using Matrix3X = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;

template <typename Scalar>
std::vector<heatpose::Neighbor<Scalar>> brute_all(const Matrix3X<Scalar>& p, const Eigen::Matrix<Scalar, 3, 1>& q) {
  std::vector<heatpose::Neighbor<Scalar>> all;
  for (Eigen::Index i = 0; i < p.cols(); ++i) all.push_back({i, (p.col(i) - q).squaredNorm()});
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
    return a.squared_distance < b.squared_distance || (a.squared_distance == b.squared_distance && a.index < b.index);
  });
  return all;
}

// Checks every query kind of `tree` against brute force at `queries`.
template <typename Scalar>
void check_against_brute_force(const Matrix3X<Scalar>& p, const Matrix3X<Scalar>& queries, Scalar radius) {
  const heatpose::KdTree<Scalar> tree(p, 4);
  REQUIRE(tree.size() == p.cols());
  std::vector<heatpose::Neighbor<Scalar>> out;
  for (Eigen::Index qi = 0; qi < queries.cols(); ++qi) {
    const Eigen::Matrix<Scalar, 3, 1> q = queries.col(qi);
    const auto all = brute_all(p, q);
    const auto nn = tree.nearest(q);
    REQUIRE(nn.index >= 0);
    CHECK(nn.squared_distance == all[0].squared_distance);
    CHECK((p.col(nn.index) - q).squaredNorm() == nn.squared_distance);
    for (int k : {1, 3, 10, static_cast<int>(p.cols()) + 5}) {
      tree.k_nearest(q, k, out);
      const std::size_t expect = std::min<std::size_t>(static_cast<std::size_t>(k), all.size());
      REQUIRE(out.size() == expect);
      for (std::size_t i = 0; i < expect; ++i) {
        CHECK(out[i].squared_distance == all[i].squared_distance);
        CHECK((p.col(out[i].index) - q).squaredNorm() == out[i].squared_distance);
        if (i > 0) CHECK(!(heatpose::detail::neighbor_less(out[i], out[i - 1])));
      }
    }
    tree.radius_search(q, radius, out);
    std::vector<heatpose::Neighbor<Scalar>> inside;
    for (const auto& n : all)
      if (n.squared_distance <= radius * radius) inside.push_back(n);
    REQUIRE(out.size() == inside.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      CHECK(out[i].index == inside[i].index);  // ties ordered by index on both sides
      CHECK(out[i].squared_distance == inside[i].squared_distance);
    }
    const auto far = tree.farthest(q);
    CHECK(far.squared_distance == all.back().squared_distance);
  }
}

}  // namespace

TEMPLATE_TEST_CASE("KdTree matches brute force on random points", "[spatial][kdtree]", float, double) {
  std::mt19937 rng(7);
  for (Eigen::Index n : {1, 2, 17, 300}) {
    const auto p = heatpose_test::random_points<TestType>(rng, n);
    const auto q = heatpose_test::random_points<TestType>(rng, 25, 70.0);
    check_against_brute_force<TestType>(p, q, TestType(20));
  }
}

TEMPLATE_TEST_CASE("KdTree on degenerate sets", "[spatial][kdtree]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(11);
  const auto q = heatpose_test::random_points<Scalar>(rng, 10, 5.0);
  SECTION("all points equal") {
    Matrix3X<Scalar> p = Matrix3X<Scalar>::Constant(3, 100, Scalar(1.5));
    check_against_brute_force<Scalar>(p, q, Scalar(4));
  }
  SECTION("duplicates") {
    Matrix3X<Scalar> base = heatpose_test::random_points<Scalar>(rng, 20, 3.0);
    Matrix3X<Scalar> p(3, 80);
    for (int i = 0; i < 80; ++i) p.col(i) = base.col(i % 20);
    check_against_brute_force<Scalar>(p, q, Scalar(2));
  }
  SECTION("collinear, sorted") {
    Matrix3X<Scalar> p(3, 200);
    for (int i = 0; i < 200; ++i) p.col(i) << Scalar(i) * Scalar(0.05), Scalar(2) * Scalar(i) * Scalar(0.05), 0;
    check_against_brute_force<Scalar>(p, q, Scalar(1));
  }
  SECTION("integer grid with many equal distances") {
    Matrix3X<Scalar> p(3, 125);
    int c = 0;
    for (int x = 0; x < 5; ++x)
      for (int y = 0; y < 5; ++y)
        for (int z = 0; z < 5; ++z) p.col(c++) << Scalar(x), Scalar(y), Scalar(z);
    Matrix3X<Scalar> grid_queries = p.leftCols(20);
    check_against_brute_force<Scalar>(p, grid_queries, Scalar(1));
  }
}

namespace {

// Every query kind of one tree against a brute-force oracle (points at a NaN distance never
// count; k_nearest and nearest take finite distances only), with the index-level rules: radius_search and k_nearest below the k-th distance return exactly the
// oracle's points (ties by index); k_nearest's points at the k-th distance are some of the
// tied ones; nearest and farthest return a point at the oracle's distance.
template <typename Scalar>
void check_oracle(const Matrix3X<Scalar>& p, const heatpose::KdTree<Scalar>& tree,
                  const Eigen::Matrix<Scalar, 3, 1>& q) {
  std::vector<heatpose::Neighbor<Scalar>> all;  // the non-NaN distances (+inf included), by (distance, index)
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const Scalar d = (p.col(i) - q).squaredNorm();
    if (!std::isnan(d)) all.push_back({i, d});
  }
  std::sort(all.begin(), all.end(), &heatpose::detail::neighbor_less<Scalar>);
  const auto distance_of = [&](Eigen::Index i) { return (p.col(i) - q).squaredNorm(); };
  const auto nn = tree.nearest(q);
  if (all.empty() || !(all[0].squared_distance < std::numeric_limits<Scalar>::infinity())) {
    CHECK(nn.index == -1);
  } else {
    REQUIRE(nn.index >= 0);
    CHECK(nn.squared_distance == all[0].squared_distance);
    CHECK(distance_of(nn.index) == nn.squared_distance);
  }
  std::vector<heatpose::Neighbor<Scalar>> out;
  for (int k : {1, 2, 5, 16, static_cast<int>(p.cols()) + 3}) {
    tree.k_nearest(q, k, out);
    std::size_t finite = 0;
    for (const auto& n : all) finite += n.squared_distance < std::numeric_limits<Scalar>::infinity() ? 1 : 0;
    REQUIRE(out.size() == std::min<std::size_t>(static_cast<std::size_t>(k), finite));
    if (out.empty()) continue;
    const Scalar kth = out.back().squared_distance;
    std::size_t below = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      CHECK(out[i].squared_distance == all[i].squared_distance);
      CHECK(distance_of(out[i].index) == out[i].squared_distance);
      if (i > 0) CHECK(heatpose::detail::neighbor_less(out[i - 1], out[i]));  // sorted, no repeats
      if (out[i].squared_distance < kth) {
        CHECK(out[i].index == all[i].index);
        ++below;
      }
    }
    for (std::size_t i = below; i < out.size(); ++i) CHECK(out[i].squared_distance == kth);
  }
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  for (Scalar radius : {Scalar(0), Scalar(1), Scalar(2.5), Scalar(6), inf}) {
    tree.radius_search(q, radius, out);
    std::vector<heatpose::Neighbor<Scalar>> inside;
    for (const auto& n : all)
      if (n.squared_distance <= radius * radius) inside.push_back(n);
    REQUIRE(out.size() == inside.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      CHECK(out[i].index == inside[i].index);
      CHECK(out[i].squared_distance == inside[i].squared_distance);
    }
  }
  if (!p.allFinite()) return;  // boxes hold finite coordinates only: farthest is for finite clouds
  for (Scalar floor : {Scalar(-1), Scalar(0), Scalar(4), Scalar(30)}) {
    const auto far = tree.farthest(q, floor);
    if (all.empty() || !(all.back().squared_distance > floor)) {
      CHECK(far.index == -1);
      CHECK(far.squared_distance == floor);
    } else {
      REQUIRE(far.index >= 0);
      CHECK(far.squared_distance == all.back().squared_distance);
      CHECK(distance_of(far.index) == far.squared_distance);
    }
  }
}

}  // namespace

TEMPLATE_TEST_CASE("KdTree queries equal a brute-force oracle on random clouds with ties and duplicates",
                   "[spatial][kdtree]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> u(-4, 4);
  for (int cloud = 0; cloud < 24; ++cloud) {
    const Eigen::Index n = std::vector<Eigen::Index>{1, 3, 9, 40, 150, 700}[static_cast<std::size_t>(cloud % 6)];
    const int kind =
        cloud % 4;  // 0 continuous, 1 integer lattice (many ties), 2 few distinct points, 3 non-finite ones
    Matrix3X<Scalar> p(3, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int r = 0; r < 3; ++r) {
        const double v = u(rng);
        p(r, i) = static_cast<Scalar>(kind == 1 ? std::round(v) : kind == 2 ? 2.0 * std::round(v / 4) : v);
      }
    if (kind == 3 && n > 2) {
      p(1, 0) = std::numeric_limits<Scalar>::quiet_NaN();
      p(0, n - 1) = -std::numeric_limits<Scalar>::infinity();
    }
    for (int leaf : {1, 3, 16}) {
      const heatpose::KdTree<Scalar> tree(p, leaf);
      for (int qi = 0; qi < 12; ++qi) {
        Eigen::Matrix<Scalar, 3, 1> q;
        for (int r = 0; r < 3; ++r)
          q[r] = static_cast<Scalar>(kind == 1 || kind == 2 ? std::round(u(rng)) : 1.5 * u(rng));
        if (qi == 0) q = p.col(n / 2);                            // on a point (and its duplicates)
        if (qi == 1) q = Eigen::Matrix<Scalar, 3, 1>(40, -3, 1);  // outside the cloud
        check_oracle<Scalar>(p, tree, q);
      }
    }
  }
}

// The searches bound each node's distance per axis, raising one axis per level to the gap
// between the query and a child's extent along the split. These clouds put wide gaps between
// children (clusters), points exactly on the extents, and queries in the gaps, on the extents,
// beyond the cloud, at huge and non-finite coordinates.
TEMPLATE_TEST_CASE("KdTree's per-axis search bounds stay exact: gaps between children, queries on the extents",
                   "[spatial][kdtree]", float, double) {
  using Scalar = TestType;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  std::mt19937 rng(37);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int cloud = 0; cloud < 8; ++cloud) {
    // 2-5 clusters per axis, 10 apart, each 0.5 wide (a lattice of blobs), or one axis only.
    const int per_axis = 2 + cloud % 4;
    const bool line = cloud >= 4;
    Matrix3X<Scalar> p(3, 0);
    std::vector<Vector3> centres;
    for (int a = 0; a < per_axis; ++a)
      for (int b = 0; b < (line ? 1 : per_axis); ++b)
        for (int c = 0; c < (line ? 1 : 2); ++c) centres.emplace_back(Scalar(10 * a), Scalar(10 * b), Scalar(10 * c));
    for (const Vector3& centre : centres)
      for (int i = 0; i < 12; ++i) {
        p.conservativeResize(3, p.cols() + 1);
        for (int r = 0; r < 3; ++r) p(r, p.cols() - 1) = centre[r] + static_cast<Scalar>(0.25 * u(rng));
      }
    std::vector<Vector3> queries;
    for (std::size_t i = 0; i + 1 < centres.size(); ++i) queries.push_back((centres[i] + centres[i + 1]) / 2);  // gaps
    for (Eigen::Index i = 0; i < p.cols(); i += 19) {
      queries.push_back(p.col(i));  // on a point, so on any extent it defines
      Vector3 q = p.col(i);
      q[i % 3] = p((i + 1) % 3, i);  // one coordinate of the point on another axis: near, off the cloud
      queries.push_back(q);
    }
    queries.emplace_back(Scalar(-100), Scalar(5), Scalar(5));
    queries.emplace_back(Scalar(1e15), Scalar(-1e15), Scalar(3));
    for (int leaf : {1, 2, 5}) {
      const heatpose::KdTree<Scalar> tree(p, leaf);
      for (const Vector3& q : queries) check_oracle<Scalar>(p, tree, q);
      // Non-finite queries: every distance is NaN or inf, so no point is returned, and nothing
      // is undefined (a NaN coordinate makes every bound on that axis 0).
      const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN(), inf = std::numeric_limits<Scalar>::infinity();
      for (const Vector3& q : {Vector3(nan, 0, 0), Vector3(0, inf, 0), Vector3(-inf, nan, inf)}) {
        const auto nn = tree.nearest(q);
        CHECK(nn.index == -1);
        CHECK(nn.squared_distance == inf);
        std::vector<heatpose::Neighbor<Scalar>> out;
        tree.k_nearest(q, 3, out);
        CHECK(out.empty());
        tree.radius_search(q, Scalar(1e6), out);
        CHECK(out.empty());
      }
    }
  }
}

TEMPLATE_TEST_CASE("KdTree::radius_search with an infinite radius returns every finite point, overflow or not",
                   "[spatial][kdtree]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(31);
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  for (Eigen::Index n : {3, 100}) {  // one leaf, many nodes
    const Matrix3X<Scalar> p = heatpose_test::random_points<Scalar>(rng, n);
    const heatpose::KdTree<Scalar> tree(p, 4);
    std::vector<heatpose::Neighbor<Scalar>> out;
    for (const Eigen::Matrix<Scalar, 3, 1>& q :
         {Eigen::Matrix<Scalar, 3, 1>(0, 0, 0), Eigen::Matrix<Scalar, 3, 1>(inf, 0, 0),
          Eigen::Matrix<Scalar, 3, 1>(std::numeric_limits<Scalar>::max(), 0, 0)}) {
      tree.radius_search(q, inf, out);
      CHECK(out.size() == static_cast<std::size_t>(n));  // every squared distance is <= inf
    }
  }
}

TEST_CASE("KdTree depth stays logarithmic on sorted input", "[spatial][kdtree]") {
  const Eigen::Index n = 1 << 16;
  Eigen::Matrix3Xd p(3, n);
  for (Eigen::Index i = 0; i < n; ++i) p.col(i) << double(i), 0, 0;
  const heatpose::KdTreeD tree(p, 1);
  CHECK(tree.depth() <= 18);
  CHECK(tree.nearest(Eigen::Vector3d(12345.2, 1, 0)).index == 12345);
}

TEST_CASE("KdTree ignores non-finite points without UB", "[spatial][kdtree]") {
  Eigen::Matrix3Xd p(3, 40);
  std::mt19937 rng(3);
  p = heatpose_test::random_points<double>(rng, 40);
  p(0, 5) = std::numeric_limits<double>::quiet_NaN();
  p(2, 9) = std::numeric_limits<double>::infinity();
  const heatpose::KdTreeD tree(p, 2);
  const Eigen::Vector3d q = p.col(5);
  const auto nn = tree.nearest(Eigen::Vector3d(q.y(), q.y(), q.z()));
  CHECK(nn.index != 5);
  CHECK(nn.index != 9);
  std::vector<heatpose::Neighbor<double>> out;
  tree.k_nearest(Eigen::Vector3d::Zero(), 45, out);
  CHECK(out.size() == 38);  // the two non-finite points are never returned
  CHECK(out.front().index != 5);
}

TEMPLATE_TEST_CASE("centroid and bounding box", "[spatial][points]", float, double) {
  using Scalar = TestType;
  Matrix3X<Scalar> p(3, 4);
  p << 0, 2, 4, 2, -1, 1, 0, 4, 3, 3, 3, -5;
  const auto c = heatpose::centroid(p);
  CHECK(c.x() == Approx(2.0));
  CHECK(c.y() == Approx(1.0));
  CHECK(c.z() == Approx(1.0));
  const auto box = heatpose::bounding_box(p);
  CHECK(box.min == Eigen::Matrix<Scalar, 3, 1>(0, -1, -5));
  CHECK(box.max == Eigen::Matrix<Scalar, 3, 1>(4, 4, 3));
  CHECK(box.center() == Eigen::Matrix<Scalar, 3, 1>(2, 1.5, -1));
  CHECK(box.size() == Eigen::Matrix<Scalar, 3, 1>(4, 5, 8));
  const Matrix3X<Scalar> empty(3, 0);
  CHECK(heatpose::bounding_box(empty).empty());
  CHECK(heatpose::centroid(empty).isZero());
  // Any Eigen expression works: a block and a Map.
  CHECK(heatpose::centroid(p.leftCols(2)).x() == Approx(1.0));
  std::vector<Scalar> raw = {1, 2, 3, 3, 2, 1};
  const Eigen::Map<const Matrix3X<Scalar>> mapped(raw.data(), 3, 2);
  CHECK(heatpose::centroid(mapped) == Eigen::Matrix<Scalar, 3, 1>(2, 2, 2));
}

TEMPLATE_TEST_CASE("point_diameter equals brute force", "[spatial][points]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(5);
  const double rel = heatpose_test::tol<Scalar>(1e-12, 1e-6);
  SECTION("tiny sets") {
    Matrix3X<Scalar> p(3, 0);
    CHECK(heatpose::point_diameter(p) == 0);
    p = Matrix3X<Scalar>::Ones(3, 1);
    CHECK(heatpose::point_diameter(p) == 0);
    p.resize(3, 2);
    p << 0, 3, 0, 4, 0, 0;
    CHECK(heatpose::point_diameter(p) == Approx(5.0));
  }
  SECTION("random boxes, spheres, anisotropic clouds") {
    for (int trial = 0; trial < 6; ++trial) {
      Matrix3X<Scalar> p = heatpose_test::random_points<Scalar>(rng, 700 + 200 * trial);
      if (trial % 3 == 1) p.colwise().normalize();  // all on a sphere: no candidate pruning
      if (trial % 3 == 2) p.row(0) *= Scalar(10);
      const double expect = static_cast<double>(heatpose::detail::brute_force_diameter(p));
      CHECK(static_cast<double>(heatpose::point_diameter(p)) == Approx(expect).epsilon(rel));
    }
  }
  SECTION("degenerate: equal points, collinear, a plane") {
    Matrix3X<Scalar> p = Matrix3X<Scalar>::Constant(3, 300, Scalar(2));
    CHECK(heatpose::point_diameter(p) == 0);
    for (int i = 0; i < 300; ++i) p.col(i) << Scalar(i % 37), Scalar(i % 37), Scalar(i % 37);
    CHECK(static_cast<double>(heatpose::point_diameter(p)) == Approx(36.0 * std::sqrt(3.0)).epsilon(rel));
    p = heatpose_test::random_points<Scalar>(rng, 300);
    p.row(2).setZero();
    CHECK(static_cast<double>(heatpose::point_diameter(p)) ==
          Approx(static_cast<double>(heatpose::detail::brute_force_diameter(p))).epsilon(rel));
  }
  SECTION("non-finite input gives NaN") {
    Matrix3X<Scalar> p = heatpose_test::random_points<Scalar>(rng, 100);
    p(1, 50) = std::numeric_limits<Scalar>::quiet_NaN();
    CHECK(std::isnan(heatpose::point_diameter(p)));
  }
}

namespace {

// A k-nearest self-join (KdTree or UniformGrid for_each_k_nearest) against sorting all
// distances by (distance, column): visits by ascending position, the structure's coordinate
// arrays match its order, neighbour sets and squared distances exact. Returns the columns
// visited, in visit order.
template <typename Scalar, typename Index>
std::vector<Eigen::Index> check_self_join(const Matrix3X<Scalar>& p, int k, const Index& index,
                                          const Eigen::Index* order, const Scalar* x, const Scalar* y,
                                          const Scalar* z) {
  Eigen::Index expected_pos = 0;
  std::vector<Eigen::Index> visited;
  index.for_each_k_nearest(k, [&](Eigen::Index pos, const auto* nb, std::size_t count) {
    CHECK(pos == expected_pos++);
    const Eigen::Index column = order[static_cast<std::size_t>(pos)];
    visited.push_back(column);
    CHECK(x[pos] == p(0, column));
    CHECK(y[pos] == p(1, column));
    CHECK(z[pos] == p(2, column));
    const auto all = brute_all<Scalar>(p, p.col(column));
    std::vector<Eigen::Index> expect, got;
    for (const auto& n : all)
      if (std::isfinite(n.squared_distance) && static_cast<int>(expect.size()) < k) expect.push_back(n.index);
    for (std::size_t j = 0; j < count; ++j) {
      const Eigen::Index c = order[static_cast<std::size_t>(nb[j].position)];
      got.push_back(c);
      CHECK(nb[j].squared_distance == (p.col(c) - p.col(column)).squaredNorm());
    }
    std::sort(expect.begin(), expect.end());
    std::sort(got.begin(), got.end());
    CHECK(got == expect);
  });
  CHECK(expected_pos == p.cols());
  return visited;
}

template <typename Scalar>
void check_self_knn(const Matrix3X<Scalar>& p, int k, int leaf_size) {
  const heatpose::KdTree<Scalar> tree(p, leaf_size);
  check_self_join(p, k, tree, tree.leaf_order().data(), tree.leaf_coordinates(0), tree.leaf_coordinates(1),
                  tree.leaf_coordinates(2));
}

}  // namespace

TEMPLATE_TEST_CASE("KdTree::for_each_k_nearest equals brute force, ties by index", "[spatial][kdtree]", float, double) {
  using Scalar = TestType;
  std::mt19937 rng(13);
  SECTION("random") {
    for (Eigen::Index n : {1, 5, 31, 400})
      for (int k : {1, 3, 30, 500}) check_self_knn<Scalar>(heatpose_test::random_points<Scalar>(rng, n), k, 4);
    check_self_knn<Scalar>(heatpose_test::random_points<Scalar>(rng, 600), 30, 16);
  }
  SECTION("duplicates, a line, a grid") {
    const Matrix3X<Scalar> base = heatpose_test::random_points<Scalar>(rng, 20, 3.0);
    Matrix3X<Scalar> dup(3, 100);
    for (int i = 0; i < 100; ++i) dup.col(i) = base.col(i % 20);
    for (int k : {2, 5, 7, 30}) check_self_knn<Scalar>(dup, k, 4);
    Matrix3X<Scalar> line(3, 200);
    for (int i = 0; i < 200; ++i) line.col(i) << Scalar(i % 50), Scalar(2) * Scalar(i % 50), 0;
    check_self_knn<Scalar>(line, 9, 8);
    Matrix3X<Scalar> grid(3, 125);
    int c = 0;
    for (int gx = 0; gx < 5; ++gx)
      for (int gy = 0; gy < 5; ++gy)
        for (int gz = 0; gz < 5; ++gz) grid.col(c++) << Scalar(gx), Scalar(gy), Scalar(gz);
    for (int k : {4, 7, 19, 27}) check_self_knn<Scalar>(grid, k, 4);
  }
  SECTION("non-finite points are never returned") {
    Matrix3X<Scalar> p = heatpose_test::random_points<Scalar>(rng, 60);
    p(0, 5) = std::numeric_limits<Scalar>::quiet_NaN();
    p(2, 9) = std::numeric_limits<Scalar>::infinity();
    const heatpose::KdTree<Scalar> tree(p, 4);
    tree.for_each_k_nearest(
        70, [&](Eigen::Index pos, const typename heatpose::KdTree<Scalar>::LeafNeighbor* nb, std::size_t count) {
          const Eigen::Index column = tree.leaf_order()[static_cast<std::size_t>(pos)];
          CHECK(count == (column == 5 || column == 9 ? 0u : 58u));
          for (std::size_t j = 0; j < count; ++j) {
            const Eigen::Index cj = tree.leaf_order()[static_cast<std::size_t>(nb[j].position)];
            CHECK(cj != 5);
            CHECK(cj != 9);
          }
        });
  }
}

namespace {

// UniformGrid::for_each_k_nearest against brute force; every point visited once.
template <typename Scalar>
void check_grid_knn(const Matrix3X<Scalar>& p, int k, int points_per_cell) {
  REQUIRE(heatpose::UniformGrid<Scalar>::usable(p));
  const heatpose::UniformGrid<Scalar> grid(p, points_per_cell);
  REQUIRE(grid.size() == p.cols());
  const auto dims = grid.dimensions();
  CHECK(static_cast<double>(dims[0]) * dims[1] * dims[2] <= 4.0 * static_cast<double>(p.cols()) + 64);
  std::vector<Eigen::Index> seen =
      check_self_join(p, k, grid, grid.order(), grid.coordinates(0), grid.coordinates(1), grid.coordinates(2));
  std::sort(seen.begin(), seen.end());
  for (Eigen::Index i = 0; i < p.cols(); ++i) CHECK(seen[static_cast<std::size_t>(i)] == i);
}

}  // namespace

TEMPLATE_TEST_CASE("UniformGrid::for_each_k_nearest equals brute force, ties by column", "[spatial][grid]", float,
                   double) {
  using Scalar = TestType;
  std::mt19937 rng(17);
  SECTION("random clouds, every cell size") {
    for (Eigen::Index n : {1, 5, 31, 400})
      for (int k : {1, 3, 30, 500})
        for (int per_cell : {1, 4, 12})
          check_grid_knn<Scalar>(heatpose_test::random_points<Scalar>(rng, n), k, per_cell);
  }
  SECTION("duplicates, a line, a plane, a lattice (ties everywhere), identical points") {
    const Matrix3X<Scalar> base = heatpose_test::random_points<Scalar>(rng, 20, 3.0);
    Matrix3X<Scalar> dup(3, 100);
    for (int i = 0; i < 100; ++i) dup.col(i) = base.col(i % 20);
    for (int k : {2, 5, 7, 30}) check_grid_knn<Scalar>(dup, k, 4);
    Matrix3X<Scalar> line(3, 200);
    for (int i = 0; i < 200; ++i) line.col(i) << Scalar(i % 50), Scalar(2) * Scalar(i % 50), 0;
    check_grid_knn<Scalar>(line, 9, 8);
    Matrix3X<Scalar> plane = heatpose_test::random_points<Scalar>(rng, 300);
    plane.row(2).setConstant(Scalar(7));  // zero extent along z
    check_grid_knn<Scalar>(plane, 30, 12);
    Matrix3X<Scalar> lattice(3, 216);
    int c = 0;
    for (int gx = 0; gx < 6; ++gx)
      for (int gy = 0; gy < 6; ++gy)
        for (int gz = 0; gz < 6; ++gz) lattice.col(c++) << Scalar(gx), Scalar(gy), Scalar(gz);
    for (int k : {4, 7, 19, 27, 33}) check_grid_knn<Scalar>(lattice, k, 3);
    const Matrix3X<Scalar> same = Matrix3X<Scalar>::Constant(3, 40, Scalar(-2.5));
    check_grid_knn<Scalar>(same, 10, 12);
  }
  SECTION("clusters far apart and an outlier: blocks grow until the answer is proven") {
    Matrix3X<Scalar> clusters(3, 301);
    clusters.leftCols(150) = heatpose_test::random_points<Scalar>(rng, 150, 1.0);
    clusters.middleCols(150, 150) = heatpose_test::random_points<Scalar>(rng, 150, 1.0);
    clusters.middleCols(150, 150).row(0).array() += Scalar(400);
    clusters.col(300) << Scalar(200), Scalar(-300), Scalar(90);  // alone: its neighbours are far
    for (int k : {1, 12, 30, 160}) check_grid_knn<Scalar>(clusters, k, 12);
    // Dense sheet with sparse borders (a surface sample's typical density contrast).
    Matrix3X<Scalar> sheet = heatpose_test::random_points<Scalar>(rng, 500, 20.0);
    sheet.leftCols(400).row(2) *= Scalar(0.01);
    check_grid_knn<Scalar>(sheet, 30, 12);
  }
  SECTION("usable: finite coordinates whose squared distances do not overflow") {
    Matrix3X<Scalar> p = heatpose_test::random_points<Scalar>(rng, 10);
    CHECK(heatpose::UniformGrid<Scalar>::usable(p));
    CHECK(heatpose::UniformGrid<Scalar>::usable(Matrix3X<Scalar>(3, 0)));
    p(1, 3) = std::numeric_limits<Scalar>::quiet_NaN();
    CHECK_FALSE(heatpose::UniformGrid<Scalar>::usable(p));
    p(1, 3) = std::numeric_limits<Scalar>::infinity();
    CHECK_FALSE(heatpose::UniformGrid<Scalar>::usable(p));
    p(1, 3) = std::numeric_limits<Scalar>::max() / Scalar(4);
    CHECK_FALSE(heatpose::UniformGrid<Scalar>::usable(p));
    const heatpose::UniformGrid<Scalar> empty{Matrix3X<Scalar>(3, 0)};
    CHECK(empty.size() == 0);
    CHECK(empty.k_nearest_cost() == 0.0);
    int visits = 0;
    empty.for_each_k_nearest(5, [&](Eigen::Index, const auto*, std::size_t) { ++visits; });
    CHECK(visits == 0);
  }
}

TEST_CASE("UniformGrid::k_nearest_cost tells a spread cloud from a heap of duplicates", "[spatial][grid]") {
  std::mt19937 rng(18);
  const Matrix3X<double> spread = heatpose_test::random_points<double>(rng, 4000);
  const heatpose::UniformGrid<double> good(spread);
  CHECK(good.k_nearest_cost() < 27.0 * 12 * 1.5);  // a 3x3x3 block of ~12-point cells
  CHECK(good.k_nearest_cost() > 12.0);
  Matrix3X<double> heap(3, 4000);
  heap.leftCols(3900).colwise() = Eigen::Vector3d(1, 2, 3);  // 3900 copies of one point
  heap.rightCols(100) = heatpose_test::random_points<double>(rng, 100);
  const heatpose::UniformGrid<double> bad(heap);
  CHECK(bad.k_nearest_cost() > 3000.0);  // the heap's queries scan the whole heap
}

TEMPLATE_TEST_CASE("UniformGrid::nearest_in_block is exact when it answers", "[spatial][grid]", float, double) {
  using Scalar = TestType;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  std::mt19937 rng(19);
  const Matrix3X<Scalar> p = heatpose_test::random_points<Scalar>(rng, 800);
  // Queries near the points, between them, outside the box and far away.
  Matrix3X<Scalar> queries(3, 400);
  queries.leftCols(200) = p.leftCols(200) + heatpose_test::random_points<Scalar>(rng, 200, 2.0);
  queries.middleCols(200, 100) = heatpose_test::random_points<Scalar>(rng, 100, 80.0);
  queries.rightCols(100) = heatpose_test::random_points<Scalar>(rng, 100, 2000.0);
  for (const int per_cell : {1, 2, 8}) {
    const heatpose::UniformGrid<Scalar> grid(p, per_cell);
    int answered = 0;
    for (Eigen::Index qi = 0; qi < queries.cols(); ++qi) {
      const Vector3 q = queries.col(qi);
      const auto all = brute_all<Scalar>(p, q);
      Scalar explicit_min = std::numeric_limits<Scalar>::infinity();
      for (Eigen::Index i = 0; i < p.cols(); ++i) {
        const Vector3 d = p.col(i) - q;
        explicit_min = std::min(explicit_min, (d.x() * d.x() + d.y() * d.y()) + d.z() * d.z());
      }
      for (const int radius : {1, 2, 3}) {
        Scalar d = -1;
        if (!grid.nearest_in_block(q, radius, d)) continue;
        ++answered;
        CHECK(d == explicit_min);
        CHECK(static_cast<double>(d) == Approx(static_cast<double>(all[0].squared_distance)).epsilon(1e-6));
      }
      Scalar d = -1;
      REQUIRE(grid.nearest_in_block(q, 1 << 20, d));  // a block over the whole grid always answers
      CHECK(d == explicit_min);
    }
    CHECK(answered > 300);  // most nearby queries are answered by small blocks
  }
  const heatpose::UniformGrid<Scalar> grid(p);
  Scalar d = 0;
  CHECK_FALSE(grid.nearest_in_block(Vector3(std::numeric_limits<Scalar>::quiet_NaN(), 0, 0), 1, d));
  const heatpose::UniformGrid<Scalar> empty{Matrix3X<Scalar>(3, 0)};
  CHECK_FALSE(empty.nearest_in_block(Vector3(0, 0, 0), 5, d));
}

TEMPLATE_TEST_CASE("UniformGrid stays exact far from the origin (cell faces known to a few ulps)", "[spatial][grid]",
                   float, double) {
  using Scalar = TestType;
  std::mt19937 rng(20);
  // A small cloud at a large offset: coordinates of ~1e4 with a spacing of ~0.05, so the
  // rounding of (p - lo) / h and of the faces is a visible fraction of a cell in float.
  Matrix3X<Scalar> p = heatpose_test::random_points<Scalar>(rng, 600, 1.0);
  p.row(0).array() += Scalar(12345.678);
  p.row(1).array() -= Scalar(9876.5);
  p.row(2).array() += Scalar(4321.0);
  for (const int per_cell : {1, 3, 12}) check_grid_knn<Scalar>(p, 20, per_cell);
  const heatpose::UniformGrid<Scalar> grid(p, 1);
  for (Eigen::Index i = 0; i < 200; ++i) {
    const Eigen::Matrix<Scalar, 3, 1> q = p.col(i) + heatpose_test::random_points<Scalar>(rng, 1, 0.3).col(0);
    Scalar best = std::numeric_limits<Scalar>::infinity();
    for (Eigen::Index j = 0; j < p.cols(); ++j) {
      const Eigen::Matrix<Scalar, 3, 1> d = p.col(j) - q;
      best = std::min(best, (d.x() * d.x() + d.y() * d.y()) + d.z() * d.z());
    }
    for (const int radius : {1, 2, 4}) {
      Scalar d = -1;
      if (grid.nearest_in_block(q, radius, d)) CHECK(d == best);
    }
  }
}

TEST_CASE("UniformGrid over points usable() rejects is empty, not undefined", "[spatial][grid]") {
  std::mt19937 rng(21);
  Matrix3X<double> p = heatpose_test::random_points<double>(rng, 50);
  p(2, 7) = std::numeric_limits<double>::quiet_NaN();
  const Eigen::MatrixXd two_rows = Eigen::MatrixXd::Ones(2, 10);
  Matrix3X<double> huge = heatpose_test::random_points<double>(rng, 10);
  huge(0, 3) = 1e200;
  std::vector<heatpose::UniformGrid<double>> grids;
  grids.emplace_back(p);
  grids.emplace_back(two_rows);
  grids.emplace_back(huge);
  for (const heatpose::UniformGrid<double>& grid : grids) {
    CHECK(grid.size() == 0);
    int visits = 0;
    grid.for_each_k_nearest(3, [&](Eigen::Index, const auto*, std::size_t) { ++visits; });
    CHECK(visits == 0);
    double d = 0;
    CHECK_FALSE(grid.nearest_in_block(Eigen::Vector3d(0, 0, 0), 3, d));
  }
}
