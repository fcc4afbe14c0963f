// The whole per-object geometry path: decode 50x64x64 heatmaps + RANSAC PnP + refinement,
// with the time of each stage, on synthetic frames of the demo object (simulated network:
// 1.5 crop-px noise, 15% outlier peaks, 10% spurious, 5% missing). Accuracy (ADD < 10% of
// the diameter, median rotation error) is reported beside the time. With OpenCV installed,
// the same decoded keypoints also go through cv::solvePnPRansac (the authors' call: 4 px,
// 100 iterations, confidence 0.99) single-threaded, and the ratio is printed.
#include <benchmark/benchmark.h>

#include <heatpose/heatpose.hpp>
#include <heatpose/pipeline/parallel.hpp>
#include <heatpose/synth.hpp>

#include <algorithm>
#include <map>
#include <random>
#include <vector>

#if defined(HEATPOSE_HAVE_OPENCV)
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#endif

using namespace heatpose;

namespace {

struct Dataset : synth::DemoSetup<double> {
  std::vector<synth::SyntheticFrame<double>> frames;

  Dataset() : synth::DemoSetup<double>(*synth::make_demo_setup<double>(50, 20000, 42)) {
    synth::SceneOptions<double> scene;
    scene.network.position_noise_px = 1.5;
    scene.network.outlier_rate = 0.15;
    scene.network.spurious_peak_rate = 0.1;
    scene.network.missing_rate = 0.05;
    scene.network.background_noise = 0.02;
    std::mt19937_64 rng(7);
    for (int i = 0; i < 32; ++i)
      frames.push_back(*synth::make_frame(mesh.vertices, mesh.faces, keypoints, camera, codec, scene, rng));
  }
};

const Dataset& data() {
  static const Dataset d;
  return d;
}

void report_accuracy(benchmark::State& state, const std::vector<double>& add, const std::vector<double>& rot) {
  const auto& d = data();
  const double ok =
      static_cast<double>(std::count_if(add.begin(), add.end(), [&](double e) { return e < 0.1 * d.diameter; }));
  state.counters["ADD<0.1d_%"] = 100.0 * ok / static_cast<double>(std::max<std::size_t>(1, add.size()));
  std::vector<double> r = rot;
  if (!r.empty()) {
    std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
    state.counters["med_rot_deg"] = r[r.size() / 2];
  }
}

void BM_Decode(benchmark::State& state) {
  const auto& d = data();
  const auto refinement = static_cast<Refinement>(state.range(0));
  DecodeOptions<double> options;
  options.refinement = refinement;
  std::vector<DecodedKeypoint<double>> out(50);
  std::size_t f = 0;
  for (auto _ : state) {
    const auto& frame = d.frames[f++ % d.frames.size()];
    const Status s = decode_heatmaps_to_image(d.codec, frame.heatmap_view(), frame.crop, options, out.data());
    benchmark::DoNotOptimize(out.data());
    if (!s) state.SkipWithError(s.error().message.c_str());
  }
}
BENCHMARK(BM_Decode)
    ->Arg(static_cast<int>(Refinement::Argmax))
    ->Arg(static_cast<int>(Refinement::Dark))
    ->ArgName("refinement");

// Batches of N detections ([N, 50, 64, 64]) on 1 or 2 threads (pipeline/parallel.hpp),
// started per call (pool:0) or a kept ThreadPool's (pool:1); the results are bit-identical
// to the serial batch (tests/test_parallel.cpp).
struct BatchData {
  std::vector<float> maps;
  std::vector<CropTransformD> crops;
};
const BatchData& batch_data(int n) {
  static std::map<int, BatchData> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  BatchData b;
  const auto& d = data();
  for (int i = 0; i < n; ++i) {
    const auto& f = d.frames[static_cast<std::size_t>(i) % d.frames.size()];
    b.maps.insert(b.maps.end(), f.heatmaps.begin(), f.heatmaps.end());
    b.crops.push_back(f.crop);
  }
  return cache.emplace(n, std::move(b)).first->second;
}
ThreadPool& bench_pool() {
  static ThreadPool pool(2);
  return pool;
}
ParallelOptions batch_parallel(const benchmark::State& state) {
  return ParallelOptions{static_cast<int>(state.range(1)), state.range(2) != 0 ? &bench_pool() : nullptr};
}

void BM_EstimatePoseBatch(benchmark::State& state) {
  const auto& d = data();
  const int n = static_cast<int>(state.range(0));
  const ParallelOptions parallel = batch_parallel(state);
  const BatchData& b = batch_data(n);
  const TensorView<const float, 4> view(b.maps.data(), {n, 50, 64, 64});
  int ok = 0;
  for (auto _ : state) {
    const auto results = estimate_pose(view, b.crops, d.camera, d.keypoints, PipelineOptions<double>(), parallel);
    ok = 0;
    for (const auto& r : results) ok += r ? 1 : 0;
    benchmark::DoNotOptimize(ok);
  }
  state.counters["us_per_detection"] = benchmark::Counter(
      static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["success_%"] = 100.0 * ok / n;
}
BENCHMARK(BM_EstimatePoseBatch)
    ->ArgsProduct({{8, 32}, {1, 2}, {0, 1}})
    ->ArgNames({"N", "threads", "pool"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

void BM_DecodeBatch(benchmark::State& state) {
  const auto& d = data();
  const int n = static_cast<int>(state.range(0));
  const ParallelOptions parallel = batch_parallel(state);
  const BatchData& b = batch_data(n);
  const TensorView<const float, 4> view(b.maps.data(), {n, 50, 64, 64});
  std::vector<DecodedKeypoint<double>> out(static_cast<std::size_t>(n) * 50);
  for (auto _ : state) {
    const Status s = decode_heatmaps(d.codec, view, DecodeOptions<double>(), out.data(), parallel);
    benchmark::DoNotOptimize(out.data());
    if (!s) state.SkipWithError(s.error().message.c_str());
  }
}
BENCHMARK(BM_DecodeBatch)
    ->ArgsProduct({{8, 32}, {1, 2}, {0, 1}})
    ->ArgNames({"N", "threads", "pool"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

void run_pipeline(benchmark::State& state, const PipelineOptions<double>& options, bool rgbd) {
  const auto& d = data();
  RgbdWorkspace<double> ws;
  std::vector<double> add, rot;
  double decode_us = 0, ransac_us = 0, depth_us = 0;
  std::size_t f = 0, calls = 0;
  for (auto _ : state) {
    const std::size_t i = f++ % d.frames.size();
    const auto& frame = d.frames[i];
    const auto est = rgbd ? estimate_pose(frame.heatmap_view(), frame.crop, d.camera, d.keypoints,
                                          frame.view.depth_view(), options, DepthOptions<double>{}, ws)
                          : estimate_pose(frame.heatmap_view(), frame.crop, d.camera, d.keypoints, options, ws.rgb);
    benchmark::DoNotOptimize(est.pose.t.data());
    decode_us += est.timings.decode_us;
    ransac_us += est.timings.ransac_us;
    depth_us += est.timings.depth_us;
    ++calls;
    if (f <= d.frames.size()) {
      add.push_back(est ? *add_error(d.mesh.vertices, est.pose, frame.cam_T_obj) : 1e30);
      if (est) rot.push_back(rotation_error_deg(est.pose, frame.cam_T_obj));
    }
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, calls));
  state.counters["decode_us"] = decode_us / n;
  state.counters["ransac+refine_us"] = ransac_us / n;
  if (rgbd) state.counters["depth_us"] = depth_us / n;
  report_accuracy(state, add, rot);
}

void BM_EstimatePose_Heatpose(benchmark::State& state) { run_pipeline(state, PipelineOptions<double>(), false); }
void BM_EstimatePose_HeatposeRgbd(benchmark::State& state) { run_pipeline(state, PipelineOptions<double>(), true); }
void BM_EstimatePose_PaperConfig(benchmark::State& state) {
  run_pipeline(state, PipelineOptions<double>::paper(), false);
}
BENCHMARK(BM_EstimatePose_Heatpose)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EstimatePose_HeatposeRgbd)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EstimatePose_PaperConfig)->Unit(benchmark::kMicrosecond);

#if defined(HEATPOSE_HAVE_OPENCV)
// Argmax-decoded keypoints (as the authors decoded them) -> cv::solvePnPRansac(4 px, 100, 0.99).
void BM_OpenCV_PaperConfig(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto& d = data();
  DecodeOptions<double> dec;
  dec.refinement = Refinement::Argmax;
  std::vector<DecodedKeypoint<double>> out(50);
  std::vector<double> add, rot;
  std::size_t f = 0;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << d.camera.fx, 0, d.camera.cx, 0, d.camera.fy, d.camera.cy, 0, 0, 1);
  for (auto _ : state) {
    const std::size_t i = f++ % d.frames.size();
    const auto& frame = d.frames[i];
    (void)decode_heatmaps_to_image(d.codec, frame.heatmap_view(), frame.crop, dec, out.data());
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (int k = 0; k < 50; ++k)
      if (out[static_cast<std::size_t>(k)].valid) {
        obj.emplace_back(d.keypoints(0, k), d.keypoints(1, k), d.keypoints(2, k));
        img.emplace_back(out[static_cast<std::size_t>(k)].xy.x(), out[static_cast<std::size_t>(k)].xy.y());
      }
    cv::Mat rvec, tvec;
    const bool ok =
        obj.size() >= 6 && cv::solvePnPRansac(obj, img, K, cv::noArray(), rvec, tvec, false, 100, 4.0, 0.99);
    if (f <= d.frames.size()) {
      if (ok) {
        cv::Mat R;
        cv::Rodrigues(rvec, R);
        PoseD pose;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) pose.R(r, c) = R.at<double>(r, c);
          pose.t(r) = tvec.at<double>(r);
        }
        add.push_back(*add_error(d.mesh.vertices, pose, frame.cam_T_obj));
        rot.push_back(rotation_error_deg(pose, frame.cam_T_obj));
      } else {
        add.push_back(1e30);
      }
    }
  }
  report_accuracy(state, add, rot);
}
BENCHMARK(BM_OpenCV_PaperConfig)->Unit(benchmark::kMicrosecond);
#endif

}  // namespace

BENCHMARK_MAIN();
