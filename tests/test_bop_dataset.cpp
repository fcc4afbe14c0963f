// heatpose-bop's BOP dataset reader (tools/bop/dataset.hpp): on the sample the tool writes
// (tools/bop/sample.hpp, heatpose-bop --make-sample) everything it holds comes back as it was
// written; on hand-written malformed files (missing keys, wrong types, NaN, numbers out of
// range, missing files) every reader returns an error naming the file, the line where the
// format has one, and the field, never a crash. Built when the tool is (tests/cmake/metrics.cmake).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "bop/dataset.hpp"
#include "bop/sample.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/spatial/points.hpp"
#include "heatpose/synth/render.hpp"

namespace {

namespace fs = std::filesystem;
using heatpose::ErrorCode;
namespace bop = heatpose_tools::bop;

/// A fresh folder under the system's temporary folder, removed with everything in it at the end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& stem) {
    std::random_device seed;
    path = fs::temp_directory_path() / ("heatpose_" + stem + "_" + std::to_string(seed()) + std::to_string(seed()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

void write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

/// The sample, written once per test process (each test case is one process under ctest).
const fs::path& sample() {
  static TempDir dir("bop_sample");
  static const bool written = [] {
    const heatpose::Status s = bop::write_sample(dir.path);
    if (!s) FAIL("write_sample: " << s.error().message);
    return true;
  }();
  (void)written;
  return dir.path;
}

/// The error's message begins with `file` and holds each of `parts` (the line, the field...).
void check_error(const heatpose::Error& error, const std::string& file, std::initializer_list<std::string> parts) {
  INFO("message: " << error.message);
  CHECK(error.message.rfind(file, 0) == 0);
  for (const std::string& part : parts) CHECK(error.message.find(part) != std::string::npos);
}

const char* const kDiameter = "needs a positive \"diameter\"";
const char* const kAnnotation = "needs cam_R_m2c (9 numbers), cam_t_m2c (3 numbers) and an integer obj_id";
const char* const kTarget = "needs integer scene_id, im_id, obj_id and inst_count";

// A valid one-image scene, for damaging one field at a time.
const char* const kSceneGt = R"({
  "0": [
    {"cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [0, 0, 600], "obj_id": 1}
  ]
})";
const char* const kSceneCamera = R"({
  "0": {"cam_K": [500, 0, 80, 0, 510, 60, 0, 0, 1], "depth_scale": 0.5}
})";

}  // namespace

TEST_CASE("the sample heatpose-bop writes reads back as written", "[bop][dataset]") {
  const fs::path& dir = sample();

  SECTION("models_info.json: names, diameters, symmetries") {
    const auto info = bop::read_models_info((dir / "models_eval" / "models_info.json").string());
    REQUIRE(info);
    REQUIRE(info->size() == 2);
    const bop::ObjectInfo& box = info->at(1);
    const bop::ObjectInfo& cylinder = info->at(2);
    CHECK(box.name == "box with nose");
    CHECK(cylinder.name == "cylinder");
    // nlohmann-json writes doubles in the shortest form that reads back: exact.
    CHECK(box.diameter == heatpose::point_diameter(bop::box_with_nose().vertices));
    CHECK(cylinder.diameter == heatpose::point_diameter(bop::cylinder().vertices));
    CHECK_FALSE(box.symmetric());
    REQUIRE(cylinder.continuous.size() == 1);
    CHECK(cylinder.discrete.empty());
    CHECK(cylinder.continuous[0].axis == Eigen::Vector3d(0, 0, 1));
    CHECK(cylinder.continuous[0].offset == Eigen::Vector3d::Zero());
    const auto models = bop::read_models_info((dir / "models" / "models_info.json").string());
    REQUIRE(models);
    CHECK(models->at(2).diameter == cylinder.diameter);
  }

  SECTION("the scene: annotations, cameras, depth scales, visibilities") {
    const auto scene = bop::read_scene(dir / "test" / "000001", 1);
    REQUIRE(scene);
    CHECK(scene->gts.size() == 90);  // object 1 in 40 images (twice in 10), object 2 in 40
    CHECK(scene->have_gt_info);
    CHECK(scene->depth_scale.size() == 40);
    CHECK(scene->visib.size() == 40);
    const auto camera = heatpose::linemod_camera<double>();
    std::set<int> images;
    for (const bop::GtInstance& g : scene->gts) {
      images.insert(g.im_id);
      CHECK(g.scene_id == 1);
      CHECK((g.obj_id == 1 || g.obj_id == 2));
      CHECK((g.camera.fx == camera.fx && g.camera.fy == camera.fy && g.camera.cx == camera.cx &&
             g.camera.cy == camera.cy));
      CHECK((g.pose.R.transpose() * g.pose.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-12);
      CHECK((g.pose.t.z() > 600 && g.pose.t.z() < 900));
    }
    CHECK(images.size() == 40);
    for (const auto& [im, scale] : scene->depth_scale) CHECK(scale == 1.0);
    for (const auto& [im, fractions] : scene->visib) {
      CHECK(fractions.size() == (im % 4 == 0 ? 3u : 2u));
      for (double f : fractions) CHECK((f >= 0 && f <= 1));
    }
  }

  SECTION("the split: images in id order, the ground-truth table, targets") {
    const auto truth = bop::read_ground_truth(dir / "test");
    REQUIRE(truth);
    CHECK(truth->have_gt_info);
    REQUIRE(truth->images.size() == 40);
    REQUIRE(truth->table.size() == 40);
    int im = 0;
    for (const auto& [key, image] : truth->images) {
      CHECK(key == std::make_pair(1, im));
      CHECK(image.depth_scale == 1.0);
      REQUIRE(image.gts.size() == (im % 4 == 0 ? 3u : 2u));
      const auto& row = truth->table.at(key);
      REQUIRE(row.size() == image.gts.size());
      for (std::size_t g = 0; g < row.size(); ++g) CHECK(row[g].obj_id == image.gts[g].obj_id);
      ++im;
    }
    const auto targets = bop::read_targets(dir / "test_targets_bop19.json");
    REQUIRE(targets);
    CHECK(targets->size() == 80);
    const auto all = bop::every_instance(*truth);
    CHECK(all.size() == 80);  // every (image, object)
    int listed = 0, instances = 0;
    for (const auto& t : *targets) listed += t.inst_count;
    for (const auto& t : all) instances += t.inst_count;
    CHECK(instances == 90);
    CHECK(listed <= instances);  // the file counts the instances at least 10% visible
    for (const auto& t : *targets) CHECK(truth->images.count({t.scene_id, t.im_id}) == 1);
  }

  SECTION("results.csv") {
    const auto results = bop::read_results((dir / "results.csv").string());
    REQUIRE(results);
    CHECK(results->size() == 86);  // 90 instances, 4 missed detections
    for (const auto& e : *results) {
      CHECK(e.scene_id == 1);
      CHECK((e.score >= 0 && e.score < 1));
      CHECK(e.time == 0.02);
    }
  }

  SECTION("depth images") {
    if (!bop::have_depth_png()) {
      CHECK_FALSE(fs::exists(bop::depth_image_path(dir / "test", 1, 0)));
      return;
    }
    const fs::path path = bop::depth_image_path(dir / "test", 1, 7);
    CHECK(path == dir / "test" / "000001" / "depth" / "000007.png");
    const auto width = bop::depth_png_width(path.string());
    REQUIRE(width);
    CHECK(*width == 640);
    const auto depth = bop::read_depth_png(path.string(), 1.0);
    REQUIRE(depth);
    CHECK((depth->width == 640 && depth->height == 480));
    REQUIRE(depth->depth.size() == 640u * 480u);
    std::size_t table = 0, object = 0;
    for (float d : depth->depth) {
      table += d == 1200.f ? 1 : 0;
      object += d > 500.f && d < 1000.f ? 1 : 0;
    }
    CHECK(table > 100000);  // the table plane at 1200 mm
    CHECK(object > 1000);   // and the objects in front of it
    const auto half = bop::read_depth_png(path.string(), 0.5);
    REQUIRE(half);
    for (std::size_t i = 0; i < depth->depth.size(); i += 997) CHECK(half->depth[i] == depth->depth[i] * 0.5f);
  }
}

TEST_CASE("BOP ids, dataset names and depth image paths", "[bop][dataset]") {
  int id = -1;
  CHECK((bop::parse_id("12", id) && id == 12));
  CHECK((bop::parse_id("000007", id) && id == 7));
  CHECK((bop::parse_id("2147483647", id) && id == 2147483647));
  id = 5;
  for (const char* bad : {"", "x", "1x", "-1", "1.5", "2147483648", "99999999999999999999"}) {
    INFO(bad);
    CHECK_FALSE(bop::parse_id(bad, id));
    CHECK(id == 5);
  }
  CHECK(bop::dataset_name_of("/data/bop/lmo") == "lmo");
  CHECK(bop::dataset_name_of("/data/bop/lmo/") == "lmo");
  CHECK(bop::dataset_name_of("tless") == "tless");
  CHECK(bop::depth_image_path("split", 3, 1234567) == fs::path("split") / "000003" / "depth" / "1234567.png");
}

TEST_CASE("depth PNGs: 16-bit values rounded and clamped, read back times the depth scale", "[bop][dataset]") {
  TempDir dir("bop_depth");
  const std::string path = (dir.path / "d.png").string();
  const std::vector<float> mm = {-5.f, 0.4f, 0.6f, 1199.5f, 65535.f, 70000.f};
  const heatpose::Status written = bop::write_depth_png(path, mm, 3, 2);
  if (!bop::have_depth_png()) {
    REQUIRE_FALSE(written);
    CHECK(written.error().code == ErrorCode::Unsupported);
    check_error(written.error(), path, {"libpng"});
    const auto read = bop::read_depth_png(path, 1.0);
    REQUIRE_FALSE(read);
    CHECK(read.error().code == ErrorCode::Unsupported);
    return;
  }
  REQUIRE(written);
  const auto depth = bop::read_depth_png(path, 2.0);
  REQUIRE(depth);
  CHECK((depth->width == 3 && depth->height == 2));
  CHECK(depth->depth == std::vector<float>{0.f, 0.f, 2.f, 2400.f, 131070.f, 131070.f});
  CHECK(*bop::depth_png_width(path) == 3);
  const heatpose::Status wrong_size = bop::write_depth_png(path, mm, 4, 2);
  REQUIRE_FALSE(wrong_size);
  check_error(wrong_size.error(), path, {"width x height"});
}

TEST_CASE("malformed models_info.json: an error naming the file, the line and the field", "[bop][dataset]") {
  TempDir dir("bop_models_info");
  const fs::path file = dir.path / "models_info.json";
  const std::string path = file.string();
  auto read_info = [&](const std::string& text) {
    write_file(file, text);
    auto info = bop::read_models_info(path);
    REQUIRE_FALSE(info);
    return info.error();
  };

  SECTION("a missing file") {
    const auto info = bop::read_models_info((dir.path / "nothing.json").string());
    REQUIRE_FALSE(info);
    CHECK(info.error().code == ErrorCode::IoError);
    check_error(info.error(), (dir.path / "nothing.json").string(), {": cannot open the file"});
  }
  SECTION("not JSON, NaN, a number beyond double's range, not an object") {
    const auto cut = read_info("{\n  \"1\": {");
    CHECK(cut.code == ErrorCode::ParseError);
    check_error(cut, path, {":2: malformed JSON"});
    check_error(read_info("{\"1\": {\"diameter\": NaN}}"), path, {":1: malformed JSON"});
    check_error(read_info("{\"1\": {\"diameter\": 5},\n \"2\": {\"diameter\": 1e999}}"), path,
                {":2: a number is out of range", "1e999"});
    check_error(read_info("[{\"diameter\": 5}]"), path, {":1: expected a JSON object at the top level"});
    check_error(read_info(""), path, {":1: malformed JSON"});
  }
  SECTION("missing keys and wrong types, on the object's line") {
    check_error(read_info("{\"abc\": {\"diameter\": 5}}"), path, {":1: object key 'abc' is not an id"});
    check_error(read_info("{\"-3\": {\"diameter\": 5}}"), path, {"object key '-3' is not an id"});
    check_error(read_info("{\"1\": {\"diameter\": 5},\n\n \"2\": {\"name\": \"x\"}}"), path,
                {":3: object 2 ", kDiameter});
    check_error(read_info("{\"1\": {\"diameter\": \"12\"}}"), path, {":1: object 1 ", kDiameter});
    check_error(read_info("{\"1\": {\"diameter\": -1}}"), path, {kDiameter});
    check_error(read_info("{\"1\": {\"diameter\": 0}}"), path, {kDiameter});
    check_error(read_info("{\"1\": {\"diameter\": null}}"), path, {kDiameter});
    check_error(read_info("{\"1\": 3}"), path, {kDiameter});
    check_error(read_info("{\"1\": {\"diameter\": 5, \"name\": 5}}"), path, {"object 1: \"name\" must be a string"});
    check_error(read_info("{\"1\": {\"diameter\": 5, \"symmetries_discrete\": 3}}"), path,
                {"object 1: symmetries_discrete must be a list"});
    check_error(read_info("{\"1\": {\"diameter\": 5, \"symmetries_discrete\": [[1, 2]]}}"), path,
                {"object 1: a discrete symmetry must be 16 numbers"});
    check_error(
        read_info("{\"1\": {\"diameter\": 5, \"symmetries_discrete\": [[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, "
                  "0, \"1\"]]}}"),
        path, {"object 1: a discrete symmetry must be 16 numbers"});
    check_error(read_info("{\"1\": {\"diameter\": 5, \"symmetries_continuous\": {}}}"), path,
                {"object 1: symmetries_continuous must be a list"});
    check_error(read_info("{\"1\": {\"diameter\": 5, \"symmetries_continuous\": [{\"axis\": [0, 0, 1]}]}}"), path,
                {"object 1: a continuous symmetry needs 3-number axis and offset"});
    check_error(
        read_info("{\"1\": {\"diameter\": 5, \"symmetries_continuous\": [{\"axis\": [0, 1], \"offset\": [0, 0, 0]}]}}"),
        path, {"a continuous symmetry needs 3-number axis and offset"});
  }
  SECTION("a valid file with a discrete symmetry") {
    write_file(
        file,
        R"({"7": {"diameter": 12.5, "symmetries_discrete": [[-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 3, 0, 0, 0, 1]]}})");
    const auto info = bop::read_models_info(path);
    REQUIRE(info);
    REQUIRE(info->at(7).discrete.size() == 1);
    CHECK(info->at(7).discrete[0].R == Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix());
    CHECK(info->at(7).discrete[0].t == Eigen::Vector3d(0, 0, 3));
    CHECK(info->at(7).name.empty());
  }
}

TEST_CASE("malformed scene files: an error naming the file, the line and the field", "[bop][dataset]") {
  TempDir dir("bop_scene");
  const fs::path scene = dir.path / "test" / "000001";
  const std::string gt = (scene / "scene_gt.json").string(), cam = (scene / "scene_camera.json").string(),
                    info = (scene / "scene_gt_info.json").string();
  write_file(gt, kSceneGt);
  write_file(cam, kSceneCamera);
  auto fails = [&](const std::string& file, const std::string& text) {
    write_file(file, text);
    auto s = bop::read_scene(scene, 1);
    REQUIRE_FALSE(s);
    return s.error();
  };

  SECTION("the valid scene, without scene_gt_info.json") {
    const auto s = bop::read_scene(scene, 1);
    REQUIRE(s);
    REQUIRE(s->gts.size() == 1);
    CHECK_FALSE(s->have_gt_info);
    CHECK(s->visib.empty());
    CHECK(s->depth_scale.at(0) == 0.5);
    CHECK((s->gts[0].camera.fx == 500 && s->gts[0].camera.fy == 510 && s->gts[0].camera.cx == 80 &&
           s->gts[0].camera.cy == 60));
    CHECK(s->gts[0].pose.t == Eigen::Vector3d(0, 0, 600));
    const auto truth = bop::read_ground_truth(dir.path / "test");
    REQUIRE(truth);
    CHECK_FALSE(truth->have_gt_info);
    CHECK(truth->images.at({1, 0}).depth_scale == 0.5);
    CHECK(truth->table.at({1, 0})[0].visib_fract == 1.0);  // unknown: fully visible
  }
  SECTION("missing files") {
    fs::remove(cam);
    auto s = bop::read_scene(scene, 1);
    REQUIRE_FALSE(s);
    CHECK(s.error().code == ErrorCode::IoError);
    check_error(s.error(), cam, {": cannot open the file"});
    fs::remove(gt);
    s = bop::read_scene(scene, 1);
    REQUIRE_FALSE(s);
    check_error(s.error(), gt, {": cannot open the file"});
  }
  SECTION("scene_gt.json") {
    check_error(fails(gt, "{\"x\": []}"), gt, {":1: image key 'x' is not an id"});
    check_error(fails(gt, "{\"0\": 3}"), gt, {":1: image 0 must hold a list of annotations"});
    check_error(fails(gt, "{\"0\": [{\"obj_id\": 1}]}"), gt, {":1: image 0, annotation 0: ", kAnnotation});
    check_error(fails(gt,
                      "{\"0\": [\n{\"cam_R_m2c\": [1, 0, 0, 0, 1, 0, 0, 0, 1], \"cam_t_m2c\": [0, 0], "
                      "\"obj_id\": 1}]}"),
                gt, {"image 0, annotation 0", kAnnotation});
    check_error(fails(gt,
                      "{\n\"0\": [{\"cam_R_m2c\": [1, 0, 0, 0, 1, 0, 0, 0, 1], \"cam_t_m2c\": [0, 0, 600], "
                      "\"obj_id\": 1}, {\"cam_R_m2c\": [1, 0, 0, 0, 1, 0, 0, 0, 1], \"cam_t_m2c\": [0, 0, 600], "
                      "\"obj_id\": 1.5}]}"),
                gt, {":2: image 0, annotation 1: ", kAnnotation});
    check_error(fails(gt,
                      "{\"0\": [{\"cam_R_m2c\": [1, 0, 0, 0, 1, 0, 0, 0, 1], \"cam_t_m2c\": [0, 0, 600], "
                      "\"obj_id\": \"1\"}]}"),
                gt, {kAnnotation});
    check_error(fails(gt,
                      "{\"0\": [{\"cam_R_m2c\": [1, 0, 0, 0, 1, 0, 0, 0, true], \"cam_t_m2c\": [0, 0, 600], "
                      "\"obj_id\": 1}]}"),
                gt, {kAnnotation});
    check_error(fails(gt,
                      "{\"0\": [{\"cam_R_m2c\": [1, 0, 0, 0, 1, 0, 0, 0, 1],\n \"cam_t_m2c\": [0, NaN, 600], "
                      "\"obj_id\": 1}]}"),
                gt, {":2: malformed JSON"});
    check_error(fails(gt,
                      "{\"0\": [{\"cam_R_m2c\": [1, 0, 0, 0, 1, 0, 0, 0, 1],\n \"cam_t_m2c\": [0, -1e400, 600], "
                      "\"obj_id\": 1}]}"),
                gt, {":2: a number is out of range", "-1e400"});
  }
  SECTION("scene_camera.json") {
    check_error(fails(cam, "{}"), cam, {":1: image 0 needs \"cam_K\" (9 numbers)"});
    check_error(fails(cam, "{\"0\": [500, 0, 80, 0, 510, 60, 0, 0, 1]}"), cam, {"image 0 needs \"cam_K\" (9 numbers)"});
    check_error(fails(cam, "{\"1\": {},\n \"0\": {\"cam_K\": [500, 0, 80, 0, 510, 60, 0, 0]}}"), cam,
                {":2: image 0 needs \"cam_K\" (9 numbers)"});
    check_error(fails(cam, "{\"0\": {\"cam_K\": [500, 0, 80, 0, 510, 60, 0, 0, \"1\"]}}"), cam, {"needs \"cam_K\""});
    check_error(fails(cam, "{\"0\": {\"cam_K\": [1e999, 0, 80, 0, 510, 60, 0, 0, 1]}}"), cam,
                {":1: a number is out of range"});
    // A depth scale that is not a number is ignored (1), as bop_toolkit's readers would fail
    // only when the depth images are read; python/heatpose/bop.py does the same.
    write_file(cam, "{\"0\": {\"cam_K\": [500, 0, 80, 0, 510, 60, 0, 0, 1], \"depth_scale\": \"x\"}}");
    const auto s = bop::read_scene(scene, 1);
    REQUIRE(s);
    CHECK(s->depth_scale.empty());
  }
  SECTION("scene_gt_info.json") {
    check_error(fails(info, "{\"0\": 3}"), info, {":1: image 0 must hold a list"});
    check_error(fails(info, "{\"z\": []}"), info, {":1: image z must hold a list"});
    check_error(fails(info, "{\n\"0\": [{\"px_count_all\": 5}]}"), info,
                {":2: image 0: every entry needs visib_fract"});
    check_error(fails(info, "{\"0\": [{\"visib_fract\": \"0.5\"}]}"), info, {"every entry needs visib_fract"});
    check_error(fails(info, "{\"0\": [{\"visib_fract\": 0.5}"), info, {":1: malformed JSON"});
    write_file(info, "{\"0\": [{\"visib_fract\": 0.25}]}");
    const auto truth = bop::read_ground_truth(dir.path / "test");
    REQUIRE(truth);
    CHECK(truth->have_gt_info);
    CHECK(truth->table.at({1, 0})[0].visib_fract == 0.25);
  }
  SECTION("the split folder") {
    const auto missing = bop::read_ground_truth(dir.path / "val");
    REQUIRE_FALSE(missing);
    check_error(missing.error(), (dir.path / "val").string(), {": "});
    fs::create_directories(dir.path / "empty" / "not_a_scene");
    const auto empty = bop::read_ground_truth(dir.path / "empty");
    REQUIRE_FALSE(empty);
    CHECK(empty.error().message == "no ground truth found under " + (dir.path / "empty").string());
    write_file(gt, "{\"0\": [{\"obj_id\": 1}]}");
    const auto broken = bop::read_ground_truth(dir.path / "test");
    REQUIRE_FALSE(broken);
    check_error(broken.error(), gt, {kAnnotation});
  }
}

TEST_CASE("malformed targets and results: an error naming the file and the field", "[bop][dataset]") {
  TempDir dir("bop_targets");
  const fs::path targets = dir.path / "test_targets_bop19.json";
  const std::string path = targets.string();
  auto fails = [&](const std::string& text) {
    write_file(targets, text);
    auto t = bop::read_targets(targets);
    REQUIRE_FALSE(t);
    return t.error();
  };

  SECTION("test_targets_bop19.json") {
    const auto missing = bop::read_targets(dir.path / "none.json");
    REQUIRE_FALSE(missing);
    check_error(missing.error(), (dir.path / "none.json").string(), {": cannot open the file"});
    check_error(fails("[{"), path, {": malformed JSON"});
    check_error(fails("{}"), path, {": expected a list of targets"});
    check_error(fails("[{\"scene_id\": 1, \"im_id\": 0, \"obj_id\": 1}]"), path, {": target 0 ", kTarget});
    check_error(fails("[{\"scene_id\": 1, \"im_id\": 0, \"obj_id\": 1, \"inst_count\": 1},\n"
                      " {\"scene_id\": 1, \"im_id\": \"0\", \"obj_id\": 1, \"inst_count\": 1}]"),
                path, {": target 1 ", kTarget});
    check_error(fails("[{\"scene_id\": 1, \"im_id\": 0, \"obj_id\": 1, \"inst_count\": 1.5}]"), path, {kTarget});
    check_error(fails("[3]"), path, {": target 0 ", kTarget});
    check_error(fails("[{\"scene_id\": 1, \"im_id\": 0, \"obj_id\": 1, \"inst_count\": 1e999}]"), path,
                {":1: a number is out of range"});
    write_file(targets, "[{\"scene_id\": 2, \"im_id\": 3, \"obj_id\": 4, \"inst_count\": 5}]");
    const auto t = bop::read_targets(targets);
    REQUIRE(t);
    REQUIRE(t->size() == 1);
    CHECK(((*t)[0].scene_id == 2 && (*t)[0].im_id == 3 && (*t)[0].obj_id == 4 && (*t)[0].inst_count == 5));
  }
  SECTION("results CSV") {
    const std::string csv = (dir.path / "results.csv").string();
    const std::string header = "scene_id,im_id,obj_id,score,R,t,time\n";
    const std::string rotation = "1 0 0 0 1 0 0 0 1", translation = "0 0 600";
    auto fails_csv = [&](const std::string& text) {
      write_file(csv, text);
      auto r = bop::read_results(csv);
      REQUIRE_FALSE(r);
      return r.error();
    };
    const auto missing = bop::read_results((dir.path / "none.csv").string());
    REQUIRE_FALSE(missing);
    CHECK(missing.error().code == ErrorCode::IoError);
    check_error(missing.error(), (dir.path / "none.csv").string(), {": cannot open the file"});
    check_error(fails_csv(""), csv, {":1: empty file"});
    check_error(fails_csv("a,b\n"), csv, {":1: expected the header"});
    check_error(fails_csv(header + "1,0,1,nan," + rotation + "," + translation + ",0.1\n"), csv,
                {":2: score 'nan' is not a finite number"});
    check_error(fails_csv(header + "1,0,1,0.5,1 0 0 0 1 0 0 0 nan," + translation + ",0.1\n"), csv,
                {":2: R must be 9 finite numbers"});
    check_error(fails_csv(header + "1,0,1,0.5," + rotation + ",0 0,0.1\n"), csv, {":2: t must be 3 finite numbers"});
    check_error(fails_csv(header + "1,0,x,0.5," + rotation + "," + translation + ",0.1\n"), csv,
                {":2: obj_id 'x' is not a non-negative integer"});
    check_error(fails_csv(header + "1,0,1,0.5," + rotation + "\n"), csv, {":2: expected 7 comma-separated fields"});
    write_file(csv, header + "1,0,1,0.5," + rotation + "," + translation + ",0.1\n");
    const auto r = bop::read_results(csv);
    REQUIRE(r);
    REQUIRE(r->size() == 1);
    CHECK((*r)[0].pose.t == Eigen::Vector3d(0, 0, 600));
  }
}

TEST_CASE("unreadable depth images: an error naming the file", "[bop][dataset]") {
  TempDir dir("bop_bad_depth");
  const std::string garbage = (dir.path / "000000.png").string(), missing = (dir.path / "000001.png").string();
  write_file(garbage, "not a png");
  for (const std::string& path : {garbage, missing}) {
    const auto depth = bop::read_depth_png(path, 1.0);
    REQUIRE_FALSE(depth);
    check_error(depth.error(), path, {": "});
    const auto width = bop::depth_png_width(path);
    REQUIRE_FALSE(width);
    check_error(width.error(), path, {": "});
  }
}

TEST_CASE("bop_render_camera: masks sample each pixel at (u + 0.5, v + 0.5), as bop_toolkit's OpenGL renderer",
          "[bop][vsd]") {
  // A tilted quad at ~500 mm; the oracle is OpenGL's rule transcribed: pixel (u, v) is
  // covered when the image point (u + 0.5, v + 0.5) lies inside the projected quad.
  Eigen::Matrix3Xd v(3, 4);
  v << -60, 55, 70, -50,  //
      -40, -50, 45, 60,   //
      0, 10, -5, 0;
  Eigen::Matrix3Xi f(3, 2);
  f << 0, 0, 1, 2, 2, 3;
  const heatpose::PoseD pose(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix(),
                             Eigen::Vector3d(13.7, -9.2, 500));
  const auto camera = heatpose::linemod_camera<double>();
  const Eigen::Matrix2Xd uv = camera.project(pose.apply(v));
  const auto inside = [&](double x, double y, double& margin) {
    margin = 1e9;
    int sign = 0;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d a = uv.col(i), b = uv.col((i + 1) % 4);
      const double cross = (b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x());
      margin = std::min(margin, std::abs(cross) / (b - a).norm());
      const int s = cross > 0 ? 1 : -1;
      if (sign == 0) sign = s;
      if (s != sign) return false;
    }
    return true;
  };
  heatpose::synth::RasterOptions<double> raster;
  const auto count_mismatches = [&](const heatpose::PinholeCameraD& render_camera) {
    const auto view = heatpose::synth::render_mesh(v, f, pose, render_camera, raster);
    REQUIRE(view);
    int mismatches = 0, covered = 0;
    for (int y = 0; y < raster.height; ++y)
      for (int x = 0; x < raster.width; ++x) {
        double margin = 0;
        const bool want = inside(x + 0.5, y + 0.5, margin);
        const bool got = view->depth[static_cast<std::size_t>(y * raster.width + x)] > 0;
        covered += got;
        if (margin > 1e-6) mismatches += want != got;  // points on an edge: either is right
      }
    REQUIRE(covered > 5000);
    return mismatches;
  };
  CHECK(count_mismatches(bop::bop_render_camera(camera)) == 0);
  CHECK(count_mismatches(camera) > 100);  // heatpose's own convention: half a pixel off, on every edge
}
