// heatpose-bop --make-sample (sample.hpp). The random draws come in a fixed order from one
// seeded generator: the sample's bytes (and python/tests/test_bop.py's scores on it) depend on
// it, so a change here changes the sample.
#include "bop/sample.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "bop/dataset.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/io/ply.hpp"
#include "heatpose/metrics/bop_results.hpp"
#include "heatpose/spatial/points.hpp"
#include "heatpose/synth/render.hpp"

namespace heatpose_tools::bop {

namespace fs = std::filesystem;
using heatpose::Error;
using heatpose::ErrorCode;
using heatpose::PoseD;
using json = nlohmann::json;

heatpose::MeshD box_with_nose() {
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

heatpose::MeshD cylinder() {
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

namespace {

constexpr int kImages = 40, kWidth = 640, kHeight = 480;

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

/// The one generator of the sample and its two distributions.
struct Draws {
  std::mt19937 rng{2024};
  std::normal_distribution<double> g{0.0, 1.0};
  std::uniform_real_distribution<double> u{0.0, 1.0};
};

/// Writes both models into models/ and models_eval/; their models_info.json entries.
heatpose::Expected<json> write_models(const fs::path& dir, const heatpose::MeshD (&meshes)[2]) {
  const char* const names[2] = {"box with nose", "cylinder"};
  json info;
  for (int k = 0; k < 2; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "obj_%06d.ply", k + 1);
    for (const char* folder : {"models", "models_eval"})
      if (heatpose::Status s = heatpose::write_ply((dir / folder / name).string(), meshes[k]); !s) return s.error();
    json o;
    o["name"] = names[k];  // heatpose's extension: the name in heatpose-bop's table
    o["diameter"] = heatpose::point_diameter(meshes[k].vertices);
    const heatpose::BoundingBox<double> bb = heatpose::bounding_box(meshes[k].vertices);
    o["min_x"] = bb.min.x(), o["min_y"] = bb.min.y(), o["min_z"] = bb.min.z();
    o["size_x"] = bb.max.x() - bb.min.x(), o["size_y"] = bb.max.y() - bb.min.y(), o["size_z"] = bb.max.z() - bb.min.z();
    if (k == 1) o["symmetries_continuous"] = json::array({{{"axis", {0, 0, 1}}, {"offset", {0, 0, 0}}}});
    info[std::to_string(k + 1)] = o;
  }
  return info;
}

/// The instances of one image, (obj_id, pose): object 1 twice in every fourth image (BOP's
/// matching decides which estimate is whose), object 2 once.
std::vector<std::pair<int, PoseD>> random_instances(Draws& d, int im) {
  auto& rng = d.rng;
  auto& g = d.g;
  auto& u = d.u;
  std::vector<std::pair<int, PoseD>> instances;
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
  return instances;
}

/// Each instance's depth rendered alone, and the scene's: nearest surface wins, on a table
/// plane at 1200 mm.
struct SceneDepth {
  std::vector<float> scene;
  std::vector<std::vector<float>> alone;
};

heatpose::Expected<SceneDepth> render_depth(const heatpose::MeshD (&meshes)[2],
                                            const std::vector<std::pair<int, PoseD>>& instances,
                                            const heatpose::PinholeCameraD& cam) {
  SceneDepth out;
  out.scene.assign(static_cast<std::size_t>(kWidth * kHeight), 1200.f);
  heatpose::synth::RasterOptions<double> raster;
  raster.width = kWidth, raster.height = kHeight;
  for (const auto& [obj, pose] : instances) {
    const auto view = heatpose::synth::render_mesh(meshes[obj - 1], pose, cam, raster);
    if (!view) return view.error();
    out.alone.push_back(view->depth);
    for (std::size_t i = 0; i < out.scene.size(); ++i)
      if (view->depth[i] > 0 && view->depth[i] < out.scene[i]) out.scene[i] = view->depth[i];
  }
  return out;
}

/// What the sample's files hold, filled image by image.
struct SampleFiles {
  json scene_gt, scene_camera, scene_gt_info, targets = json::array();
  std::vector<heatpose::BopEstimate<double>> results;
};

/// One image's annotations, visibilities, targets and estimates (errors spread around the
/// 10%-of-diameter limit, ~10 mm: a few degrees, a few mm; 5% of the instances missed).
void annotate_image(Draws& d, int im, const std::vector<std::pair<int, PoseD>>& instances, const SceneDepth& depth,
                    const heatpose::PinholeCameraD& cam, SampleFiles& files) {
  auto& rng = d.rng;
  auto& g = d.g;
  auto& u = d.u;
  json annotations = json::array(), gt_info = json::array();
  std::map<int, int> inst_count;
  for (std::size_t k = 0; k < instances.size(); ++k) {
    const auto& [obj, truth] = instances[k];
    annotations.push_back(pose_json(truth, obj));
    std::size_t all = 0, visible = 0;  // BOP's visib_fract: px_count_visib / px_count_all, delta 15 mm
    for (std::size_t i = 0; i < depth.scene.size(); ++i)
      if (depth.alone[k][i] > 0) all += 1, visible += depth.alone[k][i] - depth.scene[i] <= 15.f ? 1 : 0;
    const double fract = all > 0 ? static_cast<double>(visible) / static_cast<double>(all) : 0.0;
    gt_info.push_back({{"px_count_all", all}, {"px_count_visib", visible}, {"visib_fract", fract}});
    if (fract >= 0.1) ++inst_count[obj];
    if (u(rng) < 0.05) continue;  // a missed detection
    const double level = 0.5 + 2.5 * u(rng);
    const Eigen::Vector3d w = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    PoseD estimate(Eigen::AngleAxisd(0.02 * level * std::abs(g(rng)), w).toRotationMatrix() * truth.R,
                   truth.t + level * Eigen::Vector3d(2 * g(rng), 2 * g(rng), 6 * g(rng)));
    if (obj == 2)  // the cylinder may come out turned about its axis: right for ADD-S and MSSD
      estimate.R = estimate.R * Eigen::AngleAxisd(6.283 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    heatpose::BopEstimate<double> e;
    e.scene_id = 1, e.im_id = im, e.obj_id = obj, e.score = u(rng), e.pose = estimate, e.time = 0.02;
    files.results.push_back(e);
  }
  for (const auto& [obj, n] : inst_count)
    files.targets.push_back({{"scene_id", 1}, {"im_id", im}, {"obj_id", obj}, {"inst_count", n}});
  files.scene_gt[std::to_string(im)] = annotations;
  files.scene_gt_info[std::to_string(im)] = gt_info;
  files.scene_camera[std::to_string(im)] = {{"cam_K", {cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1}},
                                            {"depth_scale", 1.0}};
}

}  // namespace

heatpose::Status write_sample(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir / "models", ec);
  fs::create_directories(dir / "models_eval", ec);
  fs::create_directories(dir / "test" / "000001" / "depth", ec);
  if (ec) return Error{ErrorCode::IoError, dir.string() + ": " + ec.message()};
  const heatpose::MeshD meshes[2] = {box_with_nose(), cylinder()};
  const auto info = write_models(dir, meshes);
  if (!info) return info.error();
  Draws draws;
  SampleFiles files;
  const auto cam = heatpose::linemod_camera<double>();
  for (int im = 0; im < kImages; ++im) {
    const auto instances = random_instances(draws, im);
    const auto depth = render_depth(meshes, instances, bop_render_camera(cam));  // as bop_toolkit renders
    if (!depth) return depth.error();
    annotate_image(draws, im, instances, *depth, cam, files);
    if (have_depth_png() &&
        !write_depth_png(depth_image_path(dir / "test", 1, im).string(), depth->scene, kWidth, kHeight))
      return Error{ErrorCode::IoError, dir.string() + ": cannot write a depth image"};
  }
  if (!write_text(dir / "models" / "models_info.json", info->dump(2)) ||
      !write_text(dir / "models_eval" / "models_info.json", info->dump(2)) ||
      !write_text(dir / "test_targets_bop19.json", files.targets.dump(2)) ||
      !write_text(dir / "test" / "000001" / "scene_gt.json", files.scene_gt.dump(2)) ||
      !write_text(dir / "test" / "000001" / "scene_gt_info.json", files.scene_gt_info.dump(2)) ||
      !write_text(dir / "test" / "000001" / "scene_camera.json", files.scene_camera.dump(2)) ||
      !write_text(dir / "results.csv", heatpose::format_bop_results_csv(files.results)))
    return Error{ErrorCode::IoError, dir.string() + ": cannot write the sample"};
  return {};
}

}  // namespace heatpose_tools::bop
