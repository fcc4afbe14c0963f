// libtorch_pose: a learned heatmap network in the loop. Loads the TorchScript model and its
// manifest (models/heatnet-small, trained by examples/train/train.py), renders held-out
// frames with the same generator the training used (synth/training.hpp, other seeds), runs
// the network on the crops, wraps its [N, C, H, W] output tensor as a TensorView (sizes and
// strides from the tensor, no copy; float, and half to show the fp16 path), estimates the
// poses (RGB and RGB-D) and scores them with ADD / ADD-S. The codec, the crop padding, the
// input normalisation and the keypoints all come from the manifest.
//
//   libtorch_pose [--model DIR] [--frames N] [--out DIR] [--threads T] [--require-accuracy X]
#include <ATen/Parallel.h>
#include <torch/script.h>

#include <nlohmann/json.hpp>

#include <heatpose/heatpose.hpp>
#include <heatpose/synth.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/args.hpp"
#include "common/draw.hpp"
#include "common/image.hpp"
#include "common/stats.hpp"

using namespace heatpose;
namespace ex = heatpose_examples;
using json = nlohmann::json;

namespace {

struct ModelObject {
  std::string name;
  Mesh<double> mesh;
  Eigen::Matrix3Xd keypoints;  // 3xK, object frame, mm, in channel order
  int first_channel = 0;
  bool symmetric = false, canonical = false;
  std::optional<ObjectModel<double>> model;  // ADD / ADD-S scorer (not default-constructible)
};

struct Manifest {
  std::string model_file;
  int width = 0, height = 0;
  double mean = 0, std = 1, padding = 1;
  HeatmapCodec<double> codec;  // codec.decoding.refinement: the decoder matched to the targets
  std::string refinement_name = "dark";
  PinholeCameraD camera;
  int image_width = 640, image_height = 480;
  std::uint64_t heldout_seed = 0;
  std::vector<ModelObject> objects;
};

/// The meshes the manifest may name: the demo's objects, made by code.
Expected<Mesh<double>> mesh_named(const std::string& name) {
  if (name == "drill") return synth::demo_object<double>();
  if (name == "can") return synth::cylinder<double>(50.0, 120.0, 48, 6);
  return Error{ErrorCode::InvalidArgument, "manifest: unknown object '" + name + "' (known: drill, can)"};
}

Expected<Eigen::Matrix3Xd> read_keypoints(const std::string& path) {
  std::ifstream f(path);
  if (!f) return Error{ErrorCode::IoError, path + ": cannot open the keypoints file"};
  std::vector<double> v;
  std::string line;
  for (int number = 1; std::getline(f, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double x, y, z;
    if (!(s >> x >> y >> z))
      return Error{ErrorCode::ParseError, path + ":" + std::to_string(number) + ": expected x y z"};
    v.insert(v.end(), {x, y, z});
  }
  Eigen::Matrix3Xd k = Eigen::Map<Eigen::Matrix3Xd>(v.data(), 3, static_cast<Eigen::Index>(v.size() / 3));
  return k;
}

Expected<Manifest> read_manifest(const std::string& dir) {
  const std::string path = dir + "/manifest.json";
  std::ifstream f(path);
  if (!f) return Error{ErrorCode::IoError, path + ": cannot open the manifest"};
  Manifest m;
  try {
    const json j = json::parse(f);
    m.model_file = dir + "/" + j.at("model").get<std::string>();
    m.width = j.at("input").at("width").get<int>(), m.height = j.at("input").at("height").get<int>();
    m.mean = j.at("input").at("mean").get<double>(), m.std = j.at("input").at("std").get<double>();
    const json& c = j.at("codec");
    m.codec.input_width = c.at("input_width").get<int>(), m.codec.input_height = c.at("input_height").get<int>();
    m.codec.heatmap_width = c.at("heatmap_width").get<int>(),
    m.codec.heatmap_height = c.at("heatmap_height").get<int>();
    m.codec.sigma = c.at("sigma").get<double>();
    if (c.at("alignment").get<std::string>() != "pixel_area")
      return Error{ErrorCode::Unsupported, path + ": only the pixel_area alignment is read here"};
    m.padding = j.at("crop").at("padding").get<double>();
    // The decoder matched to the targets: codec.decoding (this layout), or a top-level
    // "decoding" (manifests written before the codec owned its decoder).
    const json* decoding = c.contains("decoding")   ? &c.at("decoding")
                           : j.contains("decoding") ? &j.at("decoding")
                                                    : nullptr;
    if (decoding != nullptr) {
      m.refinement_name = decoding->at("refinement").get<std::string>();
      const std::pair<const char*, Refinement> known[] = {{"argmax", Refinement::Argmax},
                                                          {"quarter_offset", Refinement::QuarterOffset},
                                                          {"dark", Refinement::Dark},
                                                          {"soft_argmax", Refinement::SoftArgmax},
                                                          {"gaussian_fit", Refinement::GaussianFit}};
      bool found = false;
      for (const auto& [name, r] : known)
        if (m.refinement_name == name) m.codec.decoding.refinement = r, found = true;
      if (!found)
        return Error{ErrorCode::ParseError, path + ": unknown decoding.refinement '" + m.refinement_name + "'"};
    }
    if (c.contains("target")) m.codec.target.peak_on_pixel = c.at("target").at("peak_on_pixel").get<bool>();
    const json& cam = j.at("camera");
    m.camera = PinholeCameraD{cam.at("fx").get<double>(), cam.at("fy").get<double>(), cam.at("cx").get<double>(),
                              cam.at("cy").get<double>()};
    m.image_width = cam.at("width").get<int>(), m.image_height = cam.at("height").get<int>();
    m.heldout_seed = j.at("heldout_seed").get<std::uint64_t>();
    for (const json& o : j.at("objects")) {
      ModelObject obj;
      obj.name = o.at("name").get<std::string>();
      auto mesh = mesh_named(obj.name);
      if (!mesh) return mesh.error();
      obj.mesh = std::move(*mesh);
      auto k = read_keypoints(dir + "/" + o.at("keypoints_file").get<std::string>());
      if (!k) return k.error();
      if (k->cols() != o.at("keypoints").get<int>())
        return Error{ErrorCode::ParseError, path + ": object " + obj.name + ": keypoints file and count differ"};
      obj.keypoints = std::move(*k);
      obj.first_channel = o.at("first_channel").get<int>();
      obj.symmetric = o.at("symmetric").get<bool>(), obj.canonical = o.at("canonical_z_symmetry").get<bool>();
      ObjectModelOptions<double> options;
      options.symmetric = obj.symmetric;
      auto model = ObjectModel<double>::create(obj.mesh.vertices, options);
      if (!model) return model.error();
      obj.model.emplace(std::move(*model));
      m.objects.push_back(std::move(obj));
    }
  } catch (const json::exception& e) {
    return Error{ErrorCode::ParseError, path + ": " + e.what()};
  }
  if (m.width != m.codec.input_width || m.height != m.codec.input_height || m.objects.empty())
    return Error{ErrorCode::ParseError, path + ": the input size and the codec's disagree, or no objects"};
  return m;
}

struct Frame {
  synth::TrainingSample<double> sample;
  std::vector<float> depth;  // full image, mm, with sensor noise
};

struct Config {
  std::string name;
  PipelineOptions<double> options;
  bool rgbd = false, half = false;
};

struct Score {
  std::vector<double> errors, rot, trans, us;  // errors: ADD(-S) / diameter (inf: no pose)
  int failures = 0;
  std::vector<int> correct_per_object;
};

/// The [K, H, W] maps of one object in sample `i` of a [N, C, H, W] tensor, without a copy.
template <typename T>
TensorView<const T, 3> object_maps(const torch::Tensor& out, const T* data, std::int64_t i, int first, int k) {
  const auto s = out.strides();
  const T* base = data + i * s[0] + first * s[1];
  return TensorView<const T, 3>(
      base, {k, static_cast<TensorIndex>(out.size(2)), static_cast<TensorIndex>(out.size(3))},
      {static_cast<TensorIndex>(s[1]), static_cast<TensorIndex>(s[2]), static_cast<TensorIndex>(s[3])});
}

bool write_picture(const std::string& path, const Manifest& m, const ModelObject& obj, const Frame& f,
                   const TensorView<const float, 3>& maps, const PipelineResult<double>& est) {
  const int w = f.sample.width, h = f.sample.height;
  const ex::ZoomWindow zoom{0, 0, 4};  // crop px -> picture px
  ex::Canvas crop(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t p =
          3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x));
      crop.at(x, y) = ex::Rgb{f.sample.rgb[p], f.sample.rgb[p + 1], f.sample.rgb[p + 2]};
    }
  ex::Canvas big = crop.upscaled(zoom.zoom);
  const PinholeCameraD cam = zoom.camera(f.sample.crop.crop_camera(m.camera));
  const BoundingBox<double> box = bounding_box(obj.mesh.vertices);
  if (est) ex::draw_box(big, cam, est.pose, box.min, box.max, ex::kBlue, 3.0);
  ex::draw_box(big, cam, f.sample.cam_T_obj, box.min, box.max, ex::kGreen, 3.0, 7.0);
  for (int k = 0; k < static_cast<int>(obj.keypoints.cols()); ++k) {
    const auto& kp = est.keypoints[static_cast<std::size_t>(k)];
    if (!kp.valid) continue;
    const Eigen::Vector2d c = f.sample.crop.image_to_crop(kp.xy);
    big.cross(zoom.x(c.x()), zoom.y(c.y()), 5, est.inliers[k] ? ex::kYellow : ex::kRed, 3);
  }
  // The network's maps beside the crop: 16 per column pair, scaled to the crop's height.
  const ex::Canvas grid =
      ex::heatmap_grid(maps, 4, std::max(1, (h * zoom.zoom) / (4 * static_cast<int>(maps.extent(1)) + 16)));
  ex::Canvas both(big.width() + grid.width() + 8, std::max(big.height(), grid.height()), ex::kWhite);
  both.paste(big, 0, 0);
  both.paste(grid, big.width() + 8, 0);
  char note[160] = "no pose: rejected";
  if (est)
    std::snprintf(note, sizeof note, "error: rotation %.2f deg, translation %.1f mm; ADD%s %.1f mm (10%% d: %.1f mm)",
                  rotation_error_deg(est.pose, f.sample.cam_T_obj), translation_error(est.pose, f.sample.cam_T_obj),
                  obj.symmetric ? "-S" : "", obj.model->add_or_adds(est.pose, f.sample.cam_T_obj).value_or(INFINITY),
                  obj.model->threshold(0.1));
  const ex::Canvas picture = ex::captioned(
      both,
      "HeatNet-small on a held-out " + obj.name + " crop, and its " + std::to_string(maps.extent(0)) + " heatmaps",
      {{ex::Marker::DashedLine, ex::kGreen, "true pose"},
       {ex::Marker::Line, ex::kBlue, "estimate (RGB, " + m.refinement_name + ")"},
       {ex::Marker::Cross, ex::kYellow, "keypoint, inlier"},
       {ex::Marker::Cross, ex::kRed, "outlier"}},
      note);
  return picture.write_png(path);
}

}  // namespace

int main(int argc, char** argv) {
  std::string model_dir = "models/heatnet-small", out = ".";
  int frames = 150, threads = 2;
  double require = 0;
  ex::Args args("libtorch_pose",
                "Runs the TorchScript heatmap network of --model on held-out rendered frames of each of its\n"
                "objects, estimates their poses with heatpose (RGB and RGB-D, default and paper pipelines)\n"
                "and prints ADD / ADD-S accuracy; writes network_frame.png to --out.");
  args.option("--model", model_dir, "folder with manifest.json and the model", "DIR")
      .option("--frames", frames, "held-out frames per object", 1, 100000)
      .option("--out", out, "folder for the picture (created if missing)", "DIR")
      .option("--threads", threads, "torch threads", 1, 256)
      .option("--require-accuracy", require, "exit 1 when the default RGB ADD(-S) accuracy is below this", 0.0, 1.0);
  if (const int exit_code = args.parse(argc, argv); exit_code >= 0) return exit_code;
  if (!ex::make_output_dir("libtorch_pose", out)) return 1;
  auto manifest = read_manifest(model_dir);
  if (!manifest) return std::fprintf(stderr, "libtorch_pose: %s\n", manifest.error().message.c_str()), 1;
  const Manifest& m = *manifest;
  at::set_num_threads(threads);
  torch::jit::script::Module net;
  try {
    net = torch::jit::load(m.model_file);
  } catch (const c10::Error& e) {
    return std::fprintf(stderr, "libtorch_pose: %s: cannot load the model (%s)\n", m.model_file.c_str(),
                        e.what_without_backtrace()),
           1;
  }
  net.eval();

  // The paper's comparison on this network: each decoder (the manifest's first, then argmax,
  // the authors', DARK, the library's default, and GaussianFit) with heatpose's default
  // pipeline and with the authors' RANSAC; then the default without the validity gate, on
  // fp16 maps, and RGB-D.
  std::vector<Config> configs;
  PipelineOptions<double> base;
  base.codec = m.codec;
  const std::pair<const char*, Refinement> decoders[] = {
      {"argmax", Refinement::Argmax}, {"DARK", Refinement::Dark}, {"GaussianFit", Refinement::GaussianFit}};
  const auto with_decoder = [&](std::string name, const PipelineOptions<double>& options, Refinement r, bool rgbd) {
    Config c{std::move(name), options, rgbd};
    c.options.codec.decoding.refinement = r;
    configs.push_back(c);
  };
  configs.push_back({"heatpose default, " + m.refinement_name + " (manifest)", base});
  for (const auto& [name, r] : decoders)
    if (r != m.codec.decoding.refinement) with_decoder(std::string("  with ") + name + " decoding", base, r, false);
  const PipelineOptions<double> paper = PipelineOptions<double>::paper(m.codec);
  for (const auto& [name, r] : decoders)
    with_decoder(std::string("paper RANSAC (4px/100it), ") + name + (r == Refinement::Argmax ? " (the paper's)" : ""),
                 paper, r, false);
  Config no_gate{"  validity gate off", base};
  no_gate.options.pose.gate.min_inliers = 4, no_gate.options.pose.gate.min_inlier_fraction = 0;
  no_gate.options.pose.gate.min_spread_fraction = 0, no_gate.options.pose.gate.view_margin = -1;
  configs.push_back(no_gate);
  Config half{"  fp16 maps (the output tensor in half)", base};
  half.half = true;
  configs.push_back(half);
  configs.push_back({"heatpose default + depth (RGB-D)", base, true});
  for (const auto& [name, r] : decoders)
    if (r != m.codec.decoding.refinement)
      with_decoder(std::string("  with ") + name + " decoding, + depth", base, r, true);
  configs.push_back({"paper + depth", paper, true});

  std::printf(
      "model %s: input %dx%d, maps %dx%d (sigma %.1f, %s decoding), %zu objects; %d held-out frames each "
      "(seed %llu)\n",
      m.model_file.c_str(), m.width, m.height, m.codec.heatmap_width, m.codec.heatmap_height, m.codec.sigma,
      m.refinement_name.c_str(), m.objects.size(), frames, static_cast<unsigned long long>(m.heldout_seed));
  std::vector<Score> scores(configs.size());
  for (Score& s : scores) s.correct_per_object.assign(m.objects.size(), 0);
  std::vector<RgbdWorkspace<double>> workspaces(configs.size());
  double network_ms = 0;
  int network_frames = 0;
  const int batch = 16;
  bool picture_written = false;
  std::string picture_path = out + "/network_frame.png";
  c10::InferenceMode inference;
  for (std::size_t o = 0; o < m.objects.size(); ++o) {
    const ModelObject& obj = m.objects[o];
    const int k = static_cast<int>(obj.keypoints.cols());
    synth::TrainingSampleOptions<double> sample_options;
    sample_options.canonical_z_symmetry = obj.canonical;
    sample_options.crop_padding = m.padding;
    sample_options.image_width = m.image_width, sample_options.image_height = m.image_height;
    for (int first = 0; first < frames; first += batch) {
      const int n = std::min(batch, frames - first);
      std::vector<Frame> batch_frames;
      torch::Tensor input = torch::empty({n, 3, m.height, m.width});
      for (int i = 0; i < n; ++i) {
        auto rng = synth::training_sample_rng(m.heldout_seed + o, static_cast<std::uint64_t>(first + i));
        auto s = synth::make_training_sample(obj.mesh.vertices, obj.mesh.faces, obj.keypoints, m.camera, m.width,
                                             m.height, sample_options, rng);
        if (!s) return std::fprintf(stderr, "libtorch_pose: %s\n", s.error().message.c_str()), 1;
        Frame f{std::move(*s), {}};
        synth::RasterOptions<double> raster;
        raster.width = m.image_width, raster.height = m.image_height;
        auto full = synth::render_mesh(obj.mesh, f.sample.cam_T_obj, m.camera, raster);
        if (!full) return std::fprintf(stderr, "libtorch_pose: %s\n", full.error().message.c_str()), 1;
        f.depth = std::move(full->depth);
        synth::add_depth_noise(f.depth, 1.5, 0.02, rng);
        const torch::Tensor rgb = torch::from_blob(f.sample.rgb.data(), {m.height, m.width, 3}, torch::kUInt8);
        input[i].copy_(rgb.permute({2, 0, 1}).to(torch::kFloat).div(255.0).sub(m.mean).div(m.std));
        batch_frames.push_back(std::move(f));
      }
      const auto t0 = std::chrono::steady_clock::now();
      const torch::Tensor output = net.forward({input}).toTensor();
      network_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      network_frames += n;
      if (output.dim() != 4 || output.size(0) != n || output.size(2) != m.codec.heatmap_height ||
          output.size(3) != m.codec.heatmap_width || output.scalar_type() != torch::kFloat)
        return std::fprintf(stderr, "libtorch_pose: the network's output is not [N, C, %d, %d] float\n",
                            m.codec.heatmap_height, m.codec.heatmap_width),
               1;
      if (obj.first_channel + k > output.size(1))
        return std::fprintf(stderr, "libtorch_pose: object %s needs channels beyond the output's\n", obj.name.c_str()),
               1;
      const torch::Tensor output_half = output.to(torch::kHalf);
      const float* data = output.data_ptr<float>();
      const Float16* half_data = reinterpret_cast<const Float16*>(output_half.data_ptr<at::Half>());
      for (int i = 0; i < n; ++i) {
        const Frame& f = batch_frames[static_cast<std::size_t>(i)];
        const TensorView<const float, 3> maps = object_maps(output, data, i, obj.first_channel, k);
        const TensorView<const Float16, 3> maps_half = object_maps(output_half, half_data, i, obj.first_channel, k);
        const TensorView<const float, 2> depth(f.depth.data(), {m.image_height, m.image_width});
        for (std::size_t c = 0; c < configs.size(); ++c) {
          const Config& config = configs[c];
          const auto t1 = std::chrono::steady_clock::now();
          const PipelineResult<double> est =
              config.rgbd ? estimate_pose(maps, f.sample.crop, m.camera, obj.keypoints, depth, config.options,
                                          DepthOptions<double>{}, workspaces[c])
              : config.half
                  ? estimate_pose(maps_half, f.sample.crop, m.camera, obj.keypoints, config.options, workspaces[c].rgb)
                  : estimate_pose(maps, f.sample.crop, m.camera, obj.keypoints, config.options, workspaces[c].rgb);
          Score& s = scores[c];
          s.us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t1).count());
          double e = INFINITY;
          if (est) {
            e = obj.model->add_or_adds(est.pose, f.sample.cam_T_obj).value_or(INFINITY) / obj.model->diameter();
            s.rot.push_back(rotation_error_deg(est.pose, f.sample.cam_T_obj));
            s.trans.push_back(translation_error(est.pose, f.sample.cam_T_obj));
          } else {
            ++s.failures;
          }
          s.errors.push_back(e);
          s.correct_per_object[o] += e < 0.1 ? 1 : 0;
          if (c == 0 && o == 0 && first == 0 && i == 0) {
            if (!write_picture(picture_path, m, obj, f, maps, est))
              return std::fprintf(stderr, "libtorch_pose: cannot write %s\n", ex::shown_path(picture_path).c_str()), 1;
            picture_written = true;
          }
        }
      }
    }
  }

  std::printf("\n| pipeline on the network's maps |");
  for (const ModelObject& obj : m.objects)
    std::printf(" %s %s < 10%% d |", obj.name.c_str(), obj.symmetric ? "ADD-S" : "ADD");
  std::printf(" mean | median rot (deg) | median trans (mm) | no pose | geometry (us/frame) |\n|---|");
  for (std::size_t o = 0; o < m.objects.size(); ++o) std::printf("---|");
  std::printf("---|---|---|---|---|\n");
  for (std::size_t c = 0; c < configs.size(); ++c) {
    const Score& s = scores[c];
    std::printf("| %s |", configs[c].name.c_str());
    double mean = 0;
    for (std::size_t o = 0; o < m.objects.size(); ++o) {
      const double a = 100.0 * s.correct_per_object[o] / frames;
      mean += a / static_cast<double>(m.objects.size());
      std::printf(" %.1f%% |", a);
    }
    std::printf(" %.1f%% | %.2f | %.2f | %d | %.0f |\n", mean, ex::median(s.rot), ex::median(s.trans), s.failures,
                ex::median(s.us));
  }
  // What decoder_mismatch says of each decoder that is not the codec's matched one.
  for (const auto& [name, r] : decoders)
    if (const DecoderMismatch why = decoder_mismatch(m.codec, r); why != DecoderMismatch::None)
      std::printf("\n%s on this codec (%s targets, %s recorded): %s", name,
                  m.codec.target.peak_on_pixel ? "peak-on-pixel" : "sub-pixel", m.refinement_name.c_str(),
                  to_string(why));
  std::printf("\n");
  std::printf("\nnetwork: %.1f ms per frame (batches of %d, %d torch threads, CPU); geometry above, per frame\n",
              network_ms / network_frames, batch, threads);
  if (picture_written) std::printf("wrote %s\n", ex::shown_path(picture_path).c_str());
  const Score& d = scores[0];
  int correct = 0;
  for (const int c : d.correct_per_object) correct += c;
  const double accuracy = static_cast<double>(correct) / static_cast<double>(d.errors.size());
  std::printf("network: heatnet-small ADD accuracy %.1f%% on %zu held-out frames (", 100 * accuracy, d.errors.size());
  for (std::size_t o = 0; o < m.objects.size(); ++o)
    std::printf("%s%s %s %.1f%%", o ? ", " : "", m.objects[o].name.c_str(), m.objects[o].symmetric ? "ADD-S" : "ADD",
                100.0 * d.correct_per_object[o] / frames);
  std::printf("; heatpose default pipeline, %s decoding, RGB)\n", m.refinement_name.c_str());
  if (accuracy < require) {
    std::fprintf(stderr, "libtorch_pose: accuracy %.3f is below --require-accuracy %.3f\n", accuracy, require);
    return 1;
  }
  return 0;
}
