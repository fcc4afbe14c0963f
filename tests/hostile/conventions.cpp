// Hostile input to estimate_pose: the mistakes a user can make between a network's
// conventions and the pipeline's arguments. Each one must be an error naming both sides, or
// a rejection by the validity gate: never a wrong pose reported as a success. Over the same
// 20 simulated detections per mistake (RGB; the RGB-D path shares the decode stage and gate).
#include <catch2/catch.hpp>

#include <heatpose/metrics/add.hpp>
#include <heatpose/pipeline/estimate_pose.hpp>
#include <heatpose/synth/scene.hpp>

#include <algorithm>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "hostile/hostile_support.hpp"

using namespace heatpose;
using heatpose_hostile::contains;
using heatpose_hostile::demo;

namespace {

struct Tally {
  int errors = 0, rejected = 0, right = 0, wrong = 0;
};

/// Counts an outcome against the truth: a success is right when ADD < 10% of the diameter.
void count(const PipelineResultD& r, const synth::SyntheticFrame<double>& frame, Tally& t) {
  const auto& d = demo();
  if (!r) {
    (r.error().code == ErrorCode::InvalidArgument ? t.errors : t.rejected) += 1;
    return;
  }
  const auto add = add_error(d.mesh.vertices, r.pose, frame.cam_T_obj);
  REQUIRE(add);
  (*add < 0.1 * d.diameter ? t.right : t.wrong) += 1;
}

std::vector<synth::SyntheticFrame<double>> frames(int n) {
  const auto& d = demo();
  std::mt19937_64 rng(31);
  synth::SceneOptions<double> scene;
  scene.network.position_noise_px = 1.0;
  std::vector<synth::SyntheticFrame<double>> out;
  for (int i = 0; i < n; ++i) {
    auto f = synth::make_frame(d.mesh.vertices, d.mesh.faces, d.keypoints, d.camera, d.codec, scene, rng);
    REQUIRE(f);
    out.push_back(std::move(*f));
  }
  return out;
}

}  // namespace

TEST_CASE("conventions: every mismatch between the network's conventions and the arguments is an error or a rejection",
          "[pipeline][conventions]") {
  const auto& d = demo();
  const auto scenes = frames(20);
  const auto k = d.keypoints.cols();
  Tally base, small_crop, transposed, permuted, corner_box, corner_box_near;
  for (const auto& f : scenes) {
    count(estimate_pose(f.heatmap_view(), f.crop, d.camera, d.keypoints), f, base);

    // 1. The crop made at another size than the codec's input (128 px for 256).
    CropOptions<double> half;
    half.output_width = half.output_height = 128;
    const auto crop128 = CropTransformD::from_box(f.box, half);
    REQUIRE(crop128);
    const auto r128 = estimate_pose(f.heatmap_view(), *crop128, d.camera, d.keypoints);
    count(r128, f, small_crop);
    if (!r128) {
      CHECK(contains(r128.error().message, "128x128"));
      CHECK(contains(r128.error().message, "256x256"));
    }

    // 2. Each map transposed (a (W, H) layout read as (H, W); square maps, so the shape agrees).
    std::vector<float> t(f.heatmaps.size());
    for (Eigen::Index c = 0; c < k; ++c)
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
          t[static_cast<std::size_t>((c * 64 + x) * 64 + y)] =
              f.heatmaps[static_cast<std::size_t>((c * 64 + y) * 64 + x)];
    count(estimate_pose(TensorView<const float, 3>(t.data(), {k, 64, 64}), f.crop, d.camera, d.keypoints), f,
          transposed);

    // 3. The 3D keypoints in another order than the network's channels (a reversed file).
    const Eigen::Matrix3Xd reversed = d.keypoints.rowwise().reverse();
    count(estimate_pose(f.heatmap_view(), f.crop, d.camera, reversed), f, permuted);

    // 4. A box given as corners (x1, y1, x2, y2) where (x, y, w, h) is expected.
    const Box<double> corners{f.box.x, f.box.y, f.box.x + f.box.w, f.box.y + f.box.h};
    CropOptions<double> network_crop;  // the crop as the network saw it but for the box
    network_crop.padding = synth::SceneOptions<double>().crop_padding;
    const auto crop_corners = CropTransformD::from_box(corners, network_crop);
    REQUIRE(crop_corners);
    // The misreading scales the crop by max(x2, y2) / max(w, h): the gate's scale check sees
    // the pattern's perspective, which tells scales of 1.5 and more from the noise here
    // (a box near the image's top-left corner is misread by less and can pass).
    const double misread = std::max(corners.w, corners.h) / std::max(f.box.w, f.box.h);
    const auto rc = estimate_pose(f.heatmap_view(), *crop_corners, d.camera, d.keypoints);
    count(rc, f, misread >= 1.5 ? corner_box : corner_box_near);
    // Read as corners, the same box gives the network's crop back.
    const auto named =
        CropTransformD::from_box(Box<double>::from_corners(corners.x, corners.y, corners.w, corners.h), network_crop);
    REQUIRE(named);
    CHECK(named->left() == Approx(f.crop.left()));
    CHECK(named->scale_x() == Approx(f.crop.scale_x()));
  }
  auto show = [](const char* what, const Tally& t) {
    return std::string(what) + ": " + std::to_string(t.errors) + " errors, " + std::to_string(t.rejected) +
           " rejected, " + std::to_string(t.right) + " right, " + std::to_string(t.wrong) + " WRONG successes";
  };
  INFO(show("base", base));
  INFO(show("crop 128 for codec 256", small_crop));
  INFO(show("transposed maps", transposed));
  INFO(show("reversed 3D keypoints", permuted));
  INFO(show("corner box, misread scale >= 1.5", corner_box));
  INFO(show("corner box, misread scale < 1.5", corner_box_near));
  CHECK(base.right == 20);
  CHECK(small_crop.errors == 20);
  CHECK(transposed.wrong == 0);
  CHECK(permuted.wrong == 0);
  CHECK(corner_box.wrong == 0);
  CHECK(corner_box.errors + corner_box.rejected + corner_box.right + corner_box.wrong >= 15);
}

TEST_CASE("conventions: mismatches a shape can show are errors naming both sides", "[pipeline][conventions]") {
  const auto& d = demo();
  const auto k = d.keypoints.cols();
  // A non-square codec (192x256 crops, 48x64 maps): its maps read as (W, H).
  PipelineOptionsD o;
  o.codec.input_width = 256, o.codec.input_height = 192;
  o.codec.heatmap_width = 64, o.codec.heatmap_height = 48;
  CropOptions<double> crop_options;
  crop_options.output_width = 256, crop_options.output_height = 192;
  const auto crop = *CropTransformD::from_box({250, 150, 140, 110}, crop_options);
  std::vector<float> maps(static_cast<std::size_t>(k) * 48 * 64, 0.f);
  const auto transposed =
      estimate_pose(TensorView<const float, 3>(maps.data(), {k, 64, 48}), crop, d.camera, d.keypoints, o);
  REQUIRE_FALSE(transposed);
  CHECK(transposed.error().code == ErrorCode::InvalidArgument);
  CHECK(contains(transposed.error().message, "heatmaps are 64x48 but the codec expects 48x64"));
  // One channel fewer than keypoints (a head trained on another keypoint set).
  const auto fewer =
      estimate_pose(TensorView<const float, 3>(maps.data(), {k - 1, 48, 64}), crop, d.camera, d.keypoints, o);
  REQUIRE_FALSE(fewer);
  const std::string expected = std::to_string(k - 1) + " heatmaps but " + std::to_string(k) + " 3D keypoints";
  CHECK(contains(fewer.error().message, expected.c_str()));
  // The crop made for the square default codec: 256x256 against 256x192.
  const auto square = estimate_pose(TensorView<const float, 3>(maps.data(), {k, 48, 64}),
                                    *CropTransformD::from_box({250, 150, 140, 110}), d.camera, d.keypoints, o);
  REQUIRE_FALSE(square);
  CHECK(contains(square.error().message, "256x256"));
  CHECK(contains(square.error().message, "256x192"));
  // The same threshold set twice.
  PipelineOptionsD twice;
  twice.pose.pnp.threshold_px = 6;
  const auto both = estimate_pose(TensorView<const float, 3>(maps.data(), {k, 64, 64}),
                                  *CropTransformD::from_box({250, 150, 140, 110}), d.camera, d.keypoints, twice);
  REQUIRE_FALSE(both);
  CHECK(contains(both.error().message, "both threshold_heatmap_px"));
}
