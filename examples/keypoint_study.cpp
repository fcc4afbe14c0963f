// The study the paper leaves open: how the keypoint count K and the selection strategy
// (FPS, and each CPS mode) change pose accuracy under increasing keypoint noise and outlier
// rates, on synthetic frames of the demo object (heatpose's default pipeline, RGB only).
// Prints a Markdown table: ADD accuracy (< 10% of the diameter) and median time per frame.
//
//   keypoint_study [--frames N]
#include <heatpose/heatpose.hpp>
#include <heatpose/synth.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "common/args.hpp"

using namespace heatpose;

namespace {

struct Strategy {
  const char* name;
  bool fps;
  CpsMode mode;
};

struct Condition {
  const char* name;
  double noise_px, outliers;
};

Eigen::Matrix3Xd select(const Eigen::Matrix3Xd& surface, int k, const Strategy& s) {
  Expected<std::vector<Eigen::Index>> picks =
      s.fps ? farthest_point_sampling(surface, k) : curvature_point_sampling(surface, k, CpsOptions{s.mode, 30, 0});
  if (!picks) {
    std::fprintf(stderr, "%s failed: %s\n", s.name, picks.error().message.c_str());
    std::exit(1);
  }
  Eigen::Matrix3Xd out(3, k);
  for (int i = 0; i < k; ++i) out.col(i) = surface.col((*picks)[static_cast<std::size_t>(i)]);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 40;
  heatpose_examples::Args args("keypoint_study",
                               "How the keypoint count K and the selection strategy (FPS, each CPS mode) change ADD\n"
                               "accuracy under increasing keypoint noise and outliers; prints a Markdown table.");
  args.option("--frames", frames, "frames per table cell", 1, 100000);
  if (const int exit_code = args.parse(argc, argv); exit_code >= 0) return exit_code;
  const Mesh<double> mesh = synth::demo_object<double>();
  const auto surface = sample_surface(mesh, 8000, SurfaceSampleOptions{3});
  if (!surface) return std::fprintf(stderr, "keypoint_study: %s\n", surface.error().message.c_str()), 1;
  const auto camera = linemod_camera<double>();
  const double diameter = point_diameter(mesh.vertices);
  const PipelineOptions<double> options;
  const std::vector<int> counts = {8, 16, 32, 50, 64};
  const std::vector<Strategy> strategies = {{"FPS", true, CpsMode::TopK},
                                            {"CPS TopK", false, CpsMode::TopK},
                                            {"CPS Separated", false, CpsMode::Separated},
                                            {"CPS WeightedFps", false, CpsMode::WeightedFps}};
  const std::vector<Condition> conditions = {
      {"1.5 px / 10%", 1.5, 0.10}, {"3 px / 25%", 3.0, 0.25}, {"5 px / 40%", 5.0, 0.40}};

  std::printf("ADD accuracy (< 10%% of the %.0f mm diameter) and median pose time, %d frames per cell;\n", diameter,
              frames);
  std::printf(
      "columns: keypoint noise (crop px) / outlier-peak rate; 10%% spurious peaks and 5%% missing everywhere.\n\n");
  std::printf("| K | strategy |");
  for (const auto& c : conditions) std::printf(" %s |", c.name);
  std::printf(" us/frame |\n|---|---|");
  for (std::size_t c = 0; c < conditions.size(); ++c) std::printf("---|");
  std::printf("---|\n");
  for (const int k : counts) {
    for (const auto& strategy : strategies) {
      const Eigen::Matrix3Xd keypoints = select(surface->points, k, strategy);
      std::printf("| %d | %s |", k, strategy.name);
      std::vector<double> times;
      for (const auto& condition : conditions) {
        synth::SceneOptions<double> scene;
        scene.network.position_noise_px = condition.noise_px;
        scene.network.outlier_rate = condition.outliers;
        scene.network.spurious_peak_rate = 0.1;
        scene.network.missing_rate = 0.05;
        std::mt19937_64 rng(99);  // same poses for every strategy and K
        int correct = 0;
        PipelineWorkspace<double> ws;
        for (int f = 0; f < frames; ++f) {
          const auto frame = synth::make_frame(mesh.vertices, mesh.faces, keypoints, camera, options.codec, scene, rng);
          if (!frame) return std::fprintf(stderr, "keypoint_study: %s\n", frame.error().message.c_str()), 1;
          const auto t0 = std::chrono::steady_clock::now();
          const auto est = estimate_pose(frame->heatmap_view(), frame->crop, camera, keypoints, options, ws);
          times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
          if (est) {
            const auto add = add_error(mesh.vertices, est.pose, frame->cam_T_obj);
            if (add && *add < 0.1 * diameter) ++correct;
          }
        }
        std::printf(" %.1f%% |", 100.0 * correct / frames);
      }
      std::nth_element(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(times.size() / 2), times.end());
      std::printf(" %.0f |\n", times[times.size() / 2]);
      std::fflush(stdout);
    }
  }
  return 0;
}
