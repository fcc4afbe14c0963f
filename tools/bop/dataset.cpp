// heatpose-bop's BOP dataset reader (dataset.hpp). The messages are the tool's output and
// python/heatpose/bop.py mirrors them: keep the two in step.
#include "bop/dataset.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

#if defined(HEATPOSE_HAVE_PNG) && HEATPOSE_HAVE_PNG
#include <png.h>
#endif

namespace heatpose_tools::bop {

namespace fs = std::filesystem;
using heatpose::Error;
using heatpose::ErrorCode;
using heatpose::PoseD;
using json = nlohmann::json;

namespace {

Error parse_error(std::string message) { return Error{ErrorCode::ParseError, std::move(message)}; }

heatpose::Status read_text(const std::string& path, std::string& text) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Error{ErrorCode::IoError, path + ": cannot open the file"};
  std::ostringstream s;
  s << f.rdbuf();
  text = s.str();
  return {};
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

/// The line of the first occurrence of the token a json::exception's message quotes
/// ("... number overflow parsing '1e999'"), else 1.
int line_of_quoted_token(const std::string& text, const std::string& what) {
  const std::size_t open = what.rfind('\'', what.size() >= 2 ? what.size() - 2 : 0);
  if (what.size() < 2 || what.back() != '\'' || open == std::string::npos) return 1;
  const std::size_t at = text.find(what.substr(open + 1, what.size() - open - 2));
  return at == std::string::npos ? 1 : line_at(text, at);
}

/// Parses `text`, the content of `path`. A syntax error names the file, with the line when
/// `with_line` (test_targets_bop19.json's message has none); a number beyond double's range
/// ("1e999", which nlohmann-json reports as out_of_range, not as a parse error) the file and
/// the line of the number.
heatpose::Status parse_json(const std::string& path, const std::string& text, bool with_line, json& out) {
  try {
    out = json::parse(text);
  } catch (const json::parse_error& e) {
    const std::string where =
        with_line ? path + ":" + std::to_string(line_at(text, e.byte == 0 ? 0 : e.byte - 1)) : path;
    return parse_error(where + ": malformed JSON (" + e.what() + ")");
  } catch (const json::exception& e) {
    return parse_error(path + ":" + std::to_string(line_of_quoted_token(text, e.what())) +
                       ": a number is out of range (" + e.what() + ")");
  }
  return {};
}

/// A JSON file whose top level is an object, with the text kept for line numbers in messages.
struct JsonFile {
  std::string path, text;
  json value;
  std::string where(const std::string& key) const { return path + ":" + std::to_string(line_of_key(text, key)); }
};

heatpose::Status load_json(const std::string& path, JsonFile& out) {
  out.path = path;
  if (heatpose::Status s = read_text(path, out.text); !s) return s;
  if (heatpose::Status s = parse_json(path, out.text, true, out.value); !s) return s;
  if (!out.value.is_object()) return parse_error(path + ":1: expected a JSON object at the top level");
  return {};
}

/// `j` as exactly `count` numbers.
bool numbers(const json& j, std::size_t count, std::vector<double>& out) {
  if (!j.is_array() || j.size() != count) return false;
  out.clear();
  for (const json& v : j) {
    if (!v.is_number()) return false;
    out.push_back(v.get<double>());
  }
  return true;
}

/// One object of models_info.json; `where` is "<file>:<line>: " for its messages.
heatpose::Expected<ObjectInfo> object_info(const json& o, const std::string& key, const std::string& where) {
  const std::string what = where + "object " + key;
  ObjectInfo info;
  if (!o.is_object() || !o.contains("diameter") || !o["diameter"].is_number() || !(o["diameter"].get<double>() > 0))
    return parse_error(what + " needs a positive \"diameter\"");
  info.diameter = o["diameter"].get<double>();
  if (o.contains("name")) {
    if (!o["name"].is_string()) return parse_error(what + ": \"name\" must be a string");
    info.name = o["name"].get<std::string>();
  }
  std::vector<double> v;
  if (o.contains("symmetries_discrete")) {
    if (!o["symmetries_discrete"].is_array()) return parse_error(what + ": symmetries_discrete must be a list");
    for (const json& s : o["symmetries_discrete"]) {
      if (!numbers(s, 16, v)) return parse_error(what + ": a discrete symmetry must be 16 numbers");
      Eigen::Matrix4d m;
      for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = v[static_cast<std::size_t>(k)];
      info.discrete.emplace_back(m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>());
    }
  }
  if (o.contains("symmetries_continuous")) {
    if (!o["symmetries_continuous"].is_array()) return parse_error(what + ": symmetries_continuous must be a list");
    for (const json& s : o["symmetries_continuous"]) {
      std::vector<double> offset;
      if (!s.is_object() || !s.contains("axis") || !s.contains("offset") || !numbers(s["axis"], 3, v) ||
          !numbers(s["offset"], 3, offset))
        return parse_error(what + ": a continuous symmetry needs 3-number axis and offset");
      heatpose::ContinuousSymmetry<double> c;
      c.axis = Eigen::Vector3d(v[0], v[1], v[2]);
      c.offset = Eigen::Vector3d(offset[0], offset[1], offset[2]);
      info.continuous.push_back(c);
    }
  }
  return info;
}

/// scene_gt.json's annotations, each with its image's cam_K from scene_camera.json.
heatpose::Status read_annotations(const JsonFile& gt, const JsonFile& cam, int scene_id, Scene& scene) {
  for (auto it = gt.value.begin(); it != gt.value.end(); ++it) {
    int im_id = 0;
    if (!parse_id(it.key(), im_id))
      return parse_error(gt.where(it.key()) + ": image key '" + it.key() + "' is not an id");
    std::vector<double> k;
    const auto c = cam.value.find(it.key());
    if (c == cam.value.end() || !c->is_object() || !numbers(c->value("cam_K", json()), 9, k))
      return parse_error(cam.path + ":" + std::to_string(line_of_key(cam.text, it.key())) + ": image " + it.key() +
                         " needs \"cam_K\" (9 numbers)");
    const heatpose::PinholeCameraD camera{k[0], k[4], k[2], k[5]};
    if (!it.value().is_array())
      return parse_error(gt.where(it.key()) + ": image " + it.key() + " must hold a list of annotations");
    int index = 0;
    for (const json& a : it.value()) {
      std::vector<double> r, t;
      const std::string what = gt.where(it.key()) + ": image " + it.key() + ", annotation " + std::to_string(index++);
      if (!a.is_object() || !numbers(a.value("cam_R_m2c", json()), 9, r) ||
          !numbers(a.value("cam_t_m2c", json()), 3, t) || !a.contains("obj_id") || !a["obj_id"].is_number_integer())
        return parse_error(what + ": needs cam_R_m2c (9 numbers), cam_t_m2c (3 numbers) and an integer obj_id");
      Eigen::Matrix3d R;
      for (int q = 0; q < 9; ++q) R(q / 3, q % 3) = r[static_cast<std::size_t>(q)];
      scene.gts.push_back(
          {scene_id, im_id, a["obj_id"].get<int>(), PoseD(R, Eigen::Vector3d(t[0], t[1], t[2])), camera});
      // The depth scale of the image under its canonical key ("7", not "007"), as read so far.
      const auto d = cam.value.find(std::to_string(im_id));
      if (d != cam.value.end() && d->is_object() && d->contains("depth_scale") && (*d)["depth_scale"].is_number())
        scene.depth_scale[im_id] = (*d)["depth_scale"].get<double>();
    }
  }
  return {};
}

/// visib_fract per image (gt_id order) from scene_gt_info.json.
heatpose::Status read_gt_info(const std::string& path, Scene& scene) {
  JsonFile f;
  if (heatpose::Status s = load_json(path, f); !s) return s;
  for (auto it = f.value.begin(); it != f.value.end(); ++it) {
    int im_id = 0;
    if (!parse_id(it.key(), im_id) || !it.value().is_array())
      return parse_error(f.where(it.key()) + ": image " + it.key() + " must hold a list");
    for (const json& a : it.value()) {
      if (!a.is_object() || !a.contains("visib_fract") || !a["visib_fract"].is_number())
        return parse_error(f.where(it.key()) + ": image " + it.key() + ": every entry needs visib_fract");
      scene.visib[im_id].push_back(a["visib_fract"].get<double>());
    }
  }
  return {};
}

}  // namespace

bool parse_id(const std::string& text, int& id) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 0 || v > std::numeric_limits<int>::max()) return false;
  id = static_cast<int>(v);
  return true;
}

heatpose::Expected<std::map<int, ObjectInfo>> read_models_info(const std::string& path) {
  JsonFile f;
  if (heatpose::Status s = load_json(path, f); !s) return s.error();
  std::map<int, ObjectInfo> objects;
  for (auto it = f.value.begin(); it != f.value.end(); ++it) {
    int id = 0;
    if (!parse_id(it.key(), id)) return parse_error(f.where(it.key()) + ": object key '" + it.key() + "' is not an id");
    auto info = object_info(it.value(), it.key(), f.where(it.key()) + ": ");
    if (!info) return info.error();
    objects[id] = std::move(*info);
  }
  return objects;
}

heatpose::Expected<Scene> read_scene(const fs::path& scene_dir, int scene_id) {
  JsonFile gt, cam;
  if (heatpose::Status s = load_json((scene_dir / "scene_gt.json").string(), gt); !s) return s.error();
  if (heatpose::Status s = load_json((scene_dir / "scene_camera.json").string(), cam); !s) return s.error();
  Scene scene;
  if (heatpose::Status s = read_annotations(gt, cam, scene_id, scene); !s) return s.error();
  const fs::path info = scene_dir / "scene_gt_info.json";
  std::error_code ec;
  scene.have_gt_info = fs::exists(info, ec);
  if (scene.have_gt_info)
    if (heatpose::Status s = read_gt_info(info.string(), scene); !s) return s.error();
  return scene;
}

heatpose::Expected<GroundTruth> read_ground_truth(const fs::path& split_dir) {
  std::error_code ec;
  std::vector<fs::path> scenes;
  for (const auto& entry : fs::directory_iterator(split_dir, ec)) {
    std::error_code unused;
    if (entry.is_directory(unused)) scenes.push_back(entry.path());
  }
  if (ec) return Error{ErrorCode::IoError, split_dir.string() + ": " + ec.message()};
  std::sort(scenes.begin(), scenes.end());
  GroundTruth truth;
  for (const fs::path& s : scenes) {
    int scene_id = 0;
    if (!parse_id(s.filename().string(), scene_id)) continue;
    auto scene = read_scene(s, scene_id);
    if (!scene) return scene.error();
    truth.have_gt_info = truth.have_gt_info && scene->have_gt_info;
    for (const GtInstance& g : scene->gts) {
      ImageData& im = truth.images[{scene_id, g.im_id}];
      im.camera = g.camera;
      if (const auto d = scene->depth_scale.find(g.im_id); d != scene->depth_scale.end()) im.depth_scale = d->second;
      const std::size_t gt_id = im.gts.size();
      im.gts.push_back(g);
      const auto v = scene->visib.find(g.im_id);
      const double fract = v != scene->visib.end() && gt_id < v->second.size() ? v->second[gt_id] : 1.0;
      truth.table[{scene_id, g.im_id}].push_back({g.obj_id, fract});
    }
  }
  if (truth.images.empty()) return parse_error("no ground truth found under " + split_dir.string());
  return truth;
}

heatpose::Expected<std::vector<heatpose::BopTarget>> read_targets(const fs::path& path) {
  std::string text;
  if (heatpose::Status s = read_text(path.string(), text); !s) return s.error();
  json j;
  if (heatpose::Status s = parse_json(path.string(), text, false, j); !s) return s.error();
  if (!j.is_array()) return parse_error(path.string() + ": expected a list of targets");
  std::vector<heatpose::BopTarget> targets;
  for (const json& t : j) {
    if (!t.is_object() || !t.contains("scene_id") || !t.contains("im_id") || !t.contains("obj_id") ||
        !t.contains("inst_count") || !t["scene_id"].is_number_integer() || !t["im_id"].is_number_integer() ||
        !t["obj_id"].is_number_integer() || !t["inst_count"].is_number_integer())
      return parse_error(path.string() + ": target " + std::to_string(targets.size()) +
                         " needs integer scene_id, im_id, obj_id and inst_count");
    targets.push_back(
        {t["scene_id"].get<int>(), t["im_id"].get<int>(), t["obj_id"].get<int>(), t["inst_count"].get<int>()});
  }
  return targets;
}

std::vector<heatpose::BopTarget> every_instance(const GroundTruth& truth) {
  std::vector<heatpose::BopTarget> targets;
  for (const auto& [key, im] : truth.images) {
    std::map<int, int> count;
    for (const GtInstance& g : im.gts) ++count[g.obj_id];
    for (const auto& [obj, n] : count) targets.push_back({key.first, key.second, obj, n});
  }
  return targets;
}

heatpose::Expected<std::vector<heatpose::BopEstimate<double>>> read_results(const std::string& path) {
  return heatpose::read_bop_results_csv<double>(path);
}

std::string dataset_name_of(const fs::path& dataset) {
  fs::path p = dataset;
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

// ---- Depth images

fs::path depth_image_path(const fs::path& split_dir, int scene_id, int im_id) {
  char scene[16], name[32];
  std::snprintf(scene, sizeof scene, "%06d", scene_id);
  std::snprintf(name, sizeof name, "%06d.png", im_id);
  return split_dir / scene / "depth" / name;
}

#if defined(HEATPOSE_HAVE_PNG) && HEATPOSE_HAVE_PNG

bool have_depth_png() { return true; }

heatpose::Expected<DepthImage> read_depth_png(const std::string& path, double scale) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return parse_error(path + ": " + image.message);
  image.format = PNG_FORMAT_LINEAR_Y;  // 16-bit grey, no gamma change for 16-bit input
  std::vector<png_uint_16> pixels(PNG_IMAGE_SIZE(image) / 2);
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr))
    return parse_error(path + ": " + image.message);
  DepthImage out;
  out.width = static_cast<int>(image.width), out.height = static_cast<int>(image.height);
  out.depth.resize(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i)
    out.depth[i] = static_cast<float>(pixels[i]) * static_cast<float>(scale);
  return out;
}

heatpose::Expected<int> depth_png_width(const std::string& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return parse_error(path + ": " + image.message);
  const int width = static_cast<int>(image.width);
  png_image_free(&image);
  return width;
}

heatpose::Status write_depth_png(const std::string& path, const std::vector<float>& depth_mm, int width, int height) {
  if (width <= 0 || height <= 0 ||
      depth_mm.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    return Error{ErrorCode::InvalidArgument, path + ": the depth image is not width x height values"};
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width), image.height = static_cast<png_uint_32>(height);
  image.format = PNG_FORMAT_LINEAR_Y;
  std::vector<png_uint_16> pixels(depth_mm.size());
  for (std::size_t i = 0; i < depth_mm.size(); ++i)
    pixels[i] = static_cast<png_uint_16>(std::lround(std::clamp(depth_mm[i], 0.f, 65535.f)));
  if (png_image_write_to_file(&image, path.c_str(), 0, pixels.data(), 0, nullptr) == 0)
    return Error{ErrorCode::IoError, path + ": " + image.message};
  return {};
}

#else

namespace {
Error no_png(const std::string& path) {
  return Error{ErrorCode::Unsupported, path + ": built without libpng (libpng-dev): no depth images"};
}
}  // namespace

bool have_depth_png() { return false; }
heatpose::Expected<DepthImage> read_depth_png(const std::string& path, double) { return no_png(path); }
heatpose::Expected<int> depth_png_width(const std::string& path) { return no_png(path); }
heatpose::Status write_depth_png(const std::string& path, const std::vector<float>&, int, int) { return no_png(path); }

#endif

}  // namespace heatpose_tools::bop
