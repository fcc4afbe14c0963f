// EPnP, P3P and LM pose refinement: exact recovery, least-squares optimality, failures.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <heatpose/refine/refine_pose.hpp>
#include <heatpose/solvers/epnp.hpp>
#include <heatpose/solvers/p3p.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "support/test_support.hpp"

using namespace heatpose;
using heatpose_test::rotation_error_deg;
using heatpose_test::tol;

namespace {

template <typename Scalar>
Eigen::Matrix<Scalar, 2, Eigen::Dynamic> project(const PinholeCamera<Scalar>& cam, const Pose<Scalar>& pose,
                                                 const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& p) {
  return cam.project(pose.apply(p));
}

/// Cost of refine_pose's objective (trivial loss, unit weights), in double.
double reprojection_cost(const PinholeCamera<double>& cam, const Pose<double>& pose, const Eigen::Matrix3Xd& p,
                         const Eigen::Matrix2Xd& uv) {
  return 0.5 * (cam.project(pose.apply(p)) - uv).squaredNorm();
}

/// Central-difference gradient of the cost over the 6 pose parameters (exp(w) R, t + dt).
Eigen::Matrix<double, 6, 1> numeric_gradient(const PinholeCamera<double>& cam, const Pose<double>& pose,
                                             const Eigen::Matrix3Xd& p, const Eigen::Matrix2Xd& uv) {
  Eigen::Matrix<double, 6, 1> g;
  for (int k = 0; k < 6; ++k) {
    const double h = k < 3 ? 1e-6 : 1e-4;
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    d(k) = h;
    const double cp = reprojection_cost(cam, detail::refine::retract(pose, d, Eigen::Vector3d::Zero()), p, uv);
    const double cm = reprojection_cost(cam, detail::refine::retract(pose, -d, Eigen::Vector3d::Zero()), p, uv);
    g(k) = (cp - cm) / (2 * h);
  }
  return g;
}

}  // namespace

TEMPLATE_TEST_CASE("epnp: exact recovery on noise-free data", "[pnp][epnp]", float, double) {
  using S = TestType;
  std::mt19937_64 rng(7);
  const auto cam = linemod_camera<S>();
  for (int n : {4, 5, 6, 8, 20, 100, 1000}) {
    for (int shape = 0; shape < 3; ++shape) {  // general, planar, near-planar (1% thick)
      const int trials = n >= 1000 ? 3 : 20;
      for (int trial = 0; trial < trials; ++trial) {
        Eigen::Matrix<S, 3, Eigen::Dynamic> p = heatpose_test::random_points<S>(rng, n);
        if (shape == 1) p.row(2).setZero();
        if (shape == 2) p.row(2) *= S(0.01);
        const Pose<S> truth = heatpose_test::random_pose<S>(rng);
        const auto uv = project(cam, truth, p);
        const auto r = epnp(p, uv, cam);
        INFO("n = " << n << " shape = " << shape << " trial = " << trial);
        REQUIRE(r);
        // n <= 5 on a 1%-thin object goes through P3P on the widest triple, whose depth
        // equations are less well conditioned there: ~1e-5 relative instead of 1e-8.
        const double loose = (n <= 5 && shape == 2) ? 100.0 : 1.0;
        CHECK((r->R - truth.R).norm() < loose * tol<S>(1e-6, 2e-3));
        CHECK((r->t - truth.t).norm() < loose * tol<S>(1e-5, 1.0) * truth.t.norm() / 100);
      }
    }
  }
}

TEST_CASE("epnp: arbitrary rigid transforms of the object frame give the same pose", "[pnp][epnp]") {
  std::mt19937_64 rng(11);
  const auto cam = linemod_camera<double>();
  const Eigen::Matrix3Xd p = heatpose_test::random_points<double>(rng, 12);
  const PoseD truth = heatpose_test::random_pose<double>(rng);
  const Eigen::Matrix2Xd uv = cam.project(truth.apply(p));
  const PoseD shift = PoseD::from_axis_angle(Eigen::Vector3d(0.3, -1.0, 2.0), Eigen::Vector3d(500, -300, 40));
  const auto a = epnp(p, uv, cam);
  const auto b = epnp(shift.apply(p), uv, cam);  // b = truth * shift^-1
  REQUIRE(a);
  REQUIRE(b);
  CHECK(((*b * shift).R - a->R).norm() < 1e-8);
  CHECK(((*b * shift).t - a->t).norm() < 1e-6);
}

TEST_CASE("epnp: refined result is the least-squares optimum under noise", "[pnp][epnp][refine]") {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  const auto cam = linemod_camera<double>();
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Matrix3Xd p = heatpose_test::random_points<double>(rng, 50);
    const PoseD truth = heatpose_test::random_pose<double>(rng);
    Eigen::Matrix2Xd uv = cam.project(truth.apply(p));
    for (Eigen::Index i = 0; i < uv.size(); ++i) uv.data()[i] += noise(rng);
    const auto plain = epnp(p, uv, cam);
    EpnpOptions<double> opt;
    opt.refine_iterations = 10;
    const auto polished = epnp(p, uv, cam, opt);
    REQUIRE(plain);
    REQUIRE(polished);
    CHECK(rotation_error_deg<double>(plain->R, truth.R) < 5.0);
    // First-order optimality and no worse than the truth or plain EPnP.
    const double c = reprojection_cost(cam, *polished, p, uv);
    CHECK(c <= reprojection_cost(cam, *plain, p, uv) + 1e-9);
    CHECK(c <= reprojection_cost(cam, truth, p, uv) + 1e-9);
    const auto g = numeric_gradient(cam, *polished, p, uv);
    CHECK(g.head<3>().norm() < 1e-2 * (1 + c));
    CHECK(g.tail<3>().norm() < 1e-3 * (1 + c));
  }
}

TEST_CASE("epnp: degenerate input fails with a message, never NaN", "[pnp][epnp][errors]") {
  const auto cam = linemod_camera<double>();
  Eigen::Matrix3Xd p(3, 6);
  p << 0, 10, 20, 30, 40, 50, 0, 5, 10, 15, 20, 25, 0, 1, 2, 3, 4, 5;  // collinear
  const PoseD truth(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 800));
  Eigen::Matrix2Xd uv = cam.project(truth.apply(p));
  auto r = epnp(p, uv, cam);
  REQUIRE_FALSE(r);
  CHECK(r.error().code == ErrorCode::Degenerate);
  CHECK(r.error().message.find("collinear") != std::string::npos);

  Eigen::Matrix3Xd same = Eigen::Matrix3Xd::Constant(3, 5, 7.0);
  r = epnp(same, cam.project(truth.apply(same)), cam);
  REQUIRE_FALSE(r);
  CHECK(r.error().message.find("coincident") != std::string::npos);

  Eigen::Matrix3Xd q = heatpose_test::random_points<double>(*std::make_unique<std::mt19937_64>(1), 6);
  Eigen::Matrix2Xd uq = cam.project(truth.apply(q));
  uq(1, 3) = std::numeric_limits<double>::quiet_NaN();
  r = epnp(q, uq, cam);
  REQUIRE_FALSE(r);
  CHECK(r.error().code == ErrorCode::InvalidArgument);
  CHECK(r.error().message.find("image point 3") != std::string::npos);

  r = epnp(q.leftCols(3), cam.project(truth.apply(q.leftCols(3))), cam);
  REQUIRE_FALSE(r);
  CHECK(r.error().message.find("at least 4") != std::string::npos);

  PinholeCameraD bad = cam;
  bad.fx = 0;
  r = epnp(q, cam.project(truth.apply(q)), bad);
  REQUIRE_FALSE(r);
  CHECK(r.error().code == ErrorCode::InvalidArgument);

  // All image points identical: no finite pose or a pose, but never NaN.
  Eigen::Matrix2Xd flat = Eigen::Matrix2Xd::Constant(2, 6, 300.0);
  r = epnp(q, flat, cam);
  if (r) CHECK(r->is_finite());
}

TEMPLATE_TEST_CASE("p3p: one of the solutions is the truth; all satisfy the constraints", "[pnp][p3p]", float, double) {
  using S = TestType;
  std::mt19937_64 rng(5);
  const auto cam = linemod_camera<S>();
  int found = 0;
  const int trials = 200;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::Matrix<S, 3, Eigen::Dynamic> p = heatpose_test::random_points<S>(rng, 3);
    const Pose<S> truth = heatpose_test::random_pose<S>(rng);
    const auto uv = project(cam, truth, p);
    const P3pSolutions<S> sols = p3p(p, uv, cam);
    REQUIRE(sols.size() <= 4);
    bool hit = false;
    for (const Pose<S>& s : sols) {
      // Every solution reprojects the three points exactly and is a rotation.
      CHECK((project(cam, s, p) - uv).norm() < tol<S>(1e-6, 0.2));
      CHECK((s.R.transpose() * s.R - Eigen::Matrix<S, 3, 3>::Identity()).norm() < tol<S>(1e-9, 1e-5));
      CHECK(s.R.determinant() > 0);
      hit = hit || ((s.R - truth.R).norm() < tol<S>(1e-6, 1e-3) && (s.t - truth.t).norm() < tol<S>(1e-4, 0.5));
    }
    found += hit ? 1 : 0;
  }
  CHECK(found >= trials - 1);  // near-degenerate draws may lose a root in float
}

namespace {

// Every real solution of the P3P depth equations, by brute force: for d0 on a fine grid (up to
// the largest d0 both pairs allow), the
// pairs (0, 1) and (0, 2) give d1 = m01 d0 +- sqrt(a01 - d0^2 (1 - m01^2)) and d2 likewise;
// each of the four sign branches leaves f(d0) = Q12(d1, d2) - a12, whose sign changes are
// bisected. Two roots within one grid step show no sign change: every local minimum of |f|
// between samples of one sign is searched for f's extremum, and bisected on both sides when
// that crosses zero. A tangential (double) root only touches zero; such scenes are skipped.
struct DepthScan {
  std::vector<std::array<double, 3>> roots;
  bool ambiguous = false;  // a near-tangential dip: the scene is skipped
};

DepthScan scan_p3p_depths(const Eigen::Vector3d x[3], const Eigen::Vector3d y[3]) {
  const double a01 = (x[0] - x[1]).squaredNorm(), a02 = (x[0] - x[2]).squaredNorm(), a12 = (x[1] - x[2]).squaredNorm();
  const double m01 = y[0].dot(y[1]), m02 = y[0].dot(y[2]), m12 = y[1].dot(y[2]);
  const double top = std::min(std::sqrt(a01 / (1 - m01 * m01)), std::sqrt(a02 / (1 - m02 * m02)));
  DepthScan out;
  for (int s1 = -1; s1 <= 1; s1 += 2)
    for (int s2 = -1; s2 <= 1; s2 += 2) {
      // f on the branch, or NaN where a depth is not real or not positive.
      const auto depths = [&](double d0, double& d1, double& d2) {
        const double r1 = a01 - d0 * d0 * (1 - m01 * m01), r2 = a02 - d0 * d0 * (1 - m02 * m02);
        d1 = m01 * d0 + s1 * std::sqrt(std::max(0.0, r1));
        d2 = m02 * d0 + s2 * std::sqrt(std::max(0.0, r2));
        return d1 > 0 && d2 > 0;
      };
      const auto f = [&](double d0) {
        double d1, d2;
        if (!depths(d0, d1, d2)) return std::numeric_limits<double>::quiet_NaN();
        return (d1 * d1 + d2 * d2 - 2 * m12 * d1 * d2 - a12) / a12;
      };
      // The grid: d0 = top sin(theta), theta uniform in [0, pi / 2], dense near d0 = top, where
      // a branch's square root folds (nearly parallel rays put roots within 1e-4 of it).
      const int steps = 20000;
      const auto grid_d0 = [&](int k) { return top * std::sin(1.5707963267948966 * k / steps); };
      std::vector<double> grid(steps + 1);
      for (int k = 0; k <= steps; ++k) grid[static_cast<std::size_t>(k)] = f(grid_d0(k));
      const auto at = [&](int k) { return grid[static_cast<std::size_t>(k)]; };
      const auto add_root = [&](double lo, double hi) {  // f changes sign on [lo, hi]
        double flo = f(lo);
        for (int it = 0; it < 200 && hi - lo > 1e-15 * top; ++it) {
          const double mid = 0.5 * (lo + hi), fm = f(mid);
          if ((fm < 0) == (flo < 0))
            lo = mid, flo = fm;
          else
            hi = mid;
        }
        const double d = 0.5 * (lo + hi);
        double d1, d2;
        depths(d, d1, d2);
        out.roots.push_back({d, d1, d2});
      };
      for (int k = 1; k <= steps; ++k) {
        const double d_prev = grid_d0(k - 1), d_k = grid_d0(k);
        if (std::isfinite(at(k - 1)) && std::isfinite(at(k)) && (at(k - 1) < 0) != (at(k) < 0)) add_root(d_prev, d_k);
        // Two roots closer than the grid (or a double one) leave a local minimum of |f| between
        // samples of one sign: golden-section search for f's extremum there; if it crosses zero,
        // a root lies on each side of it; if it only touches zero, the scene is ambiguous.
        if (k + 1 <= steps && std::isfinite(at(k - 1)) && std::isfinite(at(k)) && std::isfinite(at(k + 1)) &&
            (at(k - 1) < 0) == (at(k) < 0) && (at(k) < 0) == (at(k + 1) < 0) && std::abs(at(k)) < std::abs(at(k - 1)) &&
            std::abs(at(k)) < std::abs(at(k + 1))) {
          const double sign = at(k) < 0 ? -1.0 : 1.0;
          double lo = d_prev, hi = grid_d0(k + 1);
          const double golden = 0.6180339887498949;
          for (int it = 0; it < 120; ++it) {  // minimise sign * f on [lo, hi]
            const double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
            if (sign * f(a) < sign * f(b))
              hi = b;
            else
              lo = a;
          }
          const double d_ext = 0.5 * (lo + hi), f_ext = f(d_ext);
          if (std::isfinite(f_ext) && (f_ext < 0) != (sign < 0)) {
            add_root(d_prev, d_ext);
            add_root(d_ext, grid_d0(k + 1));
          } else if (!(std::abs(f_ext) > 1e-9)) {
            out.ambiguous = true;
          }
        }
      }
    }
  return out;
}

// The depths of a pose's three points along their rays.
std::array<double, 3> pose_depths(const heatpose::Pose<double>& pose, const Eigen::Vector3d x[3]) {
  return {(pose.R * x[0] + pose.t).norm(), (pose.R * x[1] + pose.t).norm(), (pose.R * x[2] + pose.t).norm()};
}

}  // namespace

TEST_CASE("p3p_ding and p3p_lambda_twist find every real solution of the depth equations", "[pnp][p3p]") {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(-1, 1);
  int scenes = 0, solutions = 0, skipped = 0;
  for (int trial = 0; trial < 400; ++trial) {
    // Generic scenes, then harder ones: a thin (near-collinear) triangle, a far small
    // object (nearly parallel rays), a wide field of view.
    const int kind = trial % 4;
    Eigen::Vector3d x[3], y[3];
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    const double depth = kind == 2 ? 20.0 : 1.0, spread = kind == 3 ? 1.5 : 0.3;
    const Eigen::Vector3d t(spread * u(rng), spread * u(rng), depth + 0.3 * u(rng));
    for (int i = 0; i < 3; ++i) x[i] = Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng));
    if (kind == 1) x[2] = 0.5 * (x[0] + x[1]) + 1e-3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    bool in_front = true;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d c = R * x[i] + t;
      in_front = in_front && c.z() > 0.05;
      y[i] = c.normalized();
    }
    if (!in_front) continue;
    const DepthScan scan = scan_p3p_depths(x, y);
    if (scan.ambiguous) {
      ++skipped;
      continue;
    }
    ++scenes;
    solutions += static_cast<int>(scan.roots.size());
    for (const auto solver : {&heatpose::p3p_ding<>, &heatpose::p3p_lambda_twist<>}) {
      heatpose::Pose<double> poses[4];
      const int count = solver(x, y, poses);
      REQUIRE(count <= 4);
      // Each solution of the scan is found, and every pose found is one of them.
      std::vector<std::array<double, 3>> found;
      for (int k = 0; k < count; ++k) {
        CHECK((poses[k].R.transpose() * poses[k].R - Eigen::Matrix3d::Identity()).norm() < 1e-9);
        CHECK(poses[k].R.determinant() > 0);
        found.push_back(pose_depths(poses[k], x));
      }
      const auto near = [&](const std::array<double, 3>& a, const std::array<double, 3>& b) {
        double e = 0;
        for (std::size_t i = 0; i < 3; ++i) e = std::max(e, std::abs(a[i] - b[i]) / depth);
        return e < 1e-6;
      };
      for (const auto& root : scan.roots) {
        bool hit = false;
        for (const auto& f : found) hit = hit || near(f, root);
        CHECK(hit);
      }
      for (const auto& f : found) {
        bool hit = false;
        for (const auto& root : scan.roots) hit = hit || near(f, root);
        CHECK(hit);
      }
    }
  }
  // Enough scenes kept and enough solutions to mean something (about 2 per scene).
  CHECK(scenes >= 300);
  CHECK(solutions >= 500);
  CHECK(skipped <= 20);
}

TEST_CASE("p3p: collinear and non-finite input give no solution", "[pnp][p3p][errors]") {
  const auto cam = linemod_camera<double>();
  Eigen::Matrix3d p;
  p << 0, 10, 20, 0, 10, 20, 800, 800, 800;
  Eigen::Matrix<double, 2, 3> uv = cam.project(p);
  CHECK(p3p(p, uv, cam).empty());
  p(0, 1) = std::numeric_limits<double>::infinity();
  CHECK(p3p(p, uv, cam).empty());
}

TEMPLATE_TEST_CASE("refine_pose: converges to the truth from a perturbed start", "[pnp][refine]", float, double) {
  using S = TestType;
  std::mt19937_64 rng(9);
  const auto cam = linemod_camera<S>();
  const Eigen::Matrix<S, 3, Eigen::Dynamic> p = heatpose_test::random_points<S>(rng, 30);
  const Pose<S> truth = heatpose_test::random_pose<S>(rng);
  const auto uv = project(cam, truth, p);
  const Pose<S> start = Pose<S>::from_axis_angle(Eigen::Matrix<S, 3, 1>(S(0.05), S(-0.04), S(0.03))) *
                        Pose<S>(truth.R, truth.t + Eigen::Matrix<S, 3, 1>(S(10), S(-8), S(30)));
  const auto r = refine_pose(p, uv, cam, start);
  REQUIRE(r);
  CHECK(r->final_cost <= r->initial_cost);
  CHECK((r->pose.R - truth.R).norm() < tol<S>(1e-8, 1e-4));
  CHECK((r->pose.t - truth.t).norm() < tol<S>(1e-5, 0.05));
}

TEST_CASE("refine_pose: information matrices, weights, robust losses and depth terms", "[pnp][refine]") {
  std::mt19937_64 rng(21);
  const auto cam = linemod_camera<double>();
  const int n = 40;
  const Eigen::Matrix3Xd p = heatpose_test::random_points<double>(rng, n);
  const PoseD truth = heatpose_test::random_pose<double>(rng);
  Eigen::Matrix2Xd uv = cam.project(truth.apply(p));
  // Strong noise on u only, weak on v: the information-weighted optimum must beat the
  // unweighted one.
  std::normal_distribution<double> nu(0.0, 6.0), nv(0.0, 0.3);
  for (int i = 0; i < n; ++i) {
    uv(0, i) += nu(rng);
    uv(1, i) += nv(rng);
  }
  std::vector<Eigen::Matrix2d> info(n, Eigen::Vector2d(1.0 / 36.0, 1.0 / 0.09).asDiagonal());
  PointTerms<double> terms;
  terms.information = info.data();
  const auto plain = refine_pose(p, uv, cam, truth);
  const auto weighted = refine_pose(p, uv, cam, truth, {}, terms);
  REQUIRE(plain);
  REQUIRE(weighted);
  const double e_plain = rotation_error_deg<double>(plain->pose.R, truth.R) + (plain->pose.t - truth.t).norm() / 10;
  const double e_weighted =
      rotation_error_deg<double>(weighted->pose.R, truth.R) + (weighted->pose.t - truth.t).norm() / 10;
  CHECK(e_weighted < e_plain);

  // Outliers: a robust loss ignores them, least squares does not.
  Eigen::Matrix2Xd uo = cam.project(truth.apply(p));
  for (int i = 0; i < 8; ++i) uo.col(i) += Eigen::Vector2d(60.0 + i, -45.0);
  RefineOptions<double> cauchy;
  cauchy.loss = LossType::Cauchy;
  cauchy.loss_scale = 1.0;
  const auto robust = refine_pose(p, uo, cam, truth, cauchy);
  const auto ls = refine_pose(p, uo, cam, truth);
  REQUIRE(robust);
  REQUIRE(ls);
  CHECK(rotation_error_deg<double>(robust->pose.R, truth.R) < 0.05);
  CHECK(rotation_error_deg<double>(ls->pose.R, truth.R) > rotation_error_deg<double>(robust->pose.R, truth.R));
  // Zero weights on the outliers: exact.
  std::vector<double> w(n, 1.0);
  for (int i = 0; i < 8; ++i) w[static_cast<std::size_t>(i)] = 0.0;
  PointTerms<double> wt;
  wt.weights = w.data();
  const auto zeroed = refine_pose(p, uo, cam, PoseD::from_axis_angle(Eigen::Vector3d(0.02, 0, 0)) * truth, {}, wt);
  REQUIRE(zeroed);
  CHECK((zeroed->pose.R - truth.R).norm() < 1e-8);

  // Depth residuals alone (no usable image terms) determine the pose: RGB-D refinement.
  const Eigen::Matrix3Xd pc = truth.apply(p);
  std::vector<Eigen::Vector3d> depth(n);
  for (int i = 0; i < n; ++i) depth[static_cast<std::size_t>(i)] = pc.col(i);
  std::vector<double> zero(n, 0.0);
  PointTerms<double> dt;
  dt.weights = zero.data();
  dt.depth_points = depth.data();
  const auto from_depth =
      refine_pose(p, uv, cam, PoseD::from_axis_angle(Eigen::Vector3d(0.05, -0.02, 0.04)) * truth, {}, dt);
  REQUIRE(from_depth);
  CHECK((from_depth->pose.R - truth.R).norm() < 1e-7);
  CHECK((from_depth->pose.t - truth.t).norm() < 1e-4);

  // Bad terms are errors.
  std::vector<double> negative(n, 1.0);
  negative[5] = -1.0;
  PointTerms<double> bad;
  bad.weights = negative.data();
  const auto rb = refine_pose(p, uv, cam, truth, {}, bad);
  REQUIRE_FALSE(rb);
  CHECK(rb.error().message.find("weight 5") != std::string::npos);
  PoseD nan_pose = truth;
  nan_pose.t(0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(refine_pose(p, uv, cam, nan_pose));
}

TEST_CASE("robust losses: values and IRLS weights", "[pnp][refine]") {
  for (LossType type : {LossType::Trivial, LossType::Huber, LossType::Cauchy, LossType::Truncated}) {
    const RobustLoss loss{type, 2.0};
    CHECK(loss.cost(0.0) == Approx(0.0));
    CHECK(loss.weight(0.0) == Approx(1.0));
    for (double s : {0.5, 3.0, 10.0, 100.0}) {  // weight = d rho / ds (numeric)
      if (type == LossType::Truncated && std::abs(s - 4.0) < 1e-3) continue;
      const double h = 1e-6 * s;
      CHECK(loss.weight(s) == Approx((loss.cost(s + h) - loss.cost(s - h)) / (2 * h)).margin(1e-6));
      CHECK(loss.cost(s) <= s + 1e-12);
    }
  }
}

namespace {

// EPnP's null space as published (Lepetit et al. 2009): the NCP eigenvectors of the
// 3NCP x 3NCP matrix M^T M with the smallest eigenvalues, by Eigen's eigensolver. The
// library's reduced elimination must agree with it; this oracle lives here, not in include/.
struct PublishedEpnpNullSpace {
  template <int NCP>
  bool operator()(const detail::solver::EpnpMoments<NCP>& m, Eigen::Matrix<double, 3 * NCP, NCP>& nullv) const {
    Eigen::MatrixXd mtm(3 * NCP, 3 * NCP);
    for (int j = 0; j < NCP; ++j)
      for (int k = 0; k < NCP; ++k) {
        Eigen::Matrix3d b;
        b << m.s1(j, k), 0, -m.sx(j, k), 0, m.s1(j, k), -m.sy(j, k), -m.sx(j, k), -m.sy(j, k), m.sr(j, k);
        mtm.block<3, 3>(3 * j, 3 * k) = b;
      }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> full(mtm);
    if (full.info() != Eigen::Success) return false;
    nullv = full.eigenvectors().leftCols(NCP);
    return true;
  }
};

}  // namespace

TEST_CASE("epnp: the reduced null space agrees with the published 12x12 eigen-decomposition", "[pnp][epnp]") {
  // Oracle: PublishedEpnpNullSpace above, EPnP as published. Noise-free both are exact; with
  // noise they pick (nearly) the same pose and have the same accuracy.
  std::mt19937_64 rng(23);
  const auto cam = linemod_camera<double>();
  std::normal_distribution<double> noise(0.0, 2.0);
  double err_reduced = 0, err_full = 0;
  int trials = 0, same = 0;
  for (int n : {6, 8, 20, 50, 200}) {
    for (int planar = 0; planar < 2; ++planar) {
      for (int trial = 0; trial < 40; ++trial, ++trials) {
        Eigen::Matrix3Xd p = heatpose_test::random_points<double>(rng, n, 100.0);
        if (planar) p.row(2).setZero();
        const PoseD truth = heatpose_test::random_pose<double>(rng);
        Eigen::Matrix2Xd uv = cam.project(truth.apply(p));
        const Eigen::Matrix2Xd clean = detail::normalized_image_points(uv, cam);
        for (Eigen::Index i = 0; i < n; ++i) uv.col(i) += Eigen::Vector2d(noise(rng), noise(rng));
        const Eigen::Matrix2Xd xn = detail::normalized_image_points(uv, cam);
        PoseD a, b, ca, cb;
        REQUIRE(detail::solver::epnp(p.data(), clean.data(), n, 1e-3, ca, nullptr) ==
                detail::solver::EpnpFailure::None);
        REQUIRE(detail::solver::epnp(p.data(), clean.data(), n, 1e-3, cb, nullptr, PublishedEpnpNullSpace()) ==
                detail::solver::EpnpFailure::None);
        CHECK((ca.R - truth.R).norm() < 1e-6);
        CHECK((cb.R - truth.R).norm() < 1e-6);
        REQUIRE(detail::solver::epnp(p.data(), xn.data(), n, 1e-3, a, nullptr) == detail::solver::EpnpFailure::None);
        REQUIRE(detail::solver::epnp(p.data(), xn.data(), n, 1e-3, b, nullptr, PublishedEpnpNullSpace()) ==
                detail::solver::EpnpFailure::None);
        err_reduced += rotation_error_deg<double>(a.R, truth.R);
        err_full += rotation_error_deg<double>(b.R, truth.R);
        same += rotation_error_deg<double>(a.R, b.R) < 0.05 ? 1 : 0;
      }
    }
  }
  INFO("mean rotation error: reduced " << err_reduced / trials << " deg, full " << err_full / trials << " deg");
  CHECK(err_reduced <= 1.02 * err_full);
  CHECK(same >= trials * 9 / 10);
}

TEST_CASE("planar ambiguity: the mirror pose is a rotation, an involution and keeps the image", "[pnp][planar]") {
  std::mt19937_64 rng(31);
  const auto cam = linemod_camera<double>();
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix3Xd p = heatpose_test::random_points<double>(rng, 30, 100.0);
    p.row(2).setZero();
    // Far away, so weak perspective holds and the mirror image nearly coincides.
    const PoseD truth = heatpose_test::random_pose<double>(rng, 20000.0, 30000.0);
    const Eigen::Vector3d centroid = p.rowwise().mean();
    const PoseD mirror = detail::solver::planar_mirror(truth, Eigen::Vector3d::UnitZ(), centroid);
    CHECK((mirror.R.transpose() * mirror.R - Eigen::Matrix3d::Identity()).norm() < 1e-12);
    CHECK(mirror.R.determinant() == Approx(1.0).margin(1e-12));
    CHECK((mirror.apply(centroid) - truth.apply(centroid)).norm() < 1e-9 * truth.t.norm());
    const PoseD back = detail::solver::planar_mirror(mirror, Eigen::Vector3d::UnitZ(), centroid);
    CHECK((back.R - truth.R).norm() < 1e-12);
    CHECK((back.t - truth.t).norm() < 1e-9 * truth.t.norm());
    // The image moves by far less than the object's own extent (~3 px at this distance);
    // second-order in the object's depth relief, which weak perspective ignores.
    const double moved = (cam.project(mirror.apply(p)) - cam.project(truth.apply(p))).colwise().norm().maxCoeff();
    CHECK(moved < 0.2);
  }
}

TEST_CASE("epnp: planar scenes reach the maximum-likelihood pose of the two-fold ambiguity", "[pnp][planar]") {
  // Oracle: LM started at the truth. Whenever epnp's answer is far from the truth, its
  // reprojection error must be no higher than that of the optimum next to the truth, i.e.
  // the error lies in the data (the mirror pose fits better), not in the solver.
  std::mt19937_64 rng(37);
  const auto cam = linemod_camera<double>();
  std::normal_distribution<double> noise(0.0, 2.0);
  int wrong = 0, missed = 0, wrong_without = 0, missed_without = 0;
  const int trials = 200;
  for (int trial = 0; trial < trials; ++trial) {
    Eigen::Matrix3Xd p = heatpose_test::random_points<double>(rng, 50, 50.0);
    p.row(2).setZero();
    const PoseD truth = heatpose_test::random_pose<double>(rng);
    Eigen::Matrix2Xd uv = cam.project(truth.apply(p));
    for (Eigen::Index i = 0; i < uv.cols(); ++i) uv.col(i) += Eigen::Vector2d(noise(rng), noise(rng));
    const auto r = epnp(p, uv, cam);
    REQUIRE(r);
    EpnpOptions<double> plain;
    plain.resolve_planar_ambiguity = false;
    const auto without = epnp(p, uv, cam, plain);
    REQUIRE(without);
    const auto near_truth = refine_pose(p, uv, cam, truth);
    REQUIRE(near_truth);
    const bool far = rotation_error_deg<double>(r->R, truth.R) > 5.0;
    wrong += far ? 1 : 0;
    wrong_without += rotation_error_deg<double>(without->R, truth.R) > 5.0 ? 1 : 0;
    const double floor = reprojection_cost(cam, near_truth->pose, p, uv);
    const bool truth_basin_ok = rotation_error_deg<double>(near_truth->pose.R, truth.R) < 5.0;
    if (far && truth_basin_ok && reprojection_cost(cam, *r, p, uv) > 1.0001 * floor) ++missed;
    const auto polished = refine_pose(p, uv, cam, *without);
    REQUIRE(polished);
    if (rotation_error_deg<double>(without->R, truth.R) > 5.0 && truth_basin_ok &&
        polished->final_cost > 1.0001 * floor)
      ++missed_without;
  }
  // When both basins fit about equally well the lower one is the wrong one nearly as often as
  // not, so the share of wrong poses is the data's, not the solver's: the check only
  // guarantees that no better-fitting pose is left behind.
  INFO("wrong: " << wrong << " with the mirror check, " << wrong_without << " without, of " << trials
                 << "; stuck in the worse basin: " << missed << " with, " << missed_without << " without");
  CHECK(missed == 0);
  CHECK(missed_without > 0);  // the check has work to do on this data
  CHECK(wrong <= wrong_without + trials / 20);
}

TEST_CASE("refine_pose: converges in a few iterations from a 5 degree error at 1 m", "[pnp][refine]") {
  // Steps rotate about the points' centroid, so rotation and translation are decoupled.
  std::mt19937_64 rng(41);
  const auto cam = linemod_camera<double>();
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Matrix3Xd p = heatpose_test::random_points<double>(rng, 50, 100.0);
    const PoseD truth = heatpose_test::random_pose<double>(rng, 1000.0, 1200.0);
    Eigen::Matrix2Xd uv = cam.project(truth.apply(p));
    for (Eigen::Index i = 0; i < uv.cols(); ++i) uv.col(i) += Eigen::Vector2d(noise(rng), noise(rng));
    const Eigen::Vector3d axis = Eigen::Vector3d(noise(rng), noise(rng), noise(rng)).normalized();
    const double five_deg = 0.08726646259971647;
    PoseD start(Eigen::AngleAxisd(five_deg, axis).toRotationMatrix() * truth.R, truth.t);
    RefineOptions<double> opt;
    opt.max_iterations = 8;
    const auto r = refine_pose(p, uv, cam, start, opt);
    REQUIRE(r);
    CHECK(r->converged);
    CHECK(numeric_gradient(cam, r->pose, p, uv).norm() < 1e-3 * (1.0 + r->final_cost));
  }
}

TEST_CASE("epnp: 4 and 5 points are exact on thousands of random problems", "[pnp][epnp]") {
  // OpenCV's EPnP is unreliable here; ours takes P3P on the widest triple, disambiguated by
  // the remaining points, whenever that reprojects better.
  std::mt19937_64 rng(1234);
  const auto cam = linemod_camera<double>();
  for (int n : {4, 5}) {
    int inexact = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      const Eigen::Matrix3Xd p = heatpose_test::random_points<double>(rng, n, 100.0);
      const PoseD truth = heatpose_test::random_pose<double>(rng);
      const auto r = epnp(p, cam.project(truth.apply(p)), cam);
      inexact += (!r || (r->R - truth.R).norm() > 1e-6 || (r->t - truth.t).norm() > 1e-4 * truth.t.norm()) ? 1 : 0;
    }
    INFO("n = " << n);
    CHECK(inexact == 0);
  }
}
