// evaluate_bop: scores BOP-format pose estimates as bop_toolkit's eval_bop19_pose.py does
// (AR_VSD, AR_MSSD, AR_MSPD and the BOP19 AR, pooled over the dataset's targets), and per
// object the LINEMOD-style ADD(-S) < 10% d, ADD-S AUC, 2D projection and 5 cm 5 deg (the
// last two with the object's symmetries, as MSSD/MSPD); writes the ADD(-S) recall curve as
// an SVG plot (--out DIR/recall_curve.svg, or --plot FILE).
//
//   evaluate_bop --make-sample DIR           # writes a small BOP-format dataset + results
//   evaluate_bop --dataset DIR [--results FILE.csv] [--split test] [--out DIR] [--plot FILE]
//                [--dataset-name lmo] [--image-width N] [--symmetric 10,11]
//                [--visib-gt-min X] [--no-vsd]
//   evaluate_bop --help                      # every option with its default
//
// Object names in the table: models_info.json's optional "name" (a heatpose extension that
// bop_toolkit ignores), else LINEMOD's names for lm / lmo, else obj_000001 and so on.
//
// bop_toolkit's rules (include/heatpose/metrics/bop_evaluation.hpp): models from
// models_eval/ (models/ if absent); targets from test_targets_bop19.json (every instance if
// absent), each with its inst_count best-scored estimates; valid ground truths the
// inst_count most visible ones (scene_gt_info.json's visib_fract; --visib-gt-min X >= 0
// keeps those with visib_fract >= X instead); per image and object, estimates in score
// order each match the free valid ground truth with the lowest error below the threshold;
// MSPD errors scaled by 640 / the dataset's test image width (--image-width, else
// bop_toolkit's table by dataset name, the directory's name unless --dataset-name, else the
// width of the first depth image, read from its header even with --no-vsd; an error when
// none of these gives it); VSD from the depth images (<split>/<scene>/depth/<im>.png, 16-bit,
// times scene_camera's depth_scale) and the model rendered by heatpose's rasterizer.
// ADD-S objects: --symmetric, else bop_toolkit's per-dataset list (lm: 3, 7, 10, 11; lmo:
// 10, 11; ...).
//
// The Python scorer, `python3 -m heatpose.bop` (python/heatpose/bop.py), takes the same
// arguments with the same defaults and prints the same numbers (python/tests/test_bop.py
// compares the two); keep them in step.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/args.hpp"
#include "common/svg_plot.hpp"
#include "heatpose/io/mesh.hpp"
#include "heatpose/io/ply.hpp"
#include "heatpose/metrics/accuracy_table.hpp"
#include "heatpose/metrics/bop.hpp"
#include "heatpose/metrics/bop_evaluation.hpp"
#include "heatpose/metrics/bop_results.hpp"
#include "heatpose/metrics/errors.hpp"
#include "heatpose/metrics/object_model.hpp"
#include "heatpose/metrics/recall.hpp"
#include "heatpose/spatial/points.hpp"
#include "heatpose/metrics/vsd.hpp"
#include "heatpose/synth/render.hpp"

#if defined(HEATPOSE_HAVE_PNG) && HEATPOSE_HAVE_PNG
#include <png.h>
#endif

namespace fs = std::filesystem;
using json = nlohmann::json;
using heatpose::PoseD;

namespace {

bool read_text(const std::string& path, std::string& text, std::string& error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    error = path + ": cannot open the file";
    return false;
  }
  std::ostringstream s;
  s << f.rdbuf();
  text = s.str();
  return true;
}

int line_at(const std::string& text, std::size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
}

/// The line of the first `"key":` in the text (top-level BOP keys are unique), else 1.
int line_of_key(const std::string& text, const std::string& key) {
  const std::string quoted = "\"" + key + "\"";
  for (std::size_t at = text.find(quoted); at != std::string::npos; at = text.find(quoted, at + 1)) {
    std::size_t k = at + quoted.size();
    while (k < text.size() && (text[k] == ' ' || text[k] == '\t' || text[k] == '\r' || text[k] == '\n')) ++k;
    if (k < text.size() && text[k] == ':') return line_at(text, at);
  }
  return 1;
}

/// A JSON file with the text kept for line numbers in messages.
struct JsonFile {
  std::string path, text;
  json value;
  std::string where(const std::string& key) const { return path + ":" + std::to_string(line_of_key(text, key)); }
};

bool load_json(const std::string& path, JsonFile& out, std::string& error) {
  out.path = path;
  if (!read_text(path, out.text, error)) return false;
  try {
    out.value = json::parse(out.text);
  } catch (const json::parse_error& e) {
    error = path + ":" + std::to_string(line_at(out.text, e.byte == 0 ? 0 : e.byte - 1)) + ": malformed JSON (" +
            e.what() + ")";
    return false;
  }
  if (!out.value.is_object()) {
    error = path + ":1: expected a JSON object at the top level";
    return false;
  }
  return true;
}

bool numbers(const json& j, std::size_t count, std::vector<double>& out) {
  if (!j.is_array() || j.size() != count) return false;
  out.clear();
  for (const json& v : j) {
    if (!v.is_number()) return false;
    out.push_back(v.get<double>());
  }
  return true;
}

bool parse_int_key(const std::string& key, int& value) {
  char* end = nullptr;
  const long v = std::strtol(key.c_str(), &end, 10);
  if (key.empty() || *end != '\0' || v < 0 || v > std::numeric_limits<int>::max()) return false;
  value = static_cast<int>(v);
  return true;
}

struct ObjectInfo {
  double diameter = 0;
  std::string name;  // models_info.json's optional "name" (heatpose's extension), else empty
  std::vector<PoseD> discrete;
  std::vector<heatpose::ContinuousSymmetry<double>> continuous;
  bool symmetric() const { return !discrete.empty() || !continuous.empty(); }
};

bool read_models_info(const std::string& path, std::map<int, ObjectInfo>& objects, std::string& error) {
  JsonFile f;
  if (!load_json(path, f, error)) return false;
  for (auto it = f.value.begin(); it != f.value.end(); ++it) {
    int id = 0;
    if (!parse_int_key(it.key(), id))
      return error = f.where(it.key()) + ": object key '" + it.key() + "' is not an id", false;
    const json& o = it.value();
    ObjectInfo info;
    if (!o.is_object() || !o.contains("diameter") || !o["diameter"].is_number() || !(o["diameter"].get<double>() > 0))
      return error = f.where(it.key()) + ": object " + it.key() + " needs a positive \"diameter\"", false;
    info.diameter = o["diameter"].get<double>();
    if (o.contains("name")) {
      if (!o["name"].is_string())
        return error = f.where(it.key()) + ": object " + it.key() + ": \"name\" must be a string", false;
      info.name = o["name"].get<std::string>();
    }
    std::vector<double> v;
    if (o.contains("symmetries_discrete")) {
      if (!o["symmetries_discrete"].is_array())
        return error = f.where(it.key()) + ": object " + it.key() + ": symmetries_discrete must be a list", false;
      for (const json& s : o["symmetries_discrete"]) {
        if (!numbers(s, 16, v))
          return error = f.where(it.key()) + ": object " + it.key() + ": a discrete symmetry must be 16 numbers", false;
        Eigen::Matrix4d m;
        for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = v[static_cast<std::size_t>(k)];
        info.discrete.emplace_back(m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>());
      }
    }
    if (o.contains("symmetries_continuous")) {
      if (!o["symmetries_continuous"].is_array())
        return error = f.where(it.key()) + ": object " + it.key() + ": symmetries_continuous must be a list", false;
      for (const json& s : o["symmetries_continuous"]) {
        std::vector<double> offset;
        if (!s.is_object() || !s.contains("axis") || !s.contains("offset") || !numbers(s["axis"], 3, v) ||
            !numbers(s["offset"], 3, offset))
          return error = f.where(it.key()) + ": object " + it.key() +
                         ": a continuous symmetry needs 3-number axis and offset",
                 false;
        heatpose::ContinuousSymmetry<double> c;
        c.axis = Eigen::Vector3d(v[0], v[1], v[2]);
        c.offset = Eigen::Vector3d(offset[0], offset[1], offset[2]);
        info.continuous.push_back(c);
      }
    }
    objects[id] = info;
  }
  return true;
}

struct GtInstance {
  int scene_id, im_id, obj_id;
  PoseD pose;
  heatpose::PinholeCameraD camera;
};

bool read_scene(const fs::path& scene_dir, int scene_id, std::vector<GtInstance>& out, std::string& error) {
  JsonFile gt, cam;
  if (!load_json((scene_dir / "scene_gt.json").string(), gt, error)) return false;
  if (!load_json((scene_dir / "scene_camera.json").string(), cam, error)) return false;
  for (auto it = gt.value.begin(); it != gt.value.end(); ++it) {
    int im_id = 0;
    if (!parse_int_key(it.key(), im_id))
      return error = gt.where(it.key()) + ": image key '" + it.key() + "' is not an id", false;
    std::vector<double> k;
    if (!cam.value.contains(it.key()) || !cam.value[it.key()].is_object() ||
        !numbers(cam.value[it.key()].value("cam_K", json()), 9, k))
      return error = cam.path + ":" + std::to_string(line_of_key(cam.text, it.key())) + ": image " + it.key() +
                     " needs \"cam_K\" (9 numbers)",
             false;
    const heatpose::PinholeCameraD camera{k[0], k[4], k[2], k[5]};
    if (!it.value().is_array())
      return error = gt.where(it.key()) + ": image " + it.key() + " must hold a list of annotations", false;
    int index = 0;
    for (const json& a : it.value()) {
      std::vector<double> r, t;
      const std::string what = gt.where(it.key()) + ": image " + it.key() + ", annotation " + std::to_string(index++);
      if (!a.is_object() || !numbers(a.value("cam_R_m2c", json()), 9, r) ||
          !numbers(a.value("cam_t_m2c", json()), 3, t) || !a.contains("obj_id") || !a["obj_id"].is_number_integer())
        return error = what + ": needs cam_R_m2c (9 numbers), cam_t_m2c (3 numbers) and an integer obj_id", false;
      Eigen::Matrix3d R;
      for (int q = 0; q < 9; ++q) R(q / 3, q % 3) = r[static_cast<std::size_t>(q)];
      out.push_back({scene_id, im_id, a["obj_id"].get<int>(), PoseD(R, Eigen::Vector3d(t[0], t[1], t[2])), camera});
    }
  }
  return true;
}

// ----------------------------------------------------------------------------------------
// Depth images (16-bit PNG, BOP's format), read and written with libpng when it is found.

#if defined(HEATPOSE_HAVE_PNG) && HEATPOSE_HAVE_PNG
bool read_depth_png(const std::string& path, double scale, std::vector<float>& depth, int& width, int& height,
                    std::string& error) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return error = path + ": " + image.message, false;
  image.format = PNG_FORMAT_LINEAR_Y;  // 16-bit grey, no gamma change for 16-bit input
  std::vector<png_uint_16> pixels(PNG_IMAGE_SIZE(image) / 2);
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr))
    return error = path + ": " + image.message, false;
  width = static_cast<int>(image.width), height = static_cast<int>(image.height);
  depth.resize(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) depth[i] = static_cast<float>(pixels[i]) * static_cast<float>(scale);
  return true;
}

/// The width of a PNG from its header alone (no pixels decoded).
bool png_width(const std::string& path, int& width, std::string& error) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return error = path + ": " + image.message, false;
  width = static_cast<int>(image.width);
  png_image_free(&image);
  return true;
}

bool write_depth_png(const std::string& path, const std::vector<float>& depth_mm, int width, int height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width), image.height = static_cast<png_uint_32>(height);
  image.format = PNG_FORMAT_LINEAR_Y;
  std::vector<png_uint_16> pixels(depth_mm.size());
  for (std::size_t i = 0; i < depth_mm.size(); ++i)
    pixels[i] = static_cast<png_uint_16>(std::lround(std::clamp(depth_mm[i], 0.f, 65535.f)));
  return png_image_write_to_file(&image, path.c_str(), 0, pixels.data(), 0, nullptr) != 0;
}
#endif

// ----------------------------------------------------------------------------------------
// --make-sample: a small BOP-format dataset written by code.

heatpose::MeshD box_with_nose() {  // asymmetric: a 80x50x30 box with a 20 mm bump on one face
  heatpose::MeshD m;
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  auto box = [&](Eigen::Vector3d lo, Eigen::Vector3d hi, int n) {
    // Surface grid of n x n per face, so the model has many vertices (as scanned models do).
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        const int base = static_cast<int>(v.size());
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        for (int i = 0; i <= n; ++i)
          for (int j = 0; j <= n; ++j) {
            Eigen::Vector3d p;
            p[axis] = side ? hi[axis] : lo[axis];
            p[a1] = lo[a1] + (hi[a1] - lo[a1]) * i / n;
            p[a2] = lo[a2] + (hi[a2] - lo[a2]) * j / n;
            v.push_back(p);
          }
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            const int c = base + i * (n + 1) + j;
            f.emplace_back(c, c + n + 1, c + 1);
            f.emplace_back(c + 1, c + n + 1, c + n + 2);
          }
      }
  };
  box(Eigen::Vector3d(-40, -25, -15), Eigen::Vector3d(40, 25, 15), 12);
  box(Eigen::Vector3d(25, 5, 15), Eigen::Vector3d(40, 20, 35), 4);
  m.vertices.resize(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.vertices.col(static_cast<Eigen::Index>(i)) = v[i];
  m.faces.resize(3, static_cast<Eigen::Index>(f.size()));
  for (std::size_t i = 0; i < f.size(); ++i) m.faces.col(static_cast<Eigen::Index>(i)) = f[i];
  return m;
}

heatpose::MeshD cylinder() {  // symmetric about z: radius 30, height 90
  heatpose::MeshD m;
  const int rings = 30, segments = 72;
  m.vertices.resize(3, rings * segments);
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * 3.14159265358979323846 * s / segments;
      m.vertices.col(r * segments + s) =
          Eigen::Vector3d(30 * std::cos(a), 30 * std::sin(a), -45 + 90.0 * r / (rings - 1));
    }
  m.faces.resize(3, 2 * (rings - 1) * segments);
  int k = 0;
  for (int r = 0; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = r * segments + s, b = r * segments + (s + 1) % segments;
      m.faces.col(k++) = Eigen::Vector3i(a, b, a + segments);
      m.faces.col(k++) = Eigen::Vector3i(b, b + segments, a + segments);
    }
  return m;
}

json pose_json(const PoseD& p, int obj_id) {
  json a;
  a["cam_R_m2c"] = std::vector<double>{p.R(0, 0), p.R(0, 1), p.R(0, 2), p.R(1, 0), p.R(1, 1),
                                       p.R(1, 2), p.R(2, 0), p.R(2, 1), p.R(2, 2)};
  a["cam_t_m2c"] = std::vector<double>{p.t.x(), p.t.y(), p.t.z()};
  a["obj_id"] = obj_id;
  return a;
}

bool write_text(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  return static_cast<bool>(f);
}

/// `text` as one shell word (single-quoted when it holds anything but [A-Za-z0-9_./+:=-]).
std::string shell_word(const std::string& text) {
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("_./+:=-", c) != nullptr;
  });
  if (plain) return text;
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

/// `program` is how to run this tool again (printed in the next command).
int make_sample(const fs::path& dir, const std::string& program) {
  std::error_code ec;
  fs::create_directories(dir / "models", ec);
  fs::create_directories(dir / "models_eval", ec);
  fs::create_directories(dir / "test" / "000001" / "depth", ec);
  if (ec) return std::fprintf(stderr, "%s: %s\n", dir.string().c_str(), ec.message().c_str()), 1;
  const heatpose::MeshD meshes[2] = {box_with_nose(), cylinder()};
  const char* const names[2] = {"box with nose", "cylinder"};
  json info;
  for (int k = 0; k < 2; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "obj_%06d.ply", k + 1);
    for (const char* folder : {"models", "models_eval"})
      if (heatpose::Status s = heatpose::write_ply((dir / folder / name).string(), meshes[k]); !s)
        return std::fprintf(stderr, "%s\n", s.error().message.c_str()), 1;
    json o;
    o["name"] = names[k];  // heatpose's extension: the name in evaluate_bop's table
    o["diameter"] = heatpose::point_diameter(meshes[k].vertices);
    const heatpose::BoundingBox<double> bb = heatpose::bounding_box(meshes[k].vertices);
    o["min_x"] = bb.min.x(), o["min_y"] = bb.min.y(), o["min_z"] = bb.min.z();
    o["size_x"] = bb.max.x() - bb.min.x(), o["size_y"] = bb.max.y() - bb.min.y(), o["size_z"] = bb.max.z() - bb.min.z();
    if (k == 1) o["symmetries_continuous"] = json::array({{{"axis", {0, 0, 1}}, {"offset", {0, 0, 0}}}});
    info[std::to_string(k + 1)] = o;
  }
  std::mt19937 rng(2024);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  json scene_gt, scene_camera, scene_gt_info, targets = json::array();
  std::vector<heatpose::BopEstimate<double>> results;
  const auto cam = heatpose::linemod_camera<double>();
  const int width = 640, height = 480;
  for (int im = 0; im < 40; ++im) {
    json annotations = json::array();
    std::vector<std::pair<int, PoseD>> instances;  // (obj_id, pose)
    // Object 1 twice in every fourth image (BOP's matching decides which estimate is whose).
    const int copies = im % 4 == 0 ? 2 : 1;
    for (int c = 0; c < copies; ++c) {
      const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      instances.push_back(
          {1, PoseD(Eigen::AngleAxisd(3.0 * u(rng), axis).toRotationMatrix(),
                    Eigen::Vector3d(-60 - 120 * c + 15 * g(rng), 40 * (c - 0.5) + 10 * g(rng), 700 + 100 * u(rng)))});
    }
    {
      const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      instances.push_back({2, PoseD(Eigen::AngleAxisd(3.0 * u(rng), axis).toRotationMatrix(),
                                    Eigen::Vector3d(90 + 15 * g(rng), 15 * g(rng), 700 + 100 * u(rng)))});
    }
    // Depth: every instance rendered, nearest surface wins, on a table plane at 1200 mm.
    std::vector<float> scene_depth(static_cast<std::size_t>(width * height), 1200.f);
    std::vector<std::vector<float>> alone;
    heatpose::synth::RasterOptions<double> raster;
    raster.width = width, raster.height = height;
    for (const auto& [obj, pose] : instances) {
      const auto view = heatpose::synth::render_mesh(meshes[obj - 1], pose, cam, raster);
      if (!view) return std::fprintf(stderr, "%s\n", view.error().message.c_str()), 1;
      alone.push_back(view->depth);
      for (std::size_t i = 0; i < scene_depth.size(); ++i)
        if (view->depth[i] > 0 && view->depth[i] < scene_depth[i]) scene_depth[i] = view->depth[i];
    }
    json gt_info = json::array();
    std::map<int, int> inst_count;
    for (std::size_t k = 0; k < instances.size(); ++k) {
      const auto& [obj, truth] = instances[k];
      annotations.push_back(pose_json(truth, obj));
      std::size_t all = 0, visible = 0;  // BOP's visib_fract: px_count_visib / px_count_all, delta 15 mm
      for (std::size_t i = 0; i < scene_depth.size(); ++i)
        if (alone[k][i] > 0) all += 1, visible += alone[k][i] - scene_depth[i] <= 15.f ? 1 : 0;
      const double fract = all > 0 ? static_cast<double>(visible) / static_cast<double>(all) : 0.0;
      gt_info.push_back({{"px_count_all", all}, {"px_count_visib", visible}, {"visib_fract", fract}});
      if (fract >= 0.1) ++inst_count[obj];
      if (u(rng) < 0.05) continue;  // a missed detection
      // Errors spread around the 10%-of-diameter limit (~10 mm): a few degrees, a few mm.
      const double level = 0.5 + 2.5 * u(rng);
      const Eigen::Vector3d w = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      PoseD estimate(Eigen::AngleAxisd(0.02 * level * std::abs(g(rng)), w).toRotationMatrix() * truth.R,
                     truth.t + level * Eigen::Vector3d(2 * g(rng), 2 * g(rng), 6 * g(rng)));
      if (obj == 2)  // the cylinder may come out turned about its axis: right for ADD-S and MSSD
        estimate.R = estimate.R * Eigen::AngleAxisd(6.283 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      heatpose::BopEstimate<double> e;
      e.scene_id = 1, e.im_id = im, e.obj_id = obj, e.score = u(rng), e.pose = estimate, e.time = 0.02;
      results.push_back(e);
    }
    for (const auto& [obj, n] : inst_count)
      targets.push_back({{"scene_id", 1}, {"im_id", im}, {"obj_id", obj}, {"inst_count", n}});
    scene_gt[std::to_string(im)] = annotations;
    scene_gt_info[std::to_string(im)] = gt_info;
    scene_camera[std::to_string(im)] = {{"cam_K", {cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1}},
                                        {"depth_scale", 1.0}};
#if defined(HEATPOSE_HAVE_PNG) && HEATPOSE_HAVE_PNG
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", im);
    if (!write_depth_png((dir / "test" / "000001" / "depth" / name).string(), scene_depth, width, height))
      return std::fprintf(stderr, "%s: cannot write a depth image\n", dir.string().c_str()), 1;
#endif
  }
  if (!write_text(dir / "models" / "models_info.json", info.dump(2)) ||
      !write_text(dir / "models_eval" / "models_info.json", info.dump(2)) ||
      !write_text(dir / "test_targets_bop19.json", targets.dump(2)) ||
      !write_text(dir / "test" / "000001" / "scene_gt.json", scene_gt.dump(2)) ||
      !write_text(dir / "test" / "000001" / "scene_gt_info.json", scene_gt_info.dump(2)) ||
      !write_text(dir / "test" / "000001" / "scene_camera.json", scene_camera.dump(2)) ||
      !write_text(dir / "results.csv", heatpose::format_bop_results_csv(results)))
    return std::fprintf(stderr, "%s: cannot write the sample\n", dir.string().c_str()), 1;
  const std::string shown = heatpose_examples::shown_path(dir);
  std::printf(
      "wrote a BOP-format sample to %s (2 objects, 40 images, object 1 twice in every fourth); now run\n"
      "  %s --dataset %s --symmetric 2\n",
      shown.c_str(), shell_word(program).c_str(), shell_word(shown).c_str());
  return 0;
}

// ----------------------------------------------------------------------------------------
// Evaluation: bop_toolkit's eval_calc_errors + eval_calc_scores + eval_bop19_pose.

struct ImageData {
  heatpose::PinholeCameraD camera;
  double depth_scale = 1;
  std::vector<GtInstance> gts;  // gt_id order
};

bool read_targets(const fs::path& path, std::vector<heatpose::BopTarget>& targets, std::string& error) {
  std::string text;
  if (!read_text(path.string(), text, error)) return false;
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    return error = path.string() + ": malformed JSON (" + e.what() + ")", false;
  }
  if (!j.is_array()) return error = path.string() + ": expected a list of targets", false;
  for (const json& t : j) {
    if (!t.is_object() || !t.contains("scene_id") || !t.contains("im_id") || !t.contains("obj_id") ||
        !t.contains("inst_count") || !t["scene_id"].is_number_integer() || !t["im_id"].is_number_integer() ||
        !t["obj_id"].is_number_integer() || !t["inst_count"].is_number_integer())
      return error = path.string() + ": target " + std::to_string(targets.size()) +
                     " needs integer scene_id, im_id, obj_id and inst_count",
             false;
    targets.push_back(
        {t["scene_id"].get<int>(), t["im_id"].get<int>(), t["obj_id"].get<int>(), t["inst_count"].get<int>()});
  }
  return true;
}

/// visib_fract per (image, gt_id) from scene_gt_info.json; false (and no error) when absent.
bool read_gt_info(const fs::path& scene_dir, std::map<int, std::vector<double>>& visib, std::string& error) {
  const fs::path path = scene_dir / "scene_gt_info.json";
  if (!fs::exists(path)) return false;
  JsonFile f;
  if (!load_json(path.string(), f, error)) return false;
  for (auto it = f.value.begin(); it != f.value.end(); ++it) {
    int im_id = 0;
    if (!parse_int_key(it.key(), im_id) || !it.value().is_array())
      return error = f.where(it.key()) + ": image " + it.key() + " must hold a list", false;
    for (const json& a : it.value()) {
      if (!a.is_object() || !a.contains("visib_fract") || !a["visib_fract"].is_number())
        return error = f.where(it.key()) + ": image " + it.key() + ": every entry needs visib_fract", false;
      visib[im_id].push_back(a["visib_fract"].get<double>());
    }
  }
  return true;
}

std::string dataset_name_of(const fs::path& dataset) {
  fs::path p = dataset;
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

struct Options {
  std::string split = "test", plot, dataset_name;
  std::vector<int> symmetric;  // --symmetric's ids
  bool symmetric_given = false;
  int image_width = 0;
  double visib_gt_min = -1;
  bool vsd = true;
};

/// The name in the per-object table: models_info.json's "name", else LINEMOD's for lm / lmo,
/// else obj_000001 and so on.
std::string object_name(int id, const ObjectInfo& info, const std::string& dataset_name) {
  static const char* const linemod[] = {"ape",  "benchvise", "bowl", "cam",         "can",  "cat",  "cup",  "driller",
                                        "duck", "eggbox",    "glue", "holepuncher", "iron", "lamp", "phone"};
  std::string name = info.name;
  if (name.empty() && (dataset_name == "lm" || dataset_name == "lmo") && id >= 1 && id <= 15) name = linemod[id - 1];
  if (name.empty()) {
    char fallback[32];
    std::snprintf(fallback, sizeof fallback, "obj_%06d", id);
    name = fallback;
  }
  std::string cell;  // a "|" would split the Markdown cell
  for (char c : name) cell += c == '|' ? std::string("\\|") : std::string(1, c);
  return cell;
}

int evaluate(const fs::path& dataset, const std::string& results_path, Options opt) {
  using heatpose::BopErrorRecord;
  std::string error;
  if (opt.dataset_name.empty()) opt.dataset_name = dataset_name_of(dataset);
  // Models: models_eval/ as bop_toolkit scores (models/ if a dataset has no models_eval/).
  const fs::path models_dir = fs::exists(dataset / "models_eval") ? dataset / "models_eval" : dataset / "models";
  std::map<int, ObjectInfo> info;
  if (!read_models_info((models_dir / "models_info.json").string(), info, error))
    return std::fprintf(stderr, "error: %s\n", error.c_str()), 1;
  const auto estimates = heatpose::read_bop_results_csv<double>(results_path);
  if (!estimates) return std::fprintf(stderr, "error: %s\n", estimates.error().message.c_str()), 1;

  // Symmetric objects (ADD-S in the ADD(-S) column): --symmetric, else the dataset's list.
  std::vector<int> symmetric_ids = heatpose::bop_symmetric_object_ids(opt.dataset_name);
  std::string symmetric_source = "bop_toolkit's list for '" + opt.dataset_name + "'";
  if (opt.symmetric_given) {
    symmetric_ids = opt.symmetric;
    symmetric_source = "--symmetric";
  } else if (heatpose::bop_test_image_width(opt.dataset_name) == 0) {
    symmetric_source = "none: '" + opt.dataset_name + "' is not a known BOP dataset (pass --symmetric)";
  }

  // Ground truth, cameras, visibility; targets (test_targets_bop19.json, else every instance).
  std::map<std::pair<int, int>, ImageData> images;
  heatpose::BopGroundTruths gt_table;
  bool have_gt_info = true;
  std::error_code ec;
  std::vector<fs::path> scenes;
  for (const auto& entry : fs::directory_iterator(dataset / opt.split, ec))
    if (entry.is_directory()) scenes.push_back(entry.path());
  if (ec)
    return std::fprintf(stderr, "error: %s: %s\n", (dataset / opt.split).string().c_str(), ec.message().c_str()), 1;
  std::sort(scenes.begin(), scenes.end());
  for (const fs::path& s : scenes) {
    int scene_id = 0;
    if (!parse_int_key(s.filename().string(), scene_id)) continue;
    std::vector<GtInstance> gts;
    if (!read_scene(s, scene_id, gts, error)) return std::fprintf(stderr, "error: %s\n", error.c_str()), 1;
    std::map<int, std::vector<double>> visib;
    const bool found = read_gt_info(s, visib, error);
    if (!error.empty()) return std::fprintf(stderr, "error: %s\n", error.c_str()), 1;
    have_gt_info = have_gt_info && found;
    JsonFile cam;
    if (!load_json((s / "scene_camera.json").string(), cam, error))
      return std::fprintf(stderr, "error: %s\n", error.c_str()), 1;
    for (const GtInstance& g : gts) {
      ImageData& im = images[{scene_id, g.im_id}];
      im.camera = g.camera;
      const json& c = cam.value[std::to_string(g.im_id)];
      if (c.contains("depth_scale") && c["depth_scale"].is_number()) im.depth_scale = c["depth_scale"].get<double>();
      const std::size_t gt_id = im.gts.size();
      im.gts.push_back(g);
      const auto v = visib.find(g.im_id);
      const double fract = v != visib.end() && gt_id < v->second.size() ? v->second[gt_id] : 1.0;
      gt_table[{scene_id, g.im_id}].push_back({g.obj_id, fract});
    }
  }
  if (images.empty())
    return std::fprintf(stderr, "error: no ground truth found under %s\n", (dataset / opt.split).string().c_str()), 1;
  std::vector<heatpose::BopTarget> targets;
  const fs::path targets_path = dataset / "test_targets_bop19.json";
  const bool have_targets = fs::exists(targets_path);
  if (have_targets) {
    if (!read_targets(targets_path, targets, error)) return std::fprintf(stderr, "error: %s\n", error.c_str()), 1;
  } else {
    for (const auto& [key, im] : images) {
      std::map<int, int> count;
      for (const GtInstance& g : im.gts) ++count[g.obj_id];
      for (const auto& [obj, n] : count) targets.push_back({key.first, key.second, obj, n});
    }
  }
  for (const heatpose::BopTarget& t : targets) {
    if (!images.count({t.scene_id, t.im_id}))
      return std::fprintf(stderr, "error: target scene %d image %d has no ground truth\n", t.scene_id, t.im_id), 1;
    if (!info.count(t.obj_id))
      return std::fprintf(stderr, "error: target object %d is not in models_info.json\n", t.obj_id), 1;
  }

  // Models with their symmetries (MSSD, MSPD) and the ADD / ADD-S choice.
  std::map<int, heatpose::ObjectModelD> models;
  std::map<int, heatpose::MeshD> meshes;
  for (const auto& [id, obj] : info) {
    char name[32];
    std::snprintf(name, sizeof name, "obj_%06d.ply", id);
    auto mesh = heatpose::read_mesh<double>((models_dir / name).string());
    if (!mesh) return std::fprintf(stderr, "error: %s\n", mesh.error().message.c_str()), 1;
    auto syms = heatpose::symmetry_transformations<double>(obj.discrete, obj.continuous);
    if (!syms)
      return std::fprintf(stderr, "error: models_info.json, object %d: %s\n", id, syms.error().message.c_str()), 1;
    heatpose::ObjectModelOptions<double> options;
    options.symmetric = std::find(symmetric_ids.begin(), symmetric_ids.end(), id) != symmetric_ids.end();
    options.diameter = obj.diameter;  // models_info's diameter, as bop_toolkit normalises by
    options.symmetries = std::move(*syms);
    auto model = heatpose::ObjectModelD::create(mesh->vertices, options);
    if (!model) return std::fprintf(stderr, "error: %s: %s\n", name, model.error().message.c_str()), 1;
    models.emplace(id, std::move(*model));
    meshes.emplace(id, std::move(*mesh));
  }

  // MSPD's image width: --image-width, else the dataset's test width (bop_toolkit's table),
  // else the width of the first depth image (in scene, image order; its header only, so
  // --no-vsd scores MSPD alike), else an error asking for --image-width.
  int width = opt.image_width > 0 ? opt.image_width : heatpose::bop_test_image_width(opt.dataset_name);
  std::string width_source = opt.image_width > 0 ? "--image-width" : "bop_toolkit's table";
  if (width == 0) {
#if defined(HEATPOSE_HAVE_PNG) && HEATPOSE_HAVE_PNG
    for (const auto& [key, unused] : images) {
      (void)unused;
      char scene[16], name[32];
      std::snprintf(scene, sizeof scene, "%06d", key.first);
      std::snprintf(name, sizeof name, "%06d.png", key.second);
      const fs::path path = dataset / opt.split / scene / "depth" / name;
      if (!fs::exists(path)) continue;
      if (!png_width(path.string(), width, error)) return std::fprintf(stderr, "error: %s\n", error.c_str()), 1;
      width_source = "the depth images";
      break;
    }
    const char* why = "has no depth images";
#else
    const char* why = "cannot be read here (built without libpng, libpng-dev)";
#endif
    if (width == 0)
      return std::fprintf(stderr,
                          "error: MSPD needs the test image width: '%s' is not in bop_toolkit's table and %s %s; "
                          "pass --image-width N\n",
                          opt.dataset_name.c_str(), (dataset / opt.split).string().c_str(), why),
             1;
  }

  // Errors of the kept estimates (the inst_count best of each target) against every ground
  // truth of their object in the image.
  const auto kept = heatpose::bop_select_estimates(targets, *estimates);
  std::vector<BopErrorRecord> mssd, mspd, ad, vsd;
  const double inf = std::numeric_limits<double>::infinity();
  const heatpose::VsdOptions vsd_options;  // delta 15 mm (ITODD: 5), BOP19 taus
  bool vsd_done = opt.vsd;
  std::string vsd_note = opt.vsd ? "" : "--no-vsd";
#if !(defined(HEATPOSE_HAVE_PNG) && HEATPOSE_HAVE_PNG)
  if (vsd_done) vsd_note = "built without libpng (libpng-dev): no depth images, no VSD";
  vsd_done = false;
#endif
  if (vsd_done && opt.dataset_name == "itodd") vsd_note = "ITODD's delta is 5 mm; this run used 15 mm";
  std::map<std::tuple<int, int, int>, std::vector<float>> gt_renders;  // (scene, im, gt_id) -> depth
  // The test depth of the image being scored: targets come image by image, so keeping the
  // last one read reads each depth image once.
  std::pair<int, int> depth_image{-1, -1};
  std::vector<float> depth_test;
  int dw = 0, dh = 0;
  for (const auto& [index, est_id] : kept) {
    const heatpose::BopEstimate<double>& e = (*estimates)[index];
    const ImageData& im = images.at({e.scene_id, e.im_id});
    const heatpose::ObjectModelD& m = models.at(e.obj_id);
    BopErrorRecord base;
    base.scene_id = e.scene_id, base.im_id = e.im_id, base.obj_id = e.obj_id, base.est_id = est_id,
    base.score = e.score;
    BopErrorRecord r_mssd = base, r_mspd = base, r_ad = base, r_vsd = base;
#if defined(HEATPOSE_HAVE_PNG) && HEATPOSE_HAVE_PNG
    if (vsd_done && depth_image != std::make_pair(e.scene_id, e.im_id)) {
      depth_image = {e.scene_id, e.im_id};
      depth_test.clear();
      char name[32];
      std::snprintf(name, sizeof name, "%06d.png", e.im_id);
      char scene[16];
      std::snprintf(scene, sizeof scene, "%06d", e.scene_id);
      const fs::path path = dataset / opt.split / scene / "depth" / name;
      if (!fs::exists(path)) {
        vsd_done = false;
        vsd_note = "no depth image " + path.string() + ": no VSD";
      } else if (!read_depth_png(path.string(), im.depth_scale, depth_test, dw, dh, error)) {
        return std::fprintf(stderr, "error: %s\n", error.c_str()), 1;
      }
    }
#endif
    for (std::size_t g = 0; g < im.gts.size(); ++g) {
      const GtInstance& gt = im.gts[g];
      if (gt.obj_id != e.obj_id) continue;
      const int gt_id = static_cast<int>(g);
      const bool near = (e.pose.t - gt.pose.t).norm() < m.diameter();  // eval_calc_errors' sphere test
      r_mssd.errors.push_back({gt_id, {near ? m.mssd(e.pose, gt.pose).value_or(inf) / m.diameter() : inf}});
      r_mspd.errors.push_back({gt_id, {m.mspd(e.pose, gt.pose, im.camera).value_or(inf)}});  // scaled below
      r_ad.errors.push_back({gt_id, {near ? m.add_or_adds(e.pose, gt.pose).value_or(inf) / m.diameter() : inf}});
      if (vsd_done && !depth_test.empty()) {
        std::vector<double> values(vsd_options.taus.size(), 1.0);
        if (heatpose::overlapping_sphere_projections(0.5 * m.diameter(), e.pose.t, gt.pose.t)) {
          heatpose::synth::RasterOptions<double> raster;
          raster.width = dw, raster.height = dh;
          const auto est_view = heatpose::synth::render_mesh(meshes.at(e.obj_id), e.pose, im.camera, raster);
          // Each ground truth is rendered once, whatever the number of estimates scored against it.
          auto cached = gt_renders.find({e.scene_id, e.im_id, gt_id});
          if (cached == gt_renders.end()) {
            auto view = heatpose::synth::render_mesh(meshes.at(e.obj_id), gt.pose, im.camera, raster);
            if (!view) return std::fprintf(stderr, "error: rendering object %d failed\n", e.obj_id), 1;
            cached = gt_renders.emplace(std::make_tuple(e.scene_id, e.im_id, gt_id), std::move(view->depth)).first;
          }
          if (!est_view) return std::fprintf(stderr, "error: rendering object %d failed\n", e.obj_id), 1;
          const heatpose::TensorView<const float, 2> test_view(depth_test.data(), {dh, dw});
          const heatpose::TensorView<const float, 2> gt_depth(cached->second.data(), {dh, dw});
          auto v =
              heatpose::vsd_error(test_view, est_view->depth_view(), gt_depth, im.camera, m.diameter(), vsd_options);
          if (!v) return std::fprintf(stderr, "error: %s\n", v.error().message.c_str()), 1;
          values = *v;
        }
        r_vsd.errors.push_back({gt_id, values});
      }
    }
    mssd.push_back(std::move(r_mssd)), mspd.push_back(std::move(r_mspd)), ad.push_back(std::move(r_ad));
    if (vsd_done) vsd.push_back(std::move(r_vsd));
  }
  for (BopErrorRecord& r : mspd)
    for (auto& [gt_id, values] : r.errors) values[0] *= 640.0 / static_cast<double>(width);

  // Scores, pooled over all targets (bop_toolkit) and per object.
  const std::vector<double> correct = heatpose::bop19_correct_thresholds(), px = heatpose::bop19_mspd_thresholds();
  auto recalls = [&](const std::vector<heatpose::BopTarget>& t, const std::vector<BopErrorRecord>& records,
                     const std::vector<double>& th, int values) {
    auto r = heatpose::bop_recalls(t, gt_table, records, th, values, opt.visib_gt_min);
    if (!r) std::fprintf(stderr, "error: %s\n", r.error().message.c_str()), std::exit(1);
    return *r;
  };
  const int taus = static_cast<int>(vsd_options.taus.size());
  const auto all_mssd = recalls(targets, mssd, correct, 1), all_mspd = recalls(targets, mspd, px, 1);
  std::printf("BOP19 evaluation (bop_toolkit's rules): %d ground-truth targets in %zu images, %zu estimates scored\n",
              all_mssd.num_targets, images.size(), kept.size());
  std::printf("  models: %s; targets: %s; visib_gt_min %g%s\n", models_dir.string().c_str(),
              have_targets ? "test_targets_bop19.json" : "every instance (no test_targets_bop19.json)",
              opt.visib_gt_min, have_gt_info ? "" : " (no scene_gt_info.json: visib_fract 1)");
  std::printf("  MSPD image width %d px (%s); ADD-S objects: %s\n\n", width, width_source.c_str(),
              symmetric_source.c_str());
  std::printf("| error | average recall |\n|---|---|\n");
  double ar_vsd = std::nan("");
  if (vsd_done) {
    ar_vsd = recalls(targets, vsd, correct, taus).average_recall;
    std::printf("| AR_VSD (delta %.0f mm, 10 taus x 10 thresholds) | %.4f |\n", vsd_options.delta, ar_vsd);
  }
  std::printf("| AR_MSSD | %.4f |\n| AR_MSPD | %.4f |\n", all_mssd.average_recall, all_mspd.average_recall);
  if (vsd_done)
    std::printf("| **BOP19 AR** = mean(AR_VSD, AR_MSSD, AR_MSPD) | **%.4f** |\n",
                heatpose::numpy_mean({ar_vsd, all_mssd.average_recall, all_mspd.average_recall}));
  else
    std::printf("| BOP19 AR | not computed (%s) |\n", vsd_note.c_str());
  if (vsd_done && !vsd_note.empty()) std::printf("\nnote: %s\n", vsd_note.c_str());

  // Per object: LINEMOD-style ADD(-S) < 0.1 d with BOP's matching, and the BOP ARs. AUC,
  // the mean ADD(-S), proj and 5 cm 5 deg use the one-to-one assignment (each estimate to
  // its closest free valid instance; an unassigned instance counts as wrong). proj and
  // 5 cm 5 deg take the best of the estimate turned by each of the object's symmetry
  // transformations S (estimate o S), as MSSD and MSPD do; for an object without
  // symmetries that is the estimate itself.
  std::printf(
      "\n| id | name | metric | targets | ADD(-S) < 0.1d (%%) | mean ADD(-S) (mm) | ADD-S AUC 0-100 mm (%%) "
      "| proj < 5 px, sym (%%) | 5cm 5deg, sym (%%) | AR_VSD [0, 1] | AR_MSSD [0, 1] | AR_MSPD [0, 1] |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<heatpose_examples::Series> series;
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};
  const std::vector<double> fractions = heatpose::linear_thresholds(0.0, 0.3, 61);
  std::map<int, bool> target_objects;
  for (const auto& t : targets) target_objects[t.obj_id] = true;
  for (const auto& [id, unused] : target_objects) {
    (void)unused;
    std::vector<heatpose::BopTarget> t_obj;
    for (const auto& t : targets)
      if (t.obj_id == id) t_obj.push_back(t);
    auto only = [&](const std::vector<BopErrorRecord>& all) {
      std::vector<BopErrorRecord> out;
      for (const auto& r : all)
        if (r.obj_id == id) out.push_back(r);
      return out;
    };
    const auto ad_obj = only(ad);
    std::vector<std::size_t> ad_obj_estimate;  // index into *estimates, parallel to ad_obj
    for (std::size_t i = 0; i < ad.size(); ++i)
      if (ad[i].obj_id == id) ad_obj_estimate.push_back(kept[i].first);
    const auto add_recall = recalls(t_obj, ad_obj, std::vector<double>{0.1}, 1);
    const heatpose::ObjectModelD& m = models.at(id);
    // The assignment, and per assigned instance its estimate's errors.
    const auto assigned = heatpose::bop_assign(t_obj, gt_table, ad_obj, inf, 0, 1, opt.visib_gt_min);
    if (!assigned) return std::fprintf(stderr, "error: %s\n", assigned.error().message.c_str()), 1;
    const std::vector<PoseD> identity_only{PoseD()};  // ObjectModel: no symmetries = the identity
    const std::vector<PoseD>& syms = m.symmetries().empty() ? identity_only : m.symmetries();
    std::vector<double> adds_mm, proj, curve_errors;
    std::size_t cm_deg = 0;
    double add_sum = 0;
    std::size_t add_count = 0;
    for (std::size_t i = 0; i < ad_obj.size(); ++i) {
      const int g = (*assigned)[i];
      if (g < 0) continue;
      const ImageData& im = images.at({ad_obj[i].scene_id, ad_obj[i].im_id});
      const PoseD& truth = im.gts[static_cast<std::size_t>(g)].pose;
      const PoseD& pose = (*estimates)[ad_obj_estimate[i]].pose;
      adds_mm.push_back(m.adds(pose, truth).value_or(inf));
      curve_errors.push_back(m.add_or_adds(pose, truth).value_or(inf));
      if (std::isfinite(curve_errors.back())) add_sum += curve_errors.back(), ++add_count;
      double best_proj = inf;
      bool cm_deg_ok = false;
      for (const PoseD& s : syms) {
        const PoseD turned = pose * s;  // R' = R R_s, t' = R t_s + t
        best_proj = std::min(best_proj, m.projection_error(turned, truth, im.camera).value_or(inf));
        cm_deg_ok = cm_deg_ok || heatpose::cm_degree_correct(turned, truth);
      }
      proj.push_back(best_proj);
      cm_deg += cm_deg_ok ? 1u : 0u;
    }
    char mean_add[32] = "-";
    if (add_count > 0) std::snprintf(mean_add, sizeof mean_add, "%.1f", add_sum / static_cast<double>(add_count));
    const int n_targets = add_recall.num_targets;
    while (static_cast<int>(adds_mm.size()) < n_targets)
      adds_mm.push_back(inf), proj.push_back(inf), curve_errors.push_back(inf);
    const double auc = n_targets > 0 ? *heatpose::vocap_auc(adds_mm, 100.0) : 0.0;
    const double proj_ok = n_targets > 0 ? *heatpose::accuracy(proj, heatpose::kProjectionThresholdPx) : 0.0;
    char vsd_cell[32] = "-";
    if (vsd_done)
      std::snprintf(vsd_cell, sizeof vsd_cell, "%.3f", recalls(t_obj, only(vsd), correct, taus).average_recall);
    const std::string name = object_name(id, info.at(id), opt.dataset_name);
    std::printf("| %d | %s | %s | %d | %.2f | %s | %.2f | %.2f | %.2f | %s | %.3f | %.3f |\n", id, name.c_str(),
                m.symmetric() ? "ADD-S" : "ADD", n_targets, 100 * add_recall.average_recall, mean_add, 100 * auc,
                100 * proj_ok, n_targets > 0 ? 100.0 * static_cast<double>(cm_deg) / n_targets : 0.0, vsd_cell,
                recalls(t_obj, only(mssd), correct, 1).average_recall,
                recalls(t_obj, only(mspd), px, 1).average_recall);
    std::vector<double> thresholds;
    for (double f : fractions) thresholds.push_back(f * m.diameter());
    const auto curve = heatpose::recall_curve(curve_errors, thresholds);
    heatpose_examples::Series line;
    line.label = std::to_string(id) + " " + name + (m.symmetric() ? " (ADD-S)" : " (ADD)");
    line.colour = colours[series.size() % 5];
    for (std::size_t k = 0; k < fractions.size() && curve; ++k) {
      line.x.push_back(fractions[k]);
      line.y.push_back((*curve)[k].recall);
    }
    series.push_back(line);
  }
  std::printf("\nsym: minimum over the object's symmetry transformations (models_info.json), as BOP's MSSD/MSPD\n");
  heatpose_examples::PlotOptions o;
  o.title = "ADD(-S) recall vs threshold";
  o.x_label = "threshold (fraction of the diameter)";
  o.y_label = "recall";
  o.x_max = 0.3;
  const std::string plot = heatpose_examples::shown_path(opt.plot);
  if (!heatpose_examples::write_svg_plot(opt.plot, series, o))
    return std::fprintf(stderr, "error: %s: cannot write the plot\n", plot.c_str()), 1;
  std::printf("\nrecall curve written to %s\n", plot.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string sample, dataset, results, out = ".", plot, symmetric;
  Options opt;
  bool no_vsd = false;
  heatpose_examples::Args args(
      "evaluate_bop",
      "Scores BOP-format pose estimates as bop_toolkit's eval_bop19_pose.py (AR_VSD, AR_MSSD, AR_MSPD, BOP19 AR)\n"
      "and per object ADD(-S), ADD-S AUC, 2D projection and 5 cm 5 deg; writes the ADD(-S) recall curve (SVG).\n\n"
      "  evaluate_bop --make-sample DIR      writes a small BOP-format dataset and its results.csv\n"
      "  evaluate_bop --dataset DIR [--results FILE.csv] [--split test] [--out DIR] [--plot FILE]\n"
      "               [--dataset-name lmo] [--image-width N] [--symmetric 10,11] [--visib-gt-min X] [--no-vsd]");
  args.option("--make-sample", sample,
              "write a sample dataset (2 objects, 40 images) and results.csv to DIR, then stop", "DIR")
      .option("--dataset", dataset,
              "the BOP dataset to score (models_eval/ or models/, <split>/, test_targets_bop19.json)", "DIR")
      .option("--results", results, "the estimates in BOP's CSV format (default: <dataset>/results.csv)", "FILE.csv")
      .option("--split", opt.split, "the dataset's folder of test scenes", "NAME")
      .option("--out", out, "folder for recall_curve.svg, created if missing", "DIR")
      .option("--plot", plot, "write the recall curve to exactly FILE instead of <out>/recall_curve.svg", "FILE")
      .option("--dataset-name", opt.dataset_name,
              "the BOP name for bop_toolkit's tables: image width, ADD-S objects (default: the dataset folder's name)",
              "NAME")
      .option("--image-width", opt.image_width,
              "test image width N px, MSPD is scaled by 640 / N; 0 = bop_toolkit's width for the dataset, else the "
              "first depth image's (an error if neither is known)",
              0, 1000000)
      .option("--symmetric", symmetric, "objects scored with ADD-S (default: bop_toolkit's list for the dataset)",
              "ID,ID")
      .option("--visib-gt-min", opt.visib_gt_min,
              "keep ground truths with visib_fract >= X; < 0 = each target's inst_count most visible, as bop_toolkit",
              -1.0, 1.0)
      .flag("--no-vsd", no_vsd,
            "skip AR_VSD (and so the BOP19 AR): no rendering, no depth images decoded (the first one's header gives "
            "the MSPD width when the dataset table does not)");
  if (const int exit_code = args.parse(argc, argv); exit_code >= 0) return exit_code;
  auto mistake = [](const std::string& what) {
    std::fprintf(stderr, "evaluate_bop: %s (run with --help for the usage)\n", what.c_str());
    return 2;
  };
  if (!symmetric.empty()) {
    opt.symmetric_given = true;
    std::stringstream list(symmetric);
    for (std::string item; std::getline(list, item, ',');) {
      int id = 0;
      if (!parse_int_key(item, id)) return mistake("--symmetric: '" + item + "' is not an object id");
      opt.symmetric.push_back(id);
    }
    if (symmetric.back() == ',') return mistake("--symmetric: '' is not an object id");
  }
  opt.vsd = !no_vsd;
  if (!sample.empty()) {
    // How to run this program again: its path as given (absolute) unless it came from PATH.
    const std::string self = argc > 0 && argv[0] ? argv[0] : "evaluate_bop";
    const std::string program = self.find('/') != std::string::npos ? heatpose_examples::shown_path(self) : self;
    return make_sample(sample, program);
  }
  if (dataset.empty()) return mistake("needs --dataset DIR or --make-sample DIR");
  if (!fs::is_directory(dataset))
    return mistake("--dataset: '" + heatpose_examples::shown_path(dataset) + "' is not a folder");
  if (results.empty()) results = (fs::path(dataset) / "results.csv").string();
  if (plot.empty()) {
    if (!heatpose_examples::make_output_dir("evaluate_bop", out)) return 1;
    plot = (fs::path(out) / "recall_curve.svg").string();
  }
  opt.plot = plot;
  return evaluate(dataset, results, opt);
}
