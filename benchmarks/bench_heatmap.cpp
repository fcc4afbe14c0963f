// Heatmap decode and render, against the memory lower bound measured in the same run:
// decode vs one plain pass that reads (and converts) the whole tensor, render vs a memset
// of the output; decode of 50 all-zero maps (a ReLU head's hidden keypoints: Flat) and of 50
// signed maps (an MSE head). Then an accuracy table of every decoder on clean,
// sigma-mismatched, noisy, half-precision and signed maps (mean / p95 error in heatmap px).
//
//   bench_heatmap --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <heatpose/heatmap/codec.hpp>
#include <heatpose/heatmap/decode.hpp>
#include <heatpose/heatmap/render.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "support/heatmap_support.hpp"

namespace {

using heatpose::Refinement;
using heatpose::TensorView;

constexpr int kKeypoints = 50;
constexpr int kSize = 64;
constexpr int kMaxBatch = 16;

struct Data {
  Eigen::Matrix2Xd truth_hm;        // kMaxBatch * kKeypoints positions
  std::vector<float> f32;           // [16, 50, 64, 64], noise 0.02
  std::vector<std::uint16_t> f16;   // the same in IEEE half
  std::vector<float> render_out;    // [50, 64, 64]
  std::vector<float> zero;          // [50, 64, 64] all zero (a ReLU head's hidden keypoints)
  std::vector<float> signed_maps;   // [50, 64, 64], noise 0.05 not clipped (an MSE head)
  Eigen::Matrix2Xf keypoints_crop;  // 2 x 50
};

const Data& data() {
  static const Data d = [] {
    Data out;
    std::mt19937 rng(2024);
    out.truth_hm = heatpose_test::random_heatmap_points(rng, kMaxBatch * kKeypoints, 2.0, kSize - 3.0);
    out.f32 = heatpose_test::gaussian_maps(out.truth_hm, kSize, kSize, 2.0, 0.02, rng);
    out.f16 = heatpose_test::to_float16_bits(out.f32);
    out.render_out.resize(static_cast<std::size_t>(kKeypoints * kSize * kSize));
    out.zero.assign(static_cast<std::size_t>(kKeypoints * kSize * kSize), 0.0f);
    out.signed_maps = heatpose_test::gaussian_maps(out.truth_hm.leftCols(kKeypoints), kSize, kSize, 2.0, 0.05, rng,
                                                   /*clip_negative=*/false);
    const heatpose::HeatmapCodecF codec;
    out.keypoints_crop.resize(2, kKeypoints);
    for (int k = 0; k < kKeypoints; ++k)
      out.keypoints_crop.col(k) = codec.heatmap_to_crop(out.truth_hm.col(k).cast<float>());
    return out;
  }();
  return d;
}

template <typename T>
TensorView<const T, 4> batch_view(int batch);
template <>
TensorView<const float, 4> batch_view<float>(int batch) {
  return TensorView<const float, 4>(data().f32.data(), {batch, kKeypoints, kSize, kSize});
}
template <>
TensorView<const heatpose::Float16, 4> batch_view<heatpose::Float16>(int batch) {
  return heatpose::float16_view<4>(data().f16.data(), {batch, kKeypoints, kSize, kSize},
                                   {kKeypoints * kSize * kSize, kSize * kSize, kSize, 1});
}

// The read-once lower bound: every element loaded once into 8 independent accumulators (so
// the adds do not serialise): floats as floats, 16-bit elements as raw integer words (no
// conversion at all: the strictest bound). Anything decode does beyond this is its own cost.
inline float read_once(const float* p, std::size_t n) {
  float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i + 8 <= n; i += 8)
    for (std::size_t l = 0; l < 8; ++l) acc[l] += p[i + l];
  float total = 0;
  for (const float a : acc) total += a;
  return total;
}
inline std::uint32_t read_once(const heatpose::Float16* p, std::size_t n) {
  std::uint32_t acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i + 8 <= n; i += 8)
    for (std::size_t l = 0; l < 8; ++l) acc[l] += p[i + l].bits;
  std::uint32_t total = 0;
  for (const std::uint32_t a : acc) total += a;
  return total;
}

template <typename T>
void BM_ReadOnce(benchmark::State& state, int batch) {
  const TensorView<const T, 4> view = batch_view<T>(batch);
  const std::size_t n = static_cast<std::size_t>(view.size());
  for (auto _ : state) {
    auto total = read_once(view.data(), n);
    benchmark::DoNotOptimize(total);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n * sizeof(T)));
}

template <typename T>
void BM_Decode(benchmark::State& state, int batch, Refinement refinement, bool portable = false) {
#if HEATPOSE_DETAIL_HEATMAP_F16C
  heatpose::detail::heatmap::f16c_override() = portable ? 0 : -1;  // f16-portable: the scan without F16C
#else
  (void)portable;
#endif
  const TensorView<const T, 4> view = batch_view<T>(batch);
  heatpose::HeatmapCodecF codec;
  heatpose::DecodeOptions<float> options;
  options.refinement = refinement;
  std::vector<heatpose::DecodedKeypoint<float>> out(static_cast<std::size_t>(batch * kKeypoints));  // reused
  for (auto _ : state) {
    const heatpose::Status status = heatpose::decode_heatmaps(codec, view, options, out.data());
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(static_cast<std::size_t>(view.size()) * sizeof(T)));
}

// 50 maps of one kind (all zero, or signed MSE-like maps), f32, default options (DARK).
void BM_DecodeMaps(benchmark::State& state, const std::vector<float>* maps) {
  const TensorView<const float, 3> view(maps->data(), {kKeypoints, kSize, kSize});
  const heatpose::HeatmapCodecF codec;
  const heatpose::DecodeOptions<float> options;
  std::vector<heatpose::DecodedKeypoint<float>> out(static_cast<std::size_t>(kKeypoints));
  for (auto _ : state) {
    const heatpose::Status status = heatpose::decode_heatmaps(codec, view, options, out.data());
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["valid"] = static_cast<double>(
      std::count_if(out.begin(), out.end(), [](const heatpose::DecodedKeypoint<float>& kp) { return kp.valid; }));
}

void BM_Memset(benchmark::State& state) {
  std::vector<float>& out = const_cast<std::vector<float>&>(data().render_out);
  for (auto _ : state) {
    std::memset(out.data(), 0, out.size() * sizeof(float));
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}

void BM_Render(benchmark::State& state) {
  std::vector<float>& out = const_cast<std::vector<float>&>(data().render_out);
  const heatpose::HeatmapCodecF codec;
  const TensorView<float, 3> view(out.data(), {kKeypoints, kSize, kSize});
  std::vector<heatpose::RenderedKeypoint<float>> results(kKeypoints);
  for (auto _ : state) {
    const heatpose::Status status =
        heatpose::render_heatmaps(codec, data().keypoints_crop, view, heatpose::HeatmapTargetOptions{}, results.data());
    benchmark::DoNotOptimize(status);
    benchmark::ClobberMemory();
  }
}

const char* const kRefinementNames[] = {"Argmax", "QuarterOffset", "Dark", "SoftArgmax"};

void register_benchmarks() {
  for (const int batch : {1, 16}) {
    const std::string suffix = "/batch:" + std::to_string(batch);
    benchmark::RegisterBenchmark(("ReadOnce/f32" + suffix).c_str(), BM_ReadOnce<float>, batch);
    benchmark::RegisterBenchmark(("ReadOnce/f16" + suffix).c_str(), BM_ReadOnce<heatpose::Float16>, batch);
    for (int r = 0; r < 4; ++r) {
      const std::string name = std::string(kRefinementNames[r]) + suffix;
      benchmark::RegisterBenchmark(("Decode/f32/" + name).c_str(), BM_Decode<float>, batch, static_cast<Refinement>(r),
                                   false);
      benchmark::RegisterBenchmark(("Decode/f16/" + name).c_str(), BM_Decode<heatpose::Float16>, batch,
                                   static_cast<Refinement>(r), false);
      benchmark::RegisterBenchmark(("Decode/f16-portable/" + name).c_str(), BM_Decode<heatpose::Float16>, batch,
                                   static_cast<Refinement>(r), true);
    }
  }
  benchmark::RegisterBenchmark("Decode/f32/Dark/all-zero/batch:1", BM_DecodeMaps, &data().zero);
  benchmark::RegisterBenchmark("Decode/f32/Dark/signed-noise-0.05/batch:1", BM_DecodeMaps, &data().signed_maps);
  benchmark::RegisterBenchmark("Memset/50x64x64", BM_Memset);
  benchmark::RegisterBenchmark("Render/50x64x64", BM_Render);
}

// Collects the medians (or the single run without repetitions) for the ratio table.
class CollectingReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> seconds;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      const bool single = run.run_type == Run::RT_Iteration && run.repetitions <= 1;
      if (median || single) seconds[run.run_name.str()] = run.GetAdjustedRealTime() * 1e-9;  // ns -> s
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

void print_ratios(const std::map<std::string, double>& s) {
  auto get = [&](const std::string& name) {
    const auto it = s.find(name);
    return it == s.end() ? -1.0 : it->second;
  };
  std::printf("\n## Time vs the memory lower bound (medians, same run)\n\n");
  std::printf("| case | time (us) | lower bound (us) | ratio |\n|---|---|---|---|\n");
  for (const int batch : {1, 16})
    for (const char* type : {"f32", "f16"})
      for (const char* r : kRefinementNames) {
        const std::string suffix = "/batch:" + std::to_string(batch);
        const double t = get(std::string("Decode/") + type + "/" + r + suffix);
        const double bound = get(std::string("ReadOnce/") + type + suffix);
        if (t < 0 || bound <= 0) continue;
        std::printf("| decode %s %s batch %d | %.1f | %.1f (read once) | %.2fx |\n", type, r, batch, t * 1e6,
                    bound * 1e6, t / bound);
      }
  // The fp16 goal: within 1.3x of the same maps in f32, at default compiler flags.
  std::printf(
      "\n| fp16 vs f32, same run | f16 (F16C when the CPU has it) | f16 portable | f32 | f16 / f32 "
      "|\n|---|---|---|---|---|\n");
  for (const int batch : {1, 16})
    for (const char* r : kRefinementNames) {
      const std::string suffix = std::string(r) + "/batch:" + std::to_string(batch);
      const double f16 = get("Decode/f16/" + suffix), portable = get("Decode/f16-portable/" + suffix),
                   f32 = get("Decode/f32/" + suffix);
      if (f16 < 0 || f32 <= 0) continue;
      std::printf("| %s | %.1f us | %.1f us | %.1f us | %.2fx |\n", suffix.c_str(), f16 * 1e6, portable * 1e6,
                  f32 * 1e6, f16 / f32);
    }
  const double render = get("Render/50x64x64"), memset = get("Memset/50x64x64");
  if (render > 0 && memset > 0)
    std::printf("| render 50x64x64 | %.1f | %.1f (memset) | %.2fx |\n", render * 1e6, memset * 1e6, render / memset);
}

// Accuracy of every decoder, in heatmap px, on 2000 keypoints per condition.
void print_accuracy() {
  std::mt19937 rng(77);
  const int n = 2000;
  const Eigen::Matrix2Xd truth = heatpose_test::random_heatmap_points(rng, n, 2.0, kSize - 3.0);
  heatpose::HeatmapCodecD codec;
  Eigen::Matrix2Xd crop(2, n);
  for (int k = 0; k < n; ++k) crop.col(k) = codec.heatmap_to_crop(truth.col(k));
  std::vector<float> rendered(static_cast<std::size_t>(n * kSize * kSize));
  (void)heatpose::render_heatmaps(codec, crop, TensorView<float, 3>(rendered.data(), {n, kSize, kSize}));
  struct Condition {
    std::string name;
    std::vector<float> maps;
    bool half = false;
  };
  std::vector<Condition> conditions;
  conditions.push_back({"clean (render_heatmaps)", rendered});
  conditions.push_back({"sigma 1.5 (trained 2)", heatpose_test::gaussian_maps(truth, kSize, kSize, 1.5, 0.0, rng)});
  conditions.push_back({"sigma 3 (trained 2)", heatpose_test::gaussian_maps(truth, kSize, kSize, 3.0, 0.0, rng)});
  conditions.push_back({"noise 0.02", heatpose_test::gaussian_maps(truth, kSize, kSize, 2.0, 0.02, rng)});
  conditions.push_back({"noise 0.05", heatpose_test::gaussian_maps(truth, kSize, kSize, 2.0, 0.05, rng)});
  conditions.push_back({"fp16 clean", rendered, true});
  conditions.push_back({"fp16 noise 0.02", conditions[3].maps, true});
  // Signed maps of an MSE-trained head (noise of 5% of the peak, not clipped: about half the
  // background < 0), decoded at the default options, and the same maps clipped at 0.
  std::vector<float> signed_gauss = heatpose_test::gaussian_maps(truth, kSize, kSize, 2.0, 0.05, rng, false);
  std::vector<float> signed_uniform = heatpose_test::gaussian_maps(truth, kSize, kSize, 2.0, 0.0, rng);
  std::uniform_real_distribution<double> uniform(-0.05, 0.05);
  for (float& v : signed_uniform) v = static_cast<float>(static_cast<double>(v) + uniform(rng));
  auto clipped = [](std::vector<float> m) {
    for (float& v : m) v = std::max(v, 0.0f);
    return m;
  };
  conditions.push_back({"signed, N(0, 0.05^2) (MSE head)", signed_gauss});
  conditions.push_back({"the same clipped at 0", clipped(signed_gauss)});
  conditions.push_back({"signed, U(-0.05, 0.05) (MSE head)", signed_uniform});
  conditions.push_back({"the same clipped at 0", clipped(signed_uniform)});
  std::printf("\n## Accuracy (heatmap px, %d keypoints per row, mean / p95; invalid count)\n\n", n);
  std::printf("| maps | Argmax | QuarterOffset | Dark | SoftArgmax |\n|---|---|---|---|---|\n");
  for (const Condition& c : conditions) {
    std::printf("| %s |", c.name.c_str());
    const std::vector<std::uint16_t> bits = heatpose_test::to_float16_bits(c.maps);
    for (int r = 0; r < 4; ++r) {
      heatpose::DecodeOptions<double> options;
      options.refinement = static_cast<Refinement>(r);
      const auto kps =
          c.half
              ? heatpose::decode_heatmaps(
                    codec, heatpose::float16_view<3>(bits.data(), {n, kSize, kSize}, {kSize * kSize, kSize, 1}),
                    options)
              : heatpose::decode_heatmaps(codec, TensorView<const float, 3>(c.maps.data(), {n, kSize, kSize}), options);
      std::vector<double> e;
      int invalid = 0;
      for (int k = 0; k < n; ++k) {
        const auto& kp = (*kps)[static_cast<std::size_t>(k)];
        if (!kp.valid) {
          ++invalid;
          continue;
        }
        e.push_back((kp.xy_hm - truth.col(k)).norm());
      }
      std::sort(e.begin(), e.end());
      double mean = 0;
      for (const double v : e) mean += v;
      mean /= static_cast<double>(std::max<std::size_t>(1, e.size()));
      const double p95 = e.empty() ? 0.0 : e[e.size() * 95 / 100];
      if (invalid > 0)
        std::printf(" %.4f / %.4f (%d inv.) |", mean, p95, invalid);
      else
        std::printf(" %.4f / %.4f |", mean, p95);
    }
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  (void)data();
  register_benchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  CollectingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  print_ratios(reporter.seconds);
  print_accuracy();
  return 0;
}
