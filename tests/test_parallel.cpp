// Batches on threads (pipeline/parallel.hpp): the same numbers as the serial batch, for any
// thread count, and the same errors.
#include <catch2/catch.hpp>

#include <heatpose/pipeline/parallel.hpp>
#include <heatpose/synth/demo_setup.hpp>
#include <heatpose/synth/scene.hpp>

#include <atomic>
#include <chrono>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

using namespace heatpose;

namespace {

struct Batch {
  synth::DemoSetup<double> setup;
  std::vector<float> maps;  // [N, K, 64, 64]
  std::vector<CropTransformD> crops;
  int n = 0;
};

const Batch& batch() {
  static const Batch b = [] {
    Batch out{*synth::make_demo_setup<double>(20, 4000, 3), {}, {}, 13};
    synth::SceneOptions<double> scene;
    scene.network.outlier_rate = 0.2;
    std::mt19937_64 rng(9);
    const auto k = out.setup.keypoints.cols();
    for (int i = 0; i < out.n; ++i) {
      const auto f = synth::make_frame(out.setup.mesh.vertices, out.setup.mesh.faces, out.setup.keypoints,
                                       out.setup.camera, out.setup.codec, scene, rng);
      REQUIRE(f);
      out.maps.insert(out.maps.end(), f->heatmaps.begin(), f->heatmaps.begin() + k * 64 * 64);
      out.crops.push_back(f->crop);
    }
    return out;
  }();
  return b;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("parallel estimate_pose equals the serial batch bit for bit, any thread count", "[pipeline][parallel]") {
  const Batch& b = batch();
  const auto k = b.setup.keypoints.cols();
  const TensorView<const float, 4> view(b.maps.data(), {b.n, k, 64, 64});
  const auto serial = estimate_pose(view, b.crops, b.setup.camera, b.setup.keypoints, PipelineOptionsD{});
  REQUIRE(serial.size() == static_cast<std::size_t>(b.n));
  int successes = 0;
  for (const auto& r : serial) successes += r ? 1 : 0;
  CHECK(successes >= b.n - 1);
  ThreadPool pool(3);
  for (const ParallelOptions parallel :
       {ParallelOptions{1}, ParallelOptions{2}, ParallelOptions{3}, ParallelOptions{0}, ParallelOptions{64},
        ParallelOptions{0, &pool}, ParallelOptions{2, &pool}, ParallelOptions{0, &pool}}) {
    const int threads = parallel.threads;
    const bool pooled = parallel.pool != nullptr;
    const auto par = estimate_pose(view, b.crops, b.setup.camera, b.setup.keypoints, PipelineOptionsD{}, parallel);
    REQUIRE(par.size() == serial.size());
    for (std::size_t i = 0; i < par.size(); ++i) {
      CAPTURE(threads, pooled, i);
      CHECK(static_cast<bool>(par[i]) == static_cast<bool>(serial[i]));
      for (int e = 0; e < 9; ++e) CHECK(same_bits(par[i].pose.R.data()[e], serial[i].pose.R.data()[e]));
      for (int e = 0; e < 3; ++e) CHECK(same_bits(par[i].pose.t[e], serial[i].pose.t[e]));
      CHECK(par[i].num_inliers == serial[i].num_inliers);
      CHECK(same_bits(par[i].quality, serial[i].quality));
      CHECK((par[i].inliers == serial[i].inliers).all());
      for (std::size_t j = 0; j < par[i].keypoints.size(); ++j)
        CHECK(par[i].keypoints[j].xy == serial[i].keypoints[j].xy);
    }
  }
  // Errors are those of the serial form.
  const std::vector<CropTransformD> fewer(b.crops.begin(), b.crops.begin() + 3);
  const auto bad =
      estimate_pose(view, fewer, b.setup.camera, b.setup.keypoints, PipelineOptionsD{}, ParallelOptions{2});
  REQUIRE(bad.size() == static_cast<std::size_t>(b.n));
  for (const auto& r : bad) CHECK_FALSE(r);
}

TEST_CASE("parallel decode_heatmaps equals the serial decode, any thread count", "[heatmap][parallel]") {
  const Batch& b = batch();
  const auto k = b.setup.keypoints.cols();
  const TensorView<const float, 4> view(b.maps.data(), {b.n, k, 64, 64});
  const auto serial = decode_heatmaps(b.setup.codec, view);
  REQUIRE(serial);
  ThreadPool pool(2);
  for (const ParallelOptions parallel : {ParallelOptions{1}, ParallelOptions{2}, ParallelOptions{5}, ParallelOptions{0},
                                         ParallelOptions{0, &pool}, ParallelOptions{5, &pool}}) {
    const int threads = parallel.threads;
    std::vector<DecodedKeypointD> out(static_cast<std::size_t>(b.n * k));
    REQUIRE(decode_heatmaps(b.setup.codec, view, DecodeOptionsD{}, out.data(), parallel));
    for (std::size_t i = 0; i < out.size(); ++i) {
      CAPTURE(threads, i);
      CHECK(out[i].xy == (*serial)[i].xy);
      CHECK(out[i].covariance == (*serial)[i].covariance);
      CHECK(out[i].reason == (*serial)[i].reason);
    }
  }
  CHECK_FALSE(decode_heatmaps(b.setup.codec, view, DecodeOptionsD{}, nullptr, ParallelOptions{2}));
  HeatmapCodecD wrong = b.setup.codec;
  wrong.heatmap_width = 32;
  std::vector<DecodedKeypointD> out(static_cast<std::size_t>(b.n * k));
  CHECK_FALSE(decode_heatmaps(wrong, view, DecodeOptionsD{}, out.data(), ParallelOptions{2}));
}

TEST_CASE("parallel_for visits [0, n) once each, thread ids in range", "[core][parallel]") {
  for (const std::ptrdiff_t n : {0, 1, 2, 7, 100}) {
    for (const int threads : {1, 2, 3, 8}) {
      const int t = detail::parallel_thread_count(threads, n);
      std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
      std::atomic<int> bad_thread{0};
      detail::parallel_for(n, threads, [&](int thread, std::ptrdiff_t i) {
        if (thread < 0 || thread >= t) ++bad_thread;
        ++hits[static_cast<std::size_t>(i)];
      });
      for (const auto& h : hits) CHECK(h.load() == 1);
      CHECK(bad_thread.load() == 0);
    }
  }
  CHECK(detail::parallel_thread_count(8, 3) == 3);
  CHECK(detail::parallel_thread_count(-1, 100) >= 1);
  CHECK(detail::parallel_thread_count(4, 0) == 1);
}

TEST_CASE("ThreadPool: every index once, thread ids within the job's threads, for repeated jobs", "[core][parallel]") {
  for (const int size : {1, 2, 4}) {
    ThreadPool pool(size);
    CHECK(pool.size() == size);
    for (int job = 0; job < 50; ++job) {
      const std::ptrdiff_t n = job % 9;
      const int max_threads = job % 4;  // 0: all
      const int t = detail::parallel_thread_count(max_threads, &pool, n);
      CHECK(t <= size);
      std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
      std::atomic<int> bad_thread{0};
      pool.parallel_for(n, max_threads, [&](int thread, std::ptrdiff_t i) {
        if (thread < 0 || thread >= t) ++bad_thread;
        ++hits[static_cast<std::size_t>(i)];
      });
      for (const auto& h : hits) CHECK(h.load() == 1);
      CHECK(bad_thread.load() == 0);
    }
  }
  ThreadPool defaulted;  // hardware_concurrency threads
  CHECK(defaulted.size() >= 1);
}

TEST_CASE("ThreadPool: a job started inside a job, or while another caller's job runs, runs serially",
          "[core][parallel]") {
  ThreadPool pool(2);
  std::atomic<int> inner_items{0}, inner_bad_thread{0};
  pool.parallel_for(6, 0, [&](int, std::ptrdiff_t) {
    pool.parallel_for(5, 0, [&](int thread, std::ptrdiff_t) {  // would deadlock if it waited
      if (thread != 0) ++inner_bad_thread;
      ++inner_items;
    });
  });
  CHECK(inner_items.load() == 30);
  CHECK(inner_bad_thread.load() == 0);

  // Two callers share the pool: both finish, every item of each exactly once.
  std::vector<std::atomic<int>> a(200), b(200);
  std::thread other([&] {
    for (int r = 0; r < 20; ++r)
      pool.parallel_for(10, 0, [&](int, std::ptrdiff_t i) { ++b[static_cast<std::size_t>(r * 10 + i)]; });
  });
  for (int r = 0; r < 20; ++r)
    pool.parallel_for(10, 0, [&](int, std::ptrdiff_t i) { ++a[static_cast<std::size_t>(r * 10 + i)]; });
  other.join();
  for (std::size_t i = 0; i < 200; ++i) {
    CHECK(a[i].load() == 1);
    CHECK(b[i].load() == 1);
  }
}

TEST_CASE("ThreadPool: workers asleep after a pause still take part; destroyed idle or right after a job",
          "[core][parallel]") {
  ThreadPool pool(2);
  for (int round = 0; round < 3; ++round) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));  // past the spin: the worker sleeps
    std::atomic<int> worker_items{0};
    // Items long enough that the caller cannot finish them all before the worker wakes.
    pool.parallel_for(8, 0, [&](int thread, std::ptrdiff_t) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (thread == 1) ++worker_items;
    });
    CHECK(worker_items.load() >= 1);
  }
  { ThreadPool idle(3); }
  {
    ThreadPool busy(3);
    std::atomic<int> items{0};
    busy.parallel_for(100, 0, [&](int, std::ptrdiff_t) { ++items; });
    CHECK(items.load() == 100);
  }
}
