// heatpose-bop's reader of BOP-format datasets (https://github.com/thodan/bop_toolkit,
// docs/bop_datasets_format.md): models_info.json, each scene's scene_gt.json /
// scene_camera.json / scene_gt_info.json, test_targets_bop19.json, the results CSV and the
// 16-bit depth PNGs. Every reader returns the value or an Error whose message names the file
// (with the line, for JSON) and the field; nothing here throws or aborts on a malformed file.
// nlohmann-json and libpng stay inside dataset.cpp. Part of tools/, not of the library.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/metrics/bop.hpp"
#include "heatpose/metrics/bop_evaluation.hpp"
#include "heatpose/metrics/bop_results.hpp"

namespace heatpose_tools::bop {

/// The camera to render a model's depth with so that pixel (u, v) holds what bop_toolkit's
/// OpenGL renderer puts there. heatpose's rasterizer samples pixel (u, v) at the image point
/// (u, v) (OpenCV's convention: integer coordinates are pixel centres); bop_toolkit's samples
/// it at (u + 0.5, v + 0.5), so its masks sit half a pixel up and left of heatpose's. Moving
/// the principal point by -0.5 px renders bop_toolkit's masks, which VSD's per-object numbers
/// depend on (AR_MSSD / AR_MSPD do not render). Only the renders move: the depth-to-distance
/// map of VSD keeps the image's own camera, as bop_toolkit's does.
inline heatpose::PinholeCameraD bop_render_camera(const heatpose::PinholeCameraD& camera) {
  return heatpose::PinholeCameraD{camera.fx, camera.fy, camera.cx - 0.5, camera.cy - 0.5};
}

/// A BOP id as keys and folder names spell it ("12", "000012"): the whole text one base-10
/// integer in [0, INT_MAX], in std::strtol's syntax (so " 12" and "+12" pass too); false (and
/// `id` untouched) otherwise.
bool parse_id(const std::string& text, int& id);

/// One object of models_info.json.
struct ObjectInfo {
  double diameter = 0;
  std::string name;  // models_info.json's optional "name" (heatpose's extension), else empty
  std::vector<heatpose::PoseD> discrete;
  std::vector<heatpose::ContinuousSymmetry<double>> continuous;
  bool symmetric() const { return !discrete.empty() || !continuous.empty(); }
};

/// models_info.json: object id -> diameter, name, symmetries.
heatpose::Expected<std::map<int, ObjectInfo>> read_models_info(const std::string& path);

/// One annotated instance of scene_gt.json, with its image's camera (scene_camera.json's cam_K).
struct GtInstance {
  int scene_id, im_id, obj_id;
  heatpose::PoseD pose;
  heatpose::PinholeCameraD camera;
};

/// One scene folder (<split>/<scene_id>/).
struct Scene {
  std::vector<GtInstance> gts;               // scene_gt.json's images in key order, annotations in file order
  std::map<int, double> depth_scale;         // scene_camera.json's depth_scale, where it is a number (*)
  std::map<int, std::vector<double>> visib;  // scene_gt_info.json's visib_fract per image, in gt_id order
  bool have_gt_info = false;                 // scene_gt_info.json exists (optional in BOP)
};

/// Reads scene_gt.json, scene_camera.json (cam_K for every annotated image) and, if present,
/// scene_gt_info.json. (*) An image's depth_scale is looked up under its id written plainly ("7"),
/// whatever the key scene_gt.json gives it ("007"), as heatpose-bop always has.
heatpose::Expected<Scene> read_scene(const std::filesystem::path& scene_dir, int scene_id);

/// One test image.
struct ImageData {
  heatpose::PinholeCameraD camera;
  double depth_scale = 1;
  std::vector<GtInstance> gts;  // gt_id order
};

/// A split's ground truth: every scene folder named by an id, in name order.
struct GroundTruth {
  std::map<std::pair<int, int>, ImageData> images;  // (scene_id, im_id) -> image, where it has annotations
  heatpose::BopGroundTruths table;                  // (obj_id, visib_fract) per image, visib_fract 1 if unknown
  bool have_gt_info = true;                         // every scene has scene_gt_info.json
};

/// Reads every scene of `split_dir` (folders whose names are not ids are skipped). An error
/// when the folder cannot be listed, a scene is malformed, or no scene has an annotation.
heatpose::Expected<GroundTruth> read_ground_truth(const std::filesystem::path& split_dir);

/// test_targets_bop19.json: a list of {scene_id, im_id, obj_id, inst_count}.
heatpose::Expected<std::vector<heatpose::BopTarget>> read_targets(const std::filesystem::path& path);

/// BOP's targets without test_targets_bop19.json: every annotated instance, per image and
/// object with inst_count the number of instances.
std::vector<heatpose::BopTarget> every_instance(const GroundTruth& truth);

/// The estimates, in BOP's results CSV (scene_id,im_id,obj_id,score,R,t,time).
heatpose::Expected<std::vector<heatpose::BopEstimate<double>>> read_results(const std::string& path);

/// The name of a dataset folder ("/data/bop/lmo/" -> "lmo"), bop_toolkit's key for its tables.
std::string dataset_name_of(const std::filesystem::path& dataset);

// ---- Depth images: 16-bit single-channel PNGs, read and written with libpng when it was
// found at configure time (have_depth_png()); without it every call is an Unsupported error.

bool have_depth_png();

/// <split_dir>/<scene_id as %06d>/depth/<im_id as %06d>.png
std::filesystem::path depth_image_path(const std::filesystem::path& split_dir, int scene_id, int im_id);

struct DepthImage {
  std::vector<float> depth;  // row-major, the PNG's values times the depth scale (mm in BOP)
  int width = 0, height = 0;
};

/// The image's pixels times `scale` (scene_camera.json's depth_scale), in float as bop_toolkit.
heatpose::Expected<DepthImage> read_depth_png(const std::string& path, double scale);

/// The width of a PNG, from its header alone (no pixels decoded).
heatpose::Expected<int> depth_png_width(const std::string& path);

/// Writes depth in mm as 16-bit PNG pixels (rounded, clamped to [0, 65535]).
heatpose::Status write_depth_png(const std::string& path, const std::vector<float>& depth_mm, int width, int height);

}  // namespace heatpose_tools::bop
