// heatpose demo: the whole geometry path of the HeatNet method on synthetic frames, no
// network and no downloads. Two objects made by code (a toy drill, scored with ADD, and a
// rotationally symmetric can, scored with ADD-S), 50 FPS keypoints each, N frames with
// ground truth rendered by the rasterizer and a simulated heatmap network (position noise,
// outlier peaks, missing and self-occluded keypoints, detection jitter, depth noise).
//
// Four configurations are scored:
//   paper      argmax decoding + RANSAC as the authors called cv2.solvePnPRansac
//              (4 px, 100 iterations, confidence 0.99), reproduced with heatpose's solver
//   heatpose   DARK decoding + PROSAC/LO-RANSAC weighted by heatmap confidence and
//              covariance + LM refinement
// each RGB-only and RGB-D (keypoints lifted with the depth map, 3D-3D RANSAC, joint
// refinement). Prints a table like the paper's and writes pictures to the current folder.
//
//   demo [--frames N] [--seed S] [--out DIR] [--noise CROP_PX] [--outliers RATE]
#include <heatpose/heatpose.hpp>
#include <heatpose/synth.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "common/draw.hpp"
#include "common/image.hpp"
#include "common/svg_plot.hpp"

using namespace heatpose;
namespace ex = heatpose_examples;

namespace {

struct DemoObject {
  std::string name;
  Mesh<double> mesh;
  bool symmetric = false;
  Eigen::Matrix3Xd keypoints;  // 3xK, object frame, mm
  ObjectModel<double> model;
  BoundingBox<double> box;
};

struct Config {
  std::string name;
  PipelineOptions<double> options;
  bool rgbd;
};

struct Record {
  std::vector<double> errors;         // ADD or ADD-S, mm (inf when no pose)
  std::vector<double> errors_per_object[2];
  std::vector<double> rot_deg, trans_mm, time_us;
  int failures = 0;
};

DemoObject make_object(std::string name, Mesh<double> mesh, bool symmetric, int num_keypoints) {
  const auto surface = sample_surface(mesh, 20000, SurfaceSampleOptions{42});
  if (!surface) {
    std::fprintf(stderr, "surface sampling failed: %s\n", surface.error().message.c_str());
    std::exit(1);
  }
  const auto picks = farthest_point_sampling(surface->points, num_keypoints);
  if (!picks) {
    std::fprintf(stderr, "FPS failed: %s\n", picks.error().message.c_str());
    std::exit(1);
  }
  Eigen::Matrix3Xd keypoints(3, num_keypoints);
  for (int k = 0; k < num_keypoints; ++k) keypoints.col(k) = surface->points.col((*picks)[static_cast<std::size_t>(k)]);
  ObjectModelOptions<double> model_options;
  model_options.symmetric = symmetric;
  auto model = ObjectModel<double>::create(mesh.vertices, model_options);
  if (!model) {
    std::fprintf(stderr, "object model failed: %s\n", model.error().message.c_str());
    std::exit(1);
  }
  const BoundingBox<double> box = bounding_box(mesh.vertices);
  return DemoObject{std::move(name), std::move(mesh), symmetric, std::move(keypoints), std::move(*model), box};
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double share_below(const std::vector<double>& errors, double threshold) {
  if (errors.empty()) return 0;
  return static_cast<double>(std::count_if(errors.begin(), errors.end(), [&](double e) { return e < threshold; })) /
         static_cast<double>(errors.size());
}

void write_pictures(const std::string& out, const DemoObject& object, const synth::SyntheticFrame<double>& frame,
                    const PipelineResult<double>& estimate, const HeatmapCodec<double>& codec,
                    const PinholeCameraD& camera) {
  // 1. The heatmaps of this frame, true keypoints (green) and decoded peaks (red).
  const int k_count = frame.num_keypoints;
  Eigen::Matrix2Xd truth_hm(2, k_count), decoded_hm(2, k_count);
  for (int k = 0; k < k_count; ++k) {
    truth_hm.col(k) = codec.crop_to_heatmap(Eigen::Vector2d(frame.keypoints_crop.col(k)));
    const auto& kp = estimate.keypoints[static_cast<std::size_t>(k)];
    decoded_hm.col(k) = kp.valid ? kp.xy_hm : Eigen::Vector2d::Constant(std::nan(""));
  }
  ex::heatmap_grid(frame.heatmap_view(), 10, 2, truth_hm, decoded_hm).write_png(out + "/heatmaps.png");

  // 2. Decoded keypoints over the rendered image: inliers blue, outliers red, truth green.
  ex::Canvas image = ex::grey_canvas(frame.view.shade, frame.view.width, frame.view.height);
  const Box<double> region = frame.crop.region();
  image.line(region.x, region.y, region.x + region.w, region.y, ex::kYellow);
  image.line(region.x, region.y + region.h, region.x + region.w, region.y + region.h, ex::kYellow);
  image.line(region.x, region.y, region.x, region.y + region.h, ex::kYellow);
  image.line(region.x + region.w, region.y, region.x + region.w, region.y + region.h, ex::kYellow);
  ex::Canvas keypoints = image;
  for (int k = 0; k < k_count; ++k) {
    keypoints.circle(frame.keypoints_image(0, k), frame.keypoints_image(1, k), 3.0, ex::kGreen);
    const auto& kp = estimate.keypoints[static_cast<std::size_t>(k)];
    if (kp.valid)
      keypoints.cross(kp.xy.x(), kp.xy.y(), 3.0,
                      estimate.inliers[k] ? ex::kBlue : ex::kRed);
  }
  keypoints.write_png(out + "/keypoints.png");

  // 3. The pose as a 3D box: truth green, estimate blue.
  ex::Canvas pose = image;
  ex::draw_box(pose, camera, frame.cam_T_obj, object.box.min, object.box.max, ex::kGreen, 3.0);
  if (estimate) ex::draw_box(pose, camera, estimate.pose, object.box.min, object.box.max, ex::kBlue, 1.0);
  pose.write_png(out + "/pose.png");
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 150;
  std::uint64_t seed = 2026;
  std::string out = ".";
  double noise_px = 3.0, outlier_rate = 0.25;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (!std::strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
    else if (!std::strcmp(argv[i], "--noise") && i + 1 < argc) noise_px = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--outliers") && i + 1 < argc) outlier_rate = std::atof(argv[++i]);
    else {
      std::fprintf(stderr, "usage: %s [--frames N] [--seed S] [--out DIR] [--noise CROP_PX] [--outliers RATE]\n", argv[0]);
      return 2;
    }
  }
  const auto camera = linemod_camera<double>();
  const int num_keypoints = 50;  // as in the paper
  std::vector<DemoObject> objects;
  objects.push_back(make_object("drill", synth::demo_object<double>(), false, num_keypoints));
  objects.push_back(make_object("can", synth::cylinder<double>(50.0, 120.0, 48, 6), true, num_keypoints));

  std::vector<Config> configs = {
      {"paper   (argmax, RANSAC 4px/100it)", PipelineOptions<double>::paper(), false},
      {"paper   + depth", PipelineOptions<double>::paper(), true},
      {"heatpose (DARK, weighted LO-RANSAC)", PipelineOptions<double>(), false},
      {"heatpose + depth (RGB-D, joint)", PipelineOptions<double>(), true},
  };
  const HeatmapCodec<double> codec = configs[0].options.heatmap.codec;

  synth::SceneOptions<double> scene;
  scene.network.position_noise_px = noise_px;
  scene.network.outlier_rate = outlier_rate;
  scene.network.spurious_peak_rate = 0.15;
  scene.network.missing_rate = 0.1;
  scene.box_jitter = 0.1;
  scene.network.background_noise = 0.02;

  std::printf("heatpose %s demo: %d frames x %zu objects, %d FPS keypoints, LINEMOD camera\n", version_string(),
              frames, objects.size(), num_keypoints);
  std::printf("simulated network: %.1f crop-px noise, %.0f%% outlier peaks, %.0f%% spurious, %.0f%% missing; "
              "box jitter %.0f%%; depth noise %.1f mm at 1 m\n\n",
              scene.network.position_noise_px, 100 * scene.network.outlier_rate, 100 * scene.network.spurious_peak_rate,
              100 * scene.network.missing_rate, 100 * scene.box_jitter, scene.depth_noise_at_1000);

  std::vector<Record> records(configs.size());
  std::vector<PipelineWorkspace<double>> workspaces(configs.size());
  std::mt19937_64 rng(seed);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const DemoObject& object = objects[o];
    for (int f = 0; f < frames; ++f) {
      auto frame = synth::make_frame(object.mesh.vertices, object.mesh.faces, object.keypoints, camera, codec, scene, rng);
      if (!frame) {
        std::fprintf(stderr, "frame failed: %s\n", frame.error().message.c_str());
        return 1;
      }
      for (std::size_t c = 0; c < configs.size(); ++c) {
        const auto t0 = std::chrono::steady_clock::now();
        const PipelineResult<double> est =
            configs[c].rgbd ? estimate_pose(frame->heatmap_view(), frame->crop, camera, object.keypoints,
                                            frame->view.depth_view(), configs[c].options, workspaces[c])
                            : estimate_pose(frame->heatmap_view(), frame->crop, camera, object.keypoints,
                                            configs[c].options, workspaces[c]);
        const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
        Record& r = records[c];
        r.time_us.push_back(us);
        double error = std::numeric_limits<double>::infinity();
        if (est) {
          const auto e = object.model.add_or_adds(est.pose, frame->cam_T_obj);
          if (e) error = *e;
          r.rot_deg.push_back(rotation_error_deg(est.pose, frame->cam_T_obj));
          r.trans_mm.push_back(translation_error(est.pose, frame->cam_T_obj));
        } else {
          ++r.failures;
        }
        r.errors.push_back(error / object.model.diameter());  // as a fraction of the diameter
        r.errors_per_object[o].push_back(error / object.model.diameter());
        if (o == 0 && f == 0 && c == 2) write_pictures(out, object, *frame, est, codec, camera);
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::printf("%-38s %9s %9s %7s %9s %10s %9s %6s\n", "configuration", "drill ADD", "can ADD-S", "mean", "med rot",
              "med trans", "us/frame", "fail");
  std::printf("%-38s %9s %9s %7s %9s %10s %9s %6s\n", "", "<10% d", "<10% d", "", "deg", "mm", "median", "");
  for (std::size_t c = 0; c < configs.size(); ++c) {
    const Record& r = records[c];
    const double a0 = 100 * share_below(r.errors_per_object[0], 0.1), a1 = 100 * share_below(r.errors_per_object[1], 0.1);
    std::printf("%-38s %8.1f%% %8.1f%% %6.1f%% %9.2f %10.2f %9.0f %6d\n", configs[c].name.c_str(), a0, a1,
                (a0 + a1) / 2, median(r.rot_deg), median(r.trans_mm), median(r.time_us), r.failures);
  }
  std::printf("\ndiameters: drill %.1f mm, can %.1f mm (exact, over vertices); %.1f s for all frames incl. rendering\n",
              objects[0].model.diameter(), objects[1].model.diameter(), seconds);

  // Accuracy against the threshold (fraction of the diameter), all configurations.
  std::vector<ex::Series> series;
  const char* colours[] = {"#d62728", "#ff9896", "#1f77b4", "#2ca02c"};
  for (std::size_t c = 0; c < configs.size(); ++c) {
    ex::Series s;
    s.label = configs[c].name;
    s.colour = colours[c % 4];
    for (int i = 0; i <= 40; ++i) {
      const double t = 0.2 * i / 40.0;
      s.x.push_back(t);
      s.y.push_back(100 * share_below(records[c].errors, t));
    }
    series.push_back(s);
  }
  ex::PlotOptions plot;
  plot.title = "ADD(-S) accuracy vs threshold (synthetic LINEMOD-like frames)";
  plot.x_label = "threshold (fraction of the object diameter)";
  plot.y_label = "accuracy (%)";
  plot.x_max = 0.2;
  plot.y_max = 100;
  plot.width = 760;
  ex::write_svg_plot(out + "/accuracy_curve.svg", series, plot);
  std::printf("wrote %s/heatmaps.png, keypoints.png, pose.png, accuracy_curve.svg\n", out.c_str());
  return 0;
}
