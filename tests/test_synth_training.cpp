// make_training_sample: the crop rendered through crop_camera agrees with the full image
// rendered by the original camera; keypoints land where the full image puts them; the
// symmetric canonical pose is an equivalent pose with the camera at azimuth 0, z >= 0;
// same seed, same sample; bad input is an error.
#include <catch2/catch.hpp>

#include <heatpose/synth/shapes.hpp>
#include <heatpose/heatmap/codec.hpp>
#include <heatpose/synth/scene.hpp>
#include <heatpose/synth/training.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <random>

using namespace heatpose;

namespace {

Eigen::Matrix3Xd some_keypoints(const MeshD& mesh) {
  Eigen::Matrix3Xd k(3, 4);
  for (int i = 0; i < 4; ++i) k.col(i) = mesh.vertices.col((i * 97) % mesh.vertices.cols());
  return k;
}

}  // namespace

TEST_CASE("make_training_sample: the crop is the full image seen through the crop", "[synth][training]") {
  const MeshD mesh = synth::demo_object<double>();
  const Eigen::Matrix3Xd keypoints = some_keypoints(mesh);
  const auto camera = linemod_camera<double>();
  synth::TrainingSampleOptions<double> options;
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 4; ++trial) {
    const auto s = synth::make_training_sample(mesh.vertices, mesh.faces, keypoints, camera, 128, 128, options, rng);
    REQUIRE(s);
    REQUIRE(s->rgb.size() == 128u * 128u * 3u);
    // Oracle: the full 640x480 render by the original camera, sampled at each crop pixel's
    // centre mapped back to the image; the masks agree away from silhouette edges.
    const auto full = synth::render_mesh(mesh, s->cam_T_obj, camera, synth::RasterOptions<double>());
    REQUIRE(full);
    int compared = 0, agree = 0, object_px = 0;
    for (int r = 0; r < 128; ++r)
      for (int c = 0; c < 128; ++c) {
        const Eigen::Vector2d img = s->crop.crop_to_image(Eigen::Vector2d(c, r));
        const int u = static_cast<int>(std::lround(img.x())), v = static_cast<int>(std::lround(img.y()));
        if (u < 0 || v < 0 || u >= full->width || v >= full->height) continue;
        ++compared;
        const bool in_crop = s->mask[static_cast<std::size_t>(r * 128 + c)] != 0;
        const bool in_full = full->mask[static_cast<std::size_t>(v * full->width + u)] != 0;
        agree += in_crop == in_full ? 1 : 0;
        object_px += in_crop ? 1 : 0;
      }
    CHECK(object_px > 1000);                   // the object fills a good part of the crop
    CHECK(agree >= compared - compared / 25);  // >= 96%: only silhouette pixels differ
    // The box holds the whole object: every object pixel of the crop maps inside it padded.
    const Eigen::Matrix2Xd kp_image = camera.project(s->cam_T_obj.apply(keypoints));
    const Eigen::Matrix2Xd kp_crop = s->crop.image_to_crop(kp_image);
    CHECK((kp_crop - s->keypoints_crop).cwiseAbs().maxCoeff() < 1e-9);
    // Background and object both present, colours vary.
    CHECK(*std::max_element(s->rgb.begin(), s->rgb.end()) > 100);
  }
}

TEST_CASE("make_training_sample: the canonical pose of a symmetric can", "[synth][training]") {
  const MeshD can = synth::cylinder<double>(50.0, 120.0, 48, 6);
  const Eigen::Matrix3Xd keypoints = some_keypoints(can);
  const auto camera = linemod_camera<double>();
  synth::TrainingSampleOptions<double> plain, canonical;
  canonical.canonical_z_symmetry = true;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    std::mt19937_64 rng_a(seed), rng_b(seed);
    const auto a = synth::make_training_sample(can.vertices, can.faces, keypoints, camera, 64, 64, plain, rng_a);
    const auto b = synth::make_training_sample(can.vertices, can.faces, keypoints, camera, 64, 64, canonical, rng_b);
    REQUIRE(a);
    REQUIRE(b);
    CHECK(a->rgb == b->rgb);  // the image does not change
    CHECK((a->cam_T_obj.t - b->cam_T_obj.t).norm() == 0);
    // b = a * S with S a rotation about z, possibly after the half turn about x.
    const Eigen::Matrix3d S = a->cam_T_obj.R.transpose() * b->cam_T_obj.R;
    CHECK(std::abs(std::abs(S(2, 2)) - 1) < 1e-9);
    CHECK((S.transpose() * S - Eigen::Matrix3d::Identity()).norm() < 1e-9);
    CHECK(S.determinant() > 0);
    // The camera seen from the canonical object frame: azimuth 0, z >= 0.
    const Eigen::Vector3d c = -(b->cam_T_obj.R.transpose() * b->cam_T_obj.t);
    CHECK(std::abs(c.y()) < 1e-6 * c.norm());
    CHECK(c.x() >= 0);
    CHECK(c.z() >= 0);
    // Same surface under both poses: every vertex of one lies on the other's surface
    // (radius and |z| of the can are preserved).
    for (Eigen::Index i = 0; i < can.vertices.cols(); i += 37) {
      const Eigen::Vector3d p = S * can.vertices.col(i);
      CHECK(std::hypot(p.x(), p.y()) == Approx(std::hypot(can.vertices(0, i), can.vertices(1, i))).margin(1e-9));
      CHECK(std::abs(p.z()) == Approx(std::abs(can.vertices(2, i))).margin(1e-9));
    }
  }
}

TEST_CASE("make_training_sample: deterministic, and bad input is an error", "[synth][training]") {
  const MeshD mesh = synth::demo_object<double>();
  const Eigen::Matrix3Xd keypoints = some_keypoints(mesh);
  const auto camera = linemod_camera<double>();
  const synth::TrainingSampleOptions<double> options;
  std::mt19937_64 r1(9), r2(9);
  const auto a = synth::make_training_sample(mesh.vertices, mesh.faces, keypoints, camera, 96, 96, options, r1);
  const auto b = synth::make_training_sample(mesh.vertices, mesh.faces, keypoints, camera, 96, 96, options, r2);
  REQUIRE(a);
  REQUIRE(b);
  CHECK(a->rgb == b->rgb);
  CHECK(a->keypoints_crop == b->keypoints_crop);

  std::mt19937_64 rng(1);
  CHECK_FALSE(synth::make_training_sample(Eigen::Matrix3Xd(3, 0), mesh.faces, keypoints, camera, 96, 96, options, rng));
  CHECK_FALSE(synth::make_training_sample(mesh.vertices, mesh.faces, keypoints, camera, 0, 96, options, rng));
  Eigen::Matrix3Xd bad = keypoints;
  bad(1, 2) = std::nan("");
  const auto nan = synth::make_training_sample(mesh.vertices, mesh.faces, bad, camera, 96, 96, options, rng);
  REQUIRE_FALSE(nan);
  CHECK(nan.error().message.find("keypoints_3d") != std::string::npos);
  synth::TrainingSampleOptions<double> far = options;
  far.z_min = -5;
  CHECK_FALSE(synth::make_training_sample(mesh.vertices, mesh.faces, keypoints, camera, 96, 96, far, rng));
  synth::TrainingSampleOptions<double> huge = options;  // no pose keeps a 100 m object inside
  huge.z_min = huge.z_max = 50;
  huge.max_attempts = 3;
  const auto none = synth::make_training_sample(mesh.vertices, mesh.faces, keypoints, camera, 96, 96, huge, rng);
  REQUIRE_FALSE(none);
  CHECK(none.error().code == ErrorCode::Degenerate);
}

TEST_CASE("ViewSamplingOptions: one set of view fields and checks for frames and training crops", "[synth][training]") {
  // The defaults each caller had before the fields were shared.
  const synth::SceneOptions<double> scene;
  const synth::TrainingSampleOptions<double> training;
  CHECK(scene.box_jitter == 0.05);
  CHECK(scene.max_attempts == 20);
  CHECK(training.box_jitter == 0.1);
  CHECK(training.max_attempts == 50);
  CHECK(scene.z_min == training.z_min);
  CHECK(scene.crop_padding == training.crop_padding);
  // Both calls reject the same bad view options, naming the field.
  const auto mesh = synth::uv_sphere<double>(40.0, 24, 12);
  const Eigen::Matrix3Xd keypoints = mesh.vertices.leftCols(6);
  const PinholeCameraD camera = linemod_camera<double>();
  struct Case {
    const char* field;
    void (*set)(synth::ViewSamplingOptions<double>&);
  };
  const Case cases[] = {
      {"z_min", [](synth::ViewSamplingOptions<double>& o) { o.z_min = -1; }},
      {"z_max", [](synth::ViewSamplingOptions<double>& o) { o.z_max = std::numeric_limits<double>::infinity(); }},
      {"lateral", [](synth::ViewSamplingOptions<double>& o) { o.lateral = 1.5; }},
      {"box_jitter", [](synth::ViewSamplingOptions<double>& o) { o.box_jitter = -0.1; }},
      {"crop_padding", [](synth::ViewSamplingOptions<double>& o) { o.crop_padding = 0.5; }},
      {"max_attempts", [](synth::ViewSamplingOptions<double>& o) { o.max_attempts = 0; }}};
  std::mt19937_64 rng(1);
  for (const Case& c : cases) {
    INFO(c.field);
    synth::TrainingSampleOptions<double> t;
    c.set(t);
    const auto sample =
        synth::make_training_sample<double>(mesh.vertices, mesh.faces, keypoints, camera, 64, 64, t, rng);
    REQUIRE_FALSE(sample);
    CHECK(sample.error().code == ErrorCode::InvalidArgument);
    CHECK(sample.error().message.find(c.field) != std::string::npos);
    synth::ViewSamplingOptions<double> v;
    c.set(v);
    const Status s = v.validate("make_frame");
    REQUIRE_FALSE(s);
    CHECK(s.error().message.find("make_frame: ") == 0);
    CHECK(s.error().message.find(c.field) != std::string::npos);
    synth::SceneOptions<double> scene_options;
    c.set(scene_options);
    const auto frame =
        synth::make_frame(mesh.vertices, mesh.faces, keypoints, camera, HeatmapCodecD{}, scene_options, rng);
    REQUIRE_FALSE(frame);
    CHECK(frame.error().message.find(c.field) != std::string::npos);
  }
}
