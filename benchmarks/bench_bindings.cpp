// The C++ side of the Python per-call overhead table (issue 29): estimate_pose,
// decode_heatmaps and render_heatmaps on the inputs python/benchmarks/bench_python.py wrote
// (one detection and a batch of 16), called as the bindings call them (python/src/bind_pose.cpp,
// bind_heatmap.cpp: the same overloads, default options with the inputs' codec, one thread,
// a fresh PipelineWorkspace per single estimate_pose), so that Python's time minus this one is
// what the binding adds: argument conversion, result conversion, dispatch.
//
//   PYTHONPATH=build/python /usr/bin/python3 python/benchmarks/bench_python.py --overhead-only
//       (writes the inputs, runs this program per row and prints the table), or by hand:
//   PYTHONPATH=build/python /usr/bin/python3 python/benchmarks/bench_python.py --write-inputs DIR
//   build/release/benchmarks/bench_bindings --inputs=DIR --benchmark_repetitions=7
//
// DIR/inputs.txt (text; every number as Python's repr, so it reads back exactly):
//   heatpose-bench-bindings 1
//   codec <input_width> <input_height> <heatmap_width> <heatmap_height> <sigma> <truncation> <pixel_area|corner>
//   camera <fx> <fy> <cx> <cy>
//   sizes <N detections> <K keypoints>
//   keypoints_3d   then K rows of x y z (object frame, mm)
//   boxes          then N rows of x y w h (image px)
//   keypoints_crop then N K rows of x y (crop px; detection n's keypoint k in row n K + k)
//   maps <file>    raw float32 [N, K, H, W], C order, little-endian, next to inputs.txt
// Without --inputs the program says how to make them and exits with 2.
#include <benchmark/benchmark.h>

#include <heatpose/core/camera.hpp>
#include <heatpose/core/crop.hpp>
#include <heatpose/heatmap/codec.hpp>
#include <heatpose/heatmap/decode.hpp>
#include <heatpose/heatmap/render.hpp>
#include <heatpose/pipeline/estimate_pose.hpp>
#include <heatpose/pipeline/parallel.hpp>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace hp = heatpose;

struct Inputs {
  hp::HeatmapCodecD codec;
  hp::PinholeCamera<double> camera;
  int detections = 0, keypoints = 0;
  Eigen::Matrix3Xd keypoints_3d;
  std::vector<hp::Box<double>> boxes;
  Eigen::Matrix2Xd keypoints_crop;  // 2 x (N K)
  std::vector<float> maps;          // [N, K, H, W]
};

Inputs g_inputs;

void expect(std::ifstream& in, const char* word) {
  std::string got;
  if (!(in >> got) || got != word) throw std::runtime_error(std::string("expected '") + word + "', got '" + got + "'");
}

double number(std::ifstream& in) {
  std::string token;
  if (!(in >> token)) throw std::runtime_error("unexpected end of file");
  std::size_t used = 0;
  const double v = std::stod(token, &used);
  if (used != token.size()) throw std::runtime_error("not a number: '" + token + "'");
  return v;
}

int integer(std::ifstream& in) {
  const double v = number(in);
  if (v != static_cast<double>(static_cast<int>(v))) throw std::runtime_error("not an integer");
  return static_cast<int>(v);
}

Inputs read_inputs(const std::string& dir) {
  std::ifstream in(dir + "/inputs.txt");
  if (!in) throw std::runtime_error("cannot open " + dir + "/inputs.txt");
  Inputs d;
  expect(in, "heatpose-bench-bindings");
  if (integer(in) != 1) throw std::runtime_error("unknown inputs version");
  expect(in, "codec");
  d.codec.input_width = integer(in);
  d.codec.input_height = integer(in);
  d.codec.heatmap_width = integer(in);
  d.codec.heatmap_height = integer(in);
  d.codec.sigma = number(in);
  d.codec.truncation = number(in);
  std::string alignment;
  in >> alignment;
  if (alignment != "pixel_area" && alignment != "corner") throw std::runtime_error("bad alignment " + alignment);
  d.codec.alignment = alignment == "corner" ? hp::Alignment::Corner : hp::Alignment::PixelArea;
  if (const hp::Status s = d.codec.validate(); !s) throw std::runtime_error(s.error().message);
  expect(in, "camera");
  d.camera.fx = number(in);
  d.camera.fy = number(in);
  d.camera.cx = number(in);
  d.camera.cy = number(in);
  expect(in, "sizes");
  d.detections = integer(in);
  d.keypoints = integer(in);
  if (d.detections < 16 || d.keypoints < 4) throw std::runtime_error("need >= 16 detections and >= 4 keypoints");
  expect(in, "keypoints_3d");
  d.keypoints_3d.resize(3, d.keypoints);
  for (int k = 0; k < d.keypoints; ++k)
    for (int r = 0; r < 3; ++r) d.keypoints_3d(r, k) = number(in);
  expect(in, "boxes");
  for (int n = 0; n < d.detections; ++n) {
    hp::Box<double> b;
    b.x = number(in);
    b.y = number(in);
    b.w = number(in);
    b.h = number(in);
    d.boxes.push_back(b);
  }
  expect(in, "keypoints_crop");
  d.keypoints_crop.resize(2, d.detections * d.keypoints);
  for (int i = 0; i < d.detections * d.keypoints; ++i)
    for (int r = 0; r < 2; ++r) d.keypoints_crop(r, i) = number(in);
  expect(in, "maps");
  std::string file;
  in >> file;
  const std::size_t count = static_cast<std::size_t>(d.detections) * static_cast<std::size_t>(d.keypoints) *
                            static_cast<std::size_t>(d.codec.heatmap_height * d.codec.heatmap_width);
  d.maps.resize(count);
  std::ifstream raw(dir + "/" + file, std::ios::binary);
  raw.read(reinterpret_cast<char*>(d.maps.data()), static_cast<std::streamsize>(count * sizeof(float)));
  if (!raw || raw.peek() != std::char_traits<char>::eof())
    throw std::runtime_error(dir + "/" + file + " is not " + std::to_string(count) + " float32 values");
  return d;
}

hp::TensorView<const float, 3> one_view(const Inputs& d) {
  return hp::TensorView<const float, 3>(d.maps.data(), {d.keypoints, d.codec.heatmap_height, d.codec.heatmap_width});
}
hp::TensorView<const float, 4> batch_view(const Inputs& d, int n) {
  return hp::TensorView<const float, 4>(d.maps.data(), {n, d.keypoints, d.codec.heatmap_height, d.codec.heatmap_width});
}

/// The crop the binding builds from a box: square, padding 1, pixel-centre origin, the codec's input size.
hp::CropTransform<double> crop_of(const Inputs& d, const hp::Box<double>& box) {
  hp::CropOptions<double> o;
  o.output_width = d.codec.input_width;
  o.output_height = d.codec.input_height;
  auto crop = hp::CropTransform<double>::from_box(box, o);
  if (!crop) throw std::runtime_error(crop.error().message);
  return *crop;
}

hp::PipelineOptions<double> pipeline_options(const Inputs& d) {
  hp::PipelineOptions<double> o;
  o.codec = d.codec;
  return o;
}

// estimate_pose: the box -> crop conversion and the call, as bind_pose.cpp makes them.
void estimate_pose_1(benchmark::State& state) {
  const Inputs& d = g_inputs;
  const hp::PipelineOptions<double> o = pipeline_options(d);
  const auto view = one_view(d);
  bool ok = true;
  for (auto _ : state) {
    const auto crop = crop_of(d, d.boxes[0]);
    hp::PipelineResult<double> r = hp::estimate_pose(view, crop, d.camera, d.keypoints_3d, o);
    ok = ok && static_cast<bool>(r);
    benchmark::DoNotOptimize(r.pose.t.data());
  }
  if (!ok) state.SkipWithError("estimate_pose failed on the inputs");
}

void estimate_pose_16(benchmark::State& state) {
  const Inputs& d = g_inputs;
  const hp::PipelineOptions<double> o = pipeline_options(d);
  const auto view = batch_view(d, 16);
  bool ok = true;
  for (auto _ : state) {
    std::vector<hp::CropTransform<double>> crops;
    for (int n = 0; n < 16; ++n) crops.push_back(crop_of(d, d.boxes[static_cast<std::size_t>(n)]));
    std::vector<hp::PipelineResult<double>> r =
        hp::estimate_pose(view, crops, d.camera, d.keypoints_3d, o, hp::ParallelOptions{1});
    for (const auto& one : r) ok = ok && static_cast<bool>(one);
    benchmark::DoNotOptimize(r.data());
  }
  if (!ok) state.SkipWithError("estimate_pose failed on the inputs");
}

// decode_heatmaps into keypoint storage allocated per call (as the binding does), default options.
void decode_heatmaps_1(benchmark::State& state) {
  const Inputs& d = g_inputs;
  const hp::DecodeOptionsD o;
  const auto view = one_view(d);
  for (auto _ : state) {
    std::vector<hp::DecodedKeypointD> kps(static_cast<std::size_t>(d.keypoints));
    const hp::Status s = hp::decode_heatmaps(d.codec, view, o, kps.data());
    if (!s) state.SkipWithError(s.error().message.c_str());
    benchmark::DoNotOptimize(kps.data());
  }
}

void decode_heatmaps_16(benchmark::State& state) {
  const Inputs& d = g_inputs;
  const hp::DecodeOptionsD o;
  const auto view = batch_view(d, 16);
  for (auto _ : state) {
    std::vector<hp::DecodedKeypointD> kps(static_cast<std::size_t>(16 * d.keypoints));
    const hp::Status s = hp::decode_heatmaps(d.codec, view, o, kps.data(), hp::ParallelOptions{1});
    if (!s) state.SkipWithError(s.error().message.c_str());
    benchmark::DoNotOptimize(kps.data());
  }
}

// render_heatmaps into a kept output (Python: out=), per-map results allocated per call.
template <int N>
void render_heatmaps_n(benchmark::State& state) {
  const Inputs& d = g_inputs;
  const int h = d.codec.heatmap_height, w = d.codec.heatmap_width;
  std::vector<float> out(static_cast<std::size_t>(N * d.keypoints * h * w));
  const hp::HeatmapTargetOptions o;
  const Eigen::Matrix2Xd kp = d.keypoints_crop.leftCols(N * d.keypoints);
  for (auto _ : state) {
    std::vector<hp::RenderedKeypoint<double>> results(static_cast<std::size_t>(N * d.keypoints));
    hp::Status s;
    if constexpr (N == 1) {
      s = hp::render_heatmaps(d.codec, kp, hp::TensorView<float, 3>(out.data(), {d.keypoints, h, w}), o,
                              results.data());
    } else {
      s = hp::render_heatmaps(d.codec, kp, hp::TensorView<float, 4>(out.data(), {N, d.keypoints, h, w}), o,
                              results.data());
    }
    if (!s) state.SkipWithError(s.error().message.c_str());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (i > 0 && std::strncmp(argv[i], "--inputs=", 9) == 0)
      dir = argv[i] + 9;
    else
      rest.push_back(argv[i]);
  }
  if (dir.empty()) {
    std::fprintf(stderr,
                 "bench_bindings: needs --inputs=DIR, written by\n"
                 "  PYTHONPATH=build/python python3 python/benchmarks/bench_python.py --write-inputs DIR\n"
                 "(or run that script with --overhead-only, which runs this program itself)\n");
    return 2;
  }
  try {
    g_inputs = read_inputs(dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_bindings: %s/inputs.txt: %s\n", dir.c_str(), e.what());
    return 2;
  }
  benchmark::RegisterBenchmark("estimate_pose/1", estimate_pose_1)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("estimate_pose/16", estimate_pose_16)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("decode_heatmaps/1", decode_heatmaps_1)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("decode_heatmaps/16", decode_heatmaps_16)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("render_heatmaps/1", render_heatmaps_n<1>)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("render_heatmaps/16", render_heatmaps_n<16>)->Unit(benchmark::kMicrosecond);
  int count = static_cast<int>(rest.size());
  benchmark::Initialize(&count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(count, rest.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
