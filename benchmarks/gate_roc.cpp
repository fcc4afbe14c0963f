// The pose-validity gate's operating curve on the demo's scenes: how many true detections
// it accepts, and how many false inputs it rejects, as min_inlier_fraction sweeps (the
// other gate settings at their defaults), beside the default and the paper's configuration.
//
//   build/release/benchmarks/gate_roc [--frames N] [--markdown]
//
// True detections: the demo's simulated network (50 FPS keypoints of the demo object; 3 px
// noise, 25% outlier peaks, 15% spurious, 10% missing; as examples/demo) and a cleaner one
// (1.5 px, 15%, 10%, 5%: bench_pipeline's). False inputs, each N:
//  - random peaks: every heatmap's peak at a uniform random crop position (a false
//    detection, or a network that failed);
//  - crops off the object: the true maps read through the true box shifted by 1, 4 or 16
//    image widths (the maps of another detection, a bookkeeping bug);
//  - near crops: shifted by 0.25 image width. A pattern moved inside the image is what a
//    real object there would give: no geometric gate can reject it (reported, not a goal).
// A true detection counts as accepted when estimate_pose succeeds; "wrong accepted" counts
// successes with ADD >= 10% of the diameter.
#include <heatpose/heatpose.hpp>
#include <heatpose/synth.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace heatpose;

namespace {

struct Counts {
  int accepted = 0, total = 0, wrong = 0;
  double rate() const { return total > 0 ? 100.0 * accepted / total : 0.0; }
};

struct Inputs {
  synth::DemoSetup<double> setup;
  std::vector<synth::SyntheticFrame<double>> demo_frames, clean_frames;
  std::vector<std::vector<float>> random_maps;
  std::vector<CropTransformD> random_crops;
};

Inputs make_inputs(int n) {
  Inputs in{*synth::make_demo_setup<double>(50, 20000, 42), {}, {}, {}, {}};
  const auto& s = in.setup;
  synth::SceneOptions<double> demo_scene;
  demo_scene.network.position_noise_px = 3.0;
  demo_scene.network.outlier_rate = 0.25;
  demo_scene.network.spurious_peak_rate = 0.15;
  demo_scene.network.missing_rate = 0.1;
  demo_scene.network.background_noise = 0.02;
  synth::SceneOptions<double> clean_scene = demo_scene;
  clean_scene.network.position_noise_px = 1.5;
  clean_scene.network.outlier_rate = 0.15;
  clean_scene.network.spurious_peak_rate = 0.1;
  clean_scene.network.missing_rate = 0.05;
  std::mt19937_64 rng(2026);
  for (int i = 0; i < n; ++i) {
    in.demo_frames.push_back(
        *synth::make_frame(s.mesh.vertices, s.mesh.faces, s.keypoints, s.camera, s.codec, demo_scene, rng));
    in.clean_frames.push_back(
        *synth::make_frame(s.mesh.vertices, s.mesh.faces, s.keypoints, s.camera, s.codec, clean_scene, rng));
  }
  const auto k = s.keypoints.cols();
  std::uniform_real_distribution<double> crop_px(4.0, 252.0);
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix2Xd peaks(2, k);
    for (Eigen::Index j = 0; j < k; ++j) peaks.col(j) << crop_px(rng), crop_px(rng);
    std::vector<float> maps(static_cast<std::size_t>(k) * 64 * 64);
    if (!render_heatmaps(s.codec, peaks, TensorView<float, 3>(maps.data(), {k, 64, 64}), HeatmapTargetOptions{},
                         nullptr))
      std::abort();
    in.random_maps.push_back(std::move(maps));
    in.random_crops.push_back(in.demo_frames[static_cast<std::size_t>(i)].crop);  // a plausible box
  }
  return in;
}

double add_error_of(const Inputs& in, const PipelineResultD& r, const PoseD& truth) {
  return *add_error(in.setup.mesh.vertices, r.pose, truth);
}

Counts run_true(const Inputs& in, const std::vector<synth::SyntheticFrame<double>>& frames, const PipelineOptionsD& o) {
  Counts c;
  PipelineWorkspace<double> ws;
  for (const auto& f : frames) {
    const auto r = estimate_pose(f.heatmap_view(), f.crop, in.setup.camera, in.setup.keypoints, o, ws);
    ++c.total;
    if (!r) continue;
    ++c.accepted;
    if (add_error_of(in, r, f.cam_T_obj) >= 0.1 * in.setup.diameter) ++c.wrong;
  }
  return c;
}

Counts run_random(const Inputs& in, const PipelineOptionsD& o) {
  Counts c;
  PipelineWorkspace<double> ws;
  const auto k = in.setup.keypoints.cols();
  for (std::size_t i = 0; i < in.random_maps.size(); ++i) {
    const auto r = estimate_pose(TensorView<const float, 3>(in.random_maps[i].data(), {k, 64, 64}), in.random_crops[i],
                                 in.setup.camera, in.setup.keypoints, o, ws);
    ++c.total;
    c.accepted += r ? 1 : 0;
  }
  return c;
}

Counts run_shifted(const Inputs& in, double widths, const PipelineOptionsD& o) {
  Counts c;
  PipelineWorkspace<double> ws;
  const double shift = widths * 2.0 * in.setup.camera.cx;
  for (std::size_t i = 0; i < in.demo_frames.size(); ++i) {
    const auto& f = in.clean_frames[i];
    const double sign = i % 2 == 0 ? 1.0 : -1.0;  // left and right
    const auto crop = CropTransformD::from_box({f.box.x + sign * shift, f.box.y, f.box.w, f.box.h});
    if (!crop) std::abort();
    const auto r = estimate_pose(f.heatmap_view(), *crop, in.setup.camera, in.setup.keypoints, o, ws);
    ++c.total;
    c.accepted += r ? 1 : 0;
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 300;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--frames") && a + 1 < argc) {
      frames = std::atoi(argv[++a]);
      if (frames < 1) {
        std::fprintf(stderr, "gate_roc: --frames must be a positive count\n");
        return 2;
      }
    } else if (!std::strcmp(argv[a], "--help")) {
      std::printf("usage: gate_roc [--frames N]\n");
      return 0;
    } else if (std::strcmp(argv[a], "--markdown") != 0) {
      std::fprintf(stderr, "gate_roc: unknown argument %s\n", argv[a]);
      return 2;
    }
  }
  const Inputs in = make_inputs(frames);
  std::printf("pose-validity gate on %d frames of each kind (demo object, 50 keypoints)\n\n", frames);
  std::printf(
      "| gate | true accepted, demo net | wrong among them | true accepted, cleaner net | random peaks rejected |"
      " off-object crop rejected (1 / 4 / 16 widths) | near crop rejected (0.25 width) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  struct Row {
    std::string name;
    PipelineOptionsD options;
  };
  std::vector<Row> rows;
  for (const double f : {0.0, 0.2, 0.3, 0.4, 0.5, 0.6}) {
    PipelineOptionsD o;
    o.pose.gate.min_inlier_fraction = f;
    char name[64];
    std::snprintf(name, sizeof name, "min_inlier_fraction %.1f%s", f, f == 0.4 ? " (default)" : "");
    rows.push_back({name, o});
  }
  PipelineOptionsD no_gate;
  no_gate.pose.gate.min_inliers = 4;
  no_gate.pose.gate.min_inlier_fraction = 0;
  no_gate.pose.gate.min_spread_fraction = 0;
  no_gate.pose.gate.view_margin = -1;
  rows.insert(rows.begin(), {"no gate (>= 4 inliers only)", no_gate});
  rows.push_back({"PipelineOptions::paper()", PipelineOptionsD::paper()});
  for (const Row& row : rows) {
    const Counts demo = run_true(in, in.demo_frames, row.options);
    const Counts clean = run_true(in, in.clean_frames, row.options);
    const Counts random = run_random(in, row.options);
    const Counts s1 = run_shifted(in, 1, row.options), s4 = run_shifted(in, 4, row.options),
                 s16 = run_shifted(in, 16, row.options), near = run_shifted(in, 0.25, row.options);
    std::printf("| %s | %.2f%% | %d | %.2f%% | %.2f%% | %.2f / %.2f / %.2f%% | %.2f%% |\n", row.name.c_str(),
                demo.rate(), demo.wrong, clean.rate(), 100.0 - random.rate(), 100.0 - s1.rate(), 100.0 - s4.rate(),
                100.0 - s16.rate(), 100.0 - near.rate());
  }
  return 0;
}
