// Allocation checks: the minimal solvers that run inside RANSAC's loop never touch the heap.
// Eigen's own allocations are caught with EIGEN_RUNTIME_NO_MALLOC (its check goes through
// eigen_assert, redefined here to count instead of abort); everything else with a counting
// global operator new.
#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<int> g_eigen_mallocs{0};
std::atomic<int> g_news{0};
}  // namespace

#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)                     \
  do {                                      \
    if (!(x)) g_eigen_mallocs.fetch_add(1); \
  } while (false)

#include <catch2/catch.hpp>

#include <heatpose/robust/pnp_ransac.hpp>

#include <random>

#include "support/test_support.hpp"

// Every unaligned form is replaced, so that whatever allocates with one of them (Catch uses
// new (std::nothrow)) frees through a matching one: AddressSanitizer checks the pairing.
namespace {
void* counted_malloc(std::size_t size) {
  g_news.fetch_add(1);
  return std::malloc(size == 0 ? 1 : size);
}
}  // namespace
void* operator new(std::size_t size) {
  if (void* p = counted_malloc(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  if (void* p = counted_malloc(size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted_malloc(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return counted_malloc(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

using namespace heatpose;

namespace {

/// Heap allocations (Eigen's and operator new's) made by `f`.
template <typename F>
int allocations_in(F&& f) {
  const int eigen_before = g_eigen_mallocs.load(), new_before = g_news.load();
  Eigen::internal::set_is_malloc_allowed(false);
  f();
  Eigen::internal::set_is_malloc_allowed(true);
  return (g_eigen_mallocs.load() - eigen_before) + (g_news.load() - new_before);
}

}  // namespace

TEST_CASE("allocation check: the counters see allocations", "[alloc]") {
  // The check itself must be able to fail.
  CHECK(allocations_in([] {
          Eigen::MatrixXd m(7, 7);
          m.setZero();
        }) >= 1);
  // Through volatile pointers: a new-expression may legally be elided by the optimiser.
  void* (*volatile allocate)(std::size_t) = static_cast<void* (*)(std::size_t)>(&::operator new);
  void (*volatile release)(void*) noexcept = static_cast<void (*)(void*) noexcept>(&::operator delete);
  CHECK(allocations_in([&] { release(allocate(16)); }) == 1);
}

TEST_CASE("allocation check: EPnP and P3P hypotheses allocate nothing", "[alloc][pnp]") {
  std::mt19937_64 rng(3);
  const auto cam = linemod_camera<double>();
  for (int n : {4, 5, 6, 50}) {
    for (int planar = 0; planar < 2; ++planar) {
      Eigen::Matrix3Xd p = heatpose_test::random_points<double>(rng, n, 100.0);
      if (planar) p.row(2).setZero();
      const PoseD truth = heatpose_test::random_pose<double>(rng);
      const Eigen::Matrix2Xd xn = detail::normalized_image_points(cam.project(truth.apply(p)), cam);
      PoseD out;
      detail::solver::EpnpFailure f = detail::solver::EpnpFailure::TooFew;
      INFO("n = " << n << " planar = " << planar);
      CHECK(allocations_in([&] { f = detail::solver::epnp(p.data(), xn.data(), n, 1e-3, out); }) == 0);
      CHECK(f == detail::solver::EpnpFailure::None);
      CHECK((out.R - truth.R).norm() < 1e-5);
    }
  }
  // The RANSAC estimator's minimal solve, both solvers.
  const Eigen::Matrix3Xd p = heatpose_test::random_points<double>(rng, 20, 100.0);
  const PoseD truth = heatpose_test::random_pose<double>(rng);
  const Eigen::Matrix2Xd uv = cam.project(truth.apply(p));
  const Eigen::Matrix2Xd xn = detail::normalized_image_points(uv, cam);
  Eigen::Matrix3Xd bearings(3, 20);
  for (int i = 0; i < 20; ++i) bearings.col(i) = Eigen::Vector3d(xn(0, i), xn(1, i), 1.0).normalized();
  AbsolutePoseEstimator est;
  est.problem = RefineProblem::reprojection(p.data(), uv.data(), 20, cam);
  est.xn = xn.data();
  est.bearings = bearings.data();
  const int sample[5] = {0, 3, 7, 11, 19};
  PoseD models[AbsolutePoseEstimator::kMaxModels];
  for (int use_p3p = 0; use_p3p < 2; ++use_p3p) {
    est.minimal_size = use_p3p ? 3 : 5;  // 3 = P3P, 5 = EPnP
    int count = 0;
    CHECK(allocations_in([&] { count = est.solve_minimal(sample, models); }) == 0);
    REQUIRE(count >= 1);
    double best = 1e300;
    for (int k = 0; k < count; ++k) best = std::min(best, (models[k].R - truth.R).norm());
    CHECK(best < 1e-6);
  }
}
