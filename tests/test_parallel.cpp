// Batches on threads (pipeline/parallel.hpp): the same numbers as the serial batch, for any
// thread count, and the same errors.
#include <catch2/catch.hpp>

#include <heatpose/pipeline/parallel.hpp>
#include <heatpose/synth/demo_setup.hpp>
#include <heatpose/synth/scene.hpp>

#include <atomic>
#include <cstring>
#include <random>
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
  for (const int threads : {1, 2, 3, 0, 64}) {
    const auto par = estimate_pose(view, b.crops, b.setup.camera, b.setup.keypoints, PipelineOptionsD{}, ParallelOptions{threads});
    REQUIRE(par.size() == serial.size());
    for (std::size_t i = 0; i < par.size(); ++i) {
      CAPTURE(threads, i);
      CHECK(static_cast<bool>(par[i]) == static_cast<bool>(serial[i]));
      for (int e = 0; e < 9; ++e) CHECK(same_bits(par[i].pose.R.data()[e], serial[i].pose.R.data()[e]));
      for (int e = 0; e < 3; ++e) CHECK(same_bits(par[i].pose.t[e], serial[i].pose.t[e]));
      CHECK(par[i].num_inliers == serial[i].num_inliers);
      CHECK(same_bits(par[i].quality, serial[i].quality));
      CHECK((par[i].inliers == serial[i].inliers).all());
      for (std::size_t j = 0; j < par[i].keypoints.size(); ++j) CHECK(par[i].keypoints[j].xy == serial[i].keypoints[j].xy);
    }
  }
  // Errors are those of the serial form.
  const std::vector<CropTransformD> fewer(b.crops.begin(), b.crops.begin() + 3);
  const auto bad = estimate_pose(view, fewer, b.setup.camera, b.setup.keypoints, PipelineOptionsD{}, ParallelOptions{2});
  REQUIRE(bad.size() == static_cast<std::size_t>(b.n));
  for (const auto& r : bad) CHECK_FALSE(r);
}

TEST_CASE("parallel decode_heatmaps equals the serial decode, any thread count", "[heatmap][parallel]") {
  const Batch& b = batch();
  const auto k = b.setup.keypoints.cols();
  const TensorView<const float, 4> view(b.maps.data(), {b.n, k, 64, 64});
  const auto serial = decode_heatmaps(b.setup.codec, view);
  REQUIRE(serial);
  for (const int threads : {1, 2, 5, 0}) {
    std::vector<DecodedKeypointD> out(static_cast<std::size_t>(b.n * k));
    REQUIRE(decode_heatmaps(b.setup.codec, view, DecodeOptionsD{}, out.data(), ParallelOptions{threads}));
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
