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
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "common/args.hpp"
#include "common/draw.hpp"
#include "common/image.hpp"
#include "common/stats.hpp"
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
  std::vector<double> errors;  // ADD or ADD-S, mm (inf when no pose)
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

/// Writes the frame's pictures to `out` and prints where they went.
bool write_pictures(const std::string& out, const DemoObject& object, const synth::SyntheticFrame<double>& frame,
                    const PipelineResult<double>& estimate, const HeatmapCodec<double>& codec,
                    const PinholeCameraD& camera) {
  // 1. The heatmaps of this frame, true keypoints and decoded peaks.
  const int k_count = frame.num_keypoints;
  Eigen::Matrix2Xd truth_hm(2, k_count), decoded_hm(2, k_count);
  for (int k = 0; k < k_count; ++k) {
    truth_hm.col(k) = codec.crop_to_heatmap(Eigen::Vector2d(frame.keypoints_crop.col(k)));
    const auto& kp = estimate.keypoints[static_cast<std::size_t>(k)];
    decoded_hm.col(k) = kp.valid ? kp.xy_hm : Eigen::Vector2d::Constant(std::nan(""));
  }
  const std::string size = std::to_string(codec.heatmap_width) + "x" + std::to_string(codec.heatmap_height);
  const ex::Canvas heatmaps =
      ex::captioned(ex::heatmap_grid(frame.heatmap_view(), 10, 2, truth_hm, decoded_hm),
                    "The " + std::to_string(k_count) + " simulated heatmaps of one " + object.name + " frame (" + size +
                        " each, colour: value / map maximum)",
                    {{ex::Marker::Circle, ex::kGreen, "true keypoint"},
                     {ex::Marker::Cross, ex::kRed, "decoded peak (DARK); none: keypoint invalid"}});

  // 2. Decoded keypoints over the rendered image, zoomed on the object: a window around the
  //    network's crop, upscaled to about 640 px wide.
  const Box<double> region = frame.crop.region();
  const int win = static_cast<int>(std::ceil(std::max(region.w, region.h) * 1.4));
  const ex::ZoomWindow zoom{
      std::clamp(static_cast<int>(region.x + region.w / 2) - win / 2, 0, std::max(0, frame.view.width - win)),
      std::clamp(static_cast<int>(region.y + region.h / 2) - win / 2, 0, std::max(0, frame.view.height - win)),
      std::max(1, static_cast<int>(std::lround(640.0 / win)))};
  const PinholeCameraD window_camera = zoom.camera(camera);
  ex::Canvas image = ex::grey_canvas(frame.view.shade, frame.view.width, frame.view.height)
                         .cropped(zoom.x0, zoom.y0, win, win)
                         .upscaled(zoom.zoom);
  const double bx0 = zoom.x(region.x - 0.5), by0 = zoom.y(region.y - 0.5), bx1 = zoom.x(region.x + region.w - 0.5),
               by1 = zoom.y(region.y + region.h - 0.5);
  image.line(bx0, by0, bx1, by0, ex::kYellow, 1), image.line(bx0, by1, bx1, by1, ex::kYellow, 1);
  image.line(bx0, by0, bx0, by1, ex::kYellow, 1), image.line(bx1, by0, bx1, by1, ex::kYellow, 1);
  ex::Canvas keypoints = image;
  for (int k = 0; k < k_count; ++k) {
    keypoints.circle(zoom.x(frame.keypoints_image(0, k)), zoom.y(frame.keypoints_image(1, k)), 5.0, ex::kGreen);
    const auto& kp = estimate.keypoints[static_cast<std::size_t>(k)];
    if (kp.valid)
      keypoints.cross(zoom.x(kp.xy.x()), zoom.y(kp.xy.y()), 4, estimate.inliers[k] ? ex::kBlue : ex::kRed, 3);
  }
  const ex::Canvas keypoints_picture = ex::captioned(keypoints, "Decoded keypoints, one " + object.name + " frame",
                                                     {{ex::Marker::Circle, ex::kGreen, "true"},
                                                      {ex::Marker::Cross, ex::kBlue, "decoded, inlier"},
                                                      {ex::Marker::Cross, ex::kRed, "decoded, outlier"},
                                                      {ex::Marker::Line, ex::kYellow, "network crop"}});

  // 3. The pose as the object's 3D bounding box: the estimate solid, the truth dashed on top
  //    of it, so both stay visible where they coincide.
  ex::Canvas pose = image;
  if (estimate) ex::draw_box(pose, window_camera, estimate.pose, object.box.min, object.box.max, ex::kBlue, 3.0);
  ex::draw_box(pose, window_camera, frame.cam_T_obj, object.box.min, object.box.max, ex::kGreen, 3.0, 7.0);
  char errors[160] = "no pose: the validity gate rejected it";
  if (estimate)
    std::snprintf(errors, sizeof errors, "error: rotation %.2f deg, translation %.1f mm",
                  rotation_error_deg(estimate.pose, frame.cam_T_obj),
                  translation_error(estimate.pose, frame.cam_T_obj));
  const ex::Canvas pose_picture = ex::captioned(pose, "Pose of one " + object.name + " frame as a 3D box",
                                                {{ex::Marker::DashedLine, ex::kGreen, "true pose"},
                                                 {ex::Marker::Line, ex::kBlue, "estimate (RGB)"},
                                                 {ex::Marker::Line, ex::kYellow, "network crop"}},
                                                errors);
  bool ok = true;
  for (const auto& [name, picture] : {std::pair<const char*, const ex::Canvas*>{"heatmaps.png", &heatmaps},
                                      {"keypoints.png", &keypoints_picture},
                                      {"pose.png", &pose_picture}}) {
    const std::string path = out + "/" + name;
    if (!picture->write_png(path)) {
      std::fprintf(stderr, "demo: cannot write %s\n", ex::shown_path(path).c_str());
      ok = false;
    }
  }
  return ok;
}

struct DemoRun {
  int frames;
  std::uint64_t seed;
  std::string out;
  double noise_px, outlier_rate;
};

/// The demo on frames rendered through `camera` (any model); with a lens model, one more row
/// shows what ignoring the lens costs (its pinhole intrinsics only).
template <typename Camera>
int run_demo(const Camera& camera, const char* camera_name, const DemoRun& run) {
  const int frames = run.frames;
  const std::uint64_t seed = run.seed;
  const std::string& out = run.out;
  const double noise_px = run.noise_px, outlier_rate = run.outlier_rate;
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
  if constexpr (Camera::is_distorted)
    configs.push_back({"heatpose, lens ignored (pinhole only)", PipelineOptions<double>(), false});
  const HeatmapCodec<double> codec = configs[0].options.codec;

  synth::SceneOptions<double> scene;
  scene.network.position_noise_px = noise_px;
  scene.network.outlier_rate = outlier_rate;
  scene.network.spurious_peak_rate = 0.15;
  scene.network.missing_rate = 0.1;
  scene.box_jitter = 0.1;
  scene.network.background_noise = 0.02;

  std::printf("heatpose %s demo: %d frames x %zu objects, %d FPS keypoints, %s\n", version_string(), frames,
              objects.size(), num_keypoints, camera_name);
  std::printf(
      "simulated network: %.1f crop-px noise, %.0f%% outlier peaks, %.0f%% spurious, %.0f%% missing; "
      "box jitter %.0f%%; depth noise %.1f mm at 1 m\n\n",
      scene.network.position_noise_px, 100 * scene.network.outlier_rate, 100 * scene.network.spurious_peak_rate,
      100 * scene.network.missing_rate, 100 * scene.box_jitter, scene.depth_noise_at_1000);

  std::vector<Record> records(configs.size());
  std::vector<RgbdWorkspace<double>> workspaces(configs.size());
  std::mt19937_64 rng(seed);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const DemoObject& object = objects[o];
    for (int f = 0; f < frames; ++f) {
      auto frame =
          synth::make_frame(object.mesh.vertices, object.mesh.faces, object.keypoints, camera, codec, scene, rng);
      if (!frame) {
        std::fprintf(stderr, "frame failed: %s\n", frame.error().message.c_str());
        return 1;
      }
      for (std::size_t c = 0; c < configs.size(); ++c) {
        const auto t0 = std::chrono::steady_clock::now();
        const bool ignore_lens = c == 4;
        const PipelineResult<double> est =
            configs[c].rgbd
                ? estimate_pose(frame->heatmap_view(), frame->crop, camera, object.keypoints, frame->view.depth_view(),
                                configs[c].options, DepthOptions<double>{}, workspaces[c])
            : ignore_lens ? estimate_pose(frame->heatmap_view(), frame->crop, camera.pinhole(), object.keypoints,
                                          configs[c].options, workspaces[c].rgb)
                          : estimate_pose(frame->heatmap_view(), frame->crop, camera, object.keypoints,
                                          configs[c].options, workspaces[c].rgb);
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
        if (o == 0 && f == 0 && c == 2 && !write_pictures(out, object, *frame, est, codec, camera.pinhole())) return 1;
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::printf("%-38s %9s %9s %7s %9s %10s %9s %6s\n", "configuration", "drill ADD", "can ADD-S", "mean", "med rot",
              "med trans", "us/frame", "fail");
  std::printf("%-38s %9s %9s %7s %9s %10s %9s %6s\n", "", "<10% d", "<10% d", "", "deg", "mm", "median", "");
  for (std::size_t c = 0; c < configs.size(); ++c) {
    const Record& r = records[c];
    const double a0 = 100 * accuracy(r.errors_per_object[0], 0.1).value_or(0),
                 a1 = 100 * accuracy(r.errors_per_object[1], 0.1).value_or(0);
    std::printf("%-38s %8.1f%% %8.1f%% %6.1f%% %9.2f %10.2f %9.0f %6d\n", configs[c].name.c_str(), a0, a1,
                (a0 + a1) / 2, ex::median(r.rot_deg), ex::median(r.trans_mm), ex::median(r.time_us), r.failures);
  }
  std::printf("\ndiameters: drill %.1f mm, can %.1f mm (exact, over vertices); %.1f s for all frames incl. rendering\n",
              objects[0].model.diameter(), objects[1].model.diameter(), seconds);

  // Accuracy against the threshold (fraction of the diameter), all configurations.
  std::vector<ex::Series> series;
  const char* colours[] = {"#d62728", "#ff9896", "#1f77b4", "#2ca02c", "#7f7f7f"};
  for (std::size_t c = 0; c < configs.size(); ++c) {
    ex::Series s;
    s.label = configs[c].name;
    s.colour = colours[c % 5];
    for (int i = 0; i <= 40; ++i) {
      const double t = 0.2 * i / 40.0;
      s.x.push_back(t);
      s.y.push_back(100 * accuracy(records[c].errors, t).value_or(0));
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
  if (!ex::write_svg_plot(out + "/accuracy_curve.svg", series, plot)) {
    std::fprintf(stderr, "demo: cannot write %s\n", ex::shown_path(out + "/accuracy_curve.svg").c_str());
    return 1;
  }
  const std::string shown = ex::shown_path(out);
  std::printf("wrote %s/: heatmaps.png, keypoints.png, pose.png, accuracy_curve.svg\n", shown.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 150;
  std::uint64_t seed = 2026;
  std::string out = ".";
  double noise_px = 3.0, outlier_rate = 0.25;
  std::string lens = "none";
  ex::Args args("demo",
                "The HeatNet geometry path on synthetic frames of two objects made by code: simulated\n"
                "heatmaps -> keypoints -> pose, scored with ADD / ADD-S for the authors' configuration\n"
                "and heatpose's, RGB and RGB-D. Writes heatmaps.png, keypoints.png, pose.png and\n"
                "accuracy_curve.svg to --out.");
  args.option("--frames", frames, "frames per object", 1, 1000000)
      .option("--seed", seed, "random seed of the frames", 0, std::numeric_limits<long long>::max())
      .option("--out", out, "folder for the pictures (created if missing)", "DIR")
      .option("--noise", noise_px, "keypoint noise of the simulated network, crop px", 0.0, 100.0)
      .option("--outliers", outlier_rate, "share of keypoints with an outlier peak", 0.0, 1.0)
      .option("--distortion", lens,
              "lens of the camera: none (LINEMOD's pinhole), barrel (OpenCV model, 5 coefficients), "
              "realsense (a RealSense-like lens), fisheye (cv::fisheye); frames are rendered through it",
              "MODEL");
  if (const int exit_code = args.parse(argc, argv); exit_code >= 0) return exit_code;
  if (!ex::make_output_dir("demo", out)) return 1;
  const PinholeCameraD pinhole = linemod_camera<double>();
  const DemoRun run{frames, seed, out, noise_px, outlier_rate};
  if (lens == "none") return run_demo(pinhole, "LINEMOD camera", run);
  if (lens == "barrel")
    return run_demo(OpenCvCameraD(pinhole, {-0.28, 0.07, 0.0006, -0.0004, -0.008}),
                    "barrel lens (OpenCV, 5 coefficients)", run);
  if (lens == "realsense")
    return run_demo(OpenCvCameraD(pinhole, {0.15, -0.35, 0.0012, -0.0018, 0.2}),
                    "RealSense-like lens (OpenCV, 5 coefficients)", run);
  if (lens == "fisheye")
    return run_demo(FisheyeCameraD(pinhole, {0.08, -0.02, 0.004, -0.001}), "fisheye lens (cv::fisheye)", run);
  std::fprintf(stderr, "demo: --distortion must be none, barrel, realsense or fisheye, got '%s'\n", lens.c_str());
  return 2;
}
