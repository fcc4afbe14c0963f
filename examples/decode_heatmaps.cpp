// Renders Gaussian targets for a few keypoints, adds noise as a network would, decodes them
// with every refinement and prints the errors in crop px; writes a PNG grid of the noisy
// heatmaps with the truth (white ring) and each decoder's keypoint marked.
//
//   decode_heatmaps [--noise SIGMA] [--out DIR]
#include <heatpose/heatmap/codec.hpp>
#include <heatpose/heatmap/decode.hpp>
#include <heatpose/heatmap/render.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "common/args.hpp"
#include "common/draw.hpp"
#include "common/image.hpp"

namespace {

using heatpose::Refinement;
using heatpose_examples::Rgb;

constexpr int kKeypoints = 6;
constexpr int kZoom = 16;  // screen px per heatmap px
constexpr int kCrop = 7;   // half-size of the shown window, heatmap px
const char* const kNames[] = {"Argmax", "QuarterOffset", "Dark", "SoftArgmax"};
const Rgb kColours[] = {heatpose_examples::kRed, heatpose_examples::kBlue, heatpose_examples::kGreen,
                        heatpose_examples::kYellow};

}  // namespace

int main(int argc, char** argv) {
  double noise = 0.03;
  std::string out = ".";
  heatpose_examples::Args args("decode_heatmaps",
                               "Renders Gaussian targets for 6 keypoints, adds noise as a network would, decodes them\n"
                               "with every refinement, prints the errors and writes decode_heatmaps.png.");
  args.option("--noise", noise, "standard deviation of the added noise (the maps peak at 1)", 0.0, 10.0)
      .option("--out", out, "folder for the picture (created if missing)", "DIR");
  if (const int exit_code = args.parse(argc, argv); exit_code >= 0) return exit_code;
  if (!heatpose_examples::make_output_dir("decode_heatmaps", out)) return 1;
  const std::string output = heatpose_examples::shown_path(out + "/decode_heatmaps.png");
  const heatpose::HeatmapCodecD codec;  // 256x256 crop -> 64x64 maps, sigma 2, pixel-area alignment

  // Keypoints in crop px, two of them close to the crop border.
  Eigen::Matrix2Xd keypoints(2, kKeypoints);
  keypoints << 37.3, 128.9, 201.6, 90.1, 6.2, 244.7,  //
      52.8, 140.2, 77.5, 210.9, 120.4, 251.3;
  const int size = codec.heatmap_height;
  std::vector<float> maps(static_cast<std::size_t>(kKeypoints * size * size));
  const heatpose::TensorView<float, 3> view(maps.data(), {kKeypoints, size, size});
  auto rendered = heatpose::render_heatmaps(codec, keypoints, view);
  if (!rendered) {
    std::fprintf(stderr, "render failed: %s\n", rendered.error().message.c_str());
    return 1;
  }
  std::mt19937 rng(3);
  std::normal_distribution<float> gauss(0.f, static_cast<float>(noise));
  for (float& v : maps) v = std::max(0.f, v + gauss(rng));  // a sigmoid head never goes below 0

  std::vector<std::vector<heatpose::DecodedKeypoint<double>>> decoded;
  for (int r = 0; r < 4; ++r) {
    heatpose::DecodeOptions<double> options;
    options.refinement = static_cast<Refinement>(r);
    auto result = heatpose::decode_heatmaps(codec, heatpose::TensorView<const float, 3>(view), options);
    if (!result) {
      std::fprintf(stderr, "decode failed: %s\n", result.error().message.c_str());
      return 1;
    }
    decoded.push_back(*result);
  }

  std::printf("noise sigma %.3f; errors in crop px (stride %.0f)\n", noise, codec.scale().x());
  std::printf("%-3s %-18s", "k", "truth (crop px)");
  for (const char* name : kNames) std::printf(" %13s", name);
  std::printf("   Dark sqrt(diag cov)\n");
  double mean[4] = {0, 0, 0, 0};
  for (int k = 0; k < kKeypoints; ++k) {
    std::printf("%-3d %7.2f, %7.2f  ", k, keypoints(0, k), keypoints(1, k));
    for (int r = 0; r < 4; ++r) {
      const auto& kp = decoded[static_cast<std::size_t>(r)][static_cast<std::size_t>(k)];
      if (!kp.valid) {
        std::printf(" %13s", heatpose::to_string(kp.reason));
        continue;
      }
      const double e = (kp.xy - keypoints.col(k)).norm();
      mean[r] += e / kKeypoints;
      std::printf(" %13.3f", e);
    }
    const auto& dark = decoded[2][static_cast<std::size_t>(k)];
    std::printf("   %.2f, %.2f\n", std::sqrt(dark.covariance(0, 0)), std::sqrt(dark.covariance(1, 1)));
  }
  std::printf("%-22s", "mean");
  for (const double m : mean) std::printf(" %13.3f", m);
  std::printf("\n");

  // The grid: one tile per keypoint, a window of the map around the truth, upscaled.
  const int tile = (2 * kCrop + 1) * kZoom;
  heatpose_examples::Canvas grid(3 * (tile + 8) + 8, 2 * (tile + 8) + 8, heatpose_examples::kWhite);
  for (int k = 0; k < kKeypoints; ++k) {
    const Eigen::Vector2d truth_hm = codec.crop_to_heatmap(keypoints.col(k));
    const int x0 = std::clamp(static_cast<int>(std::lround(truth_hm.x())) - kCrop, 0, size - (2 * kCrop + 1));
    const int y0 = std::clamp(static_cast<int>(std::lround(truth_hm.y())) - kCrop, 0, size - (2 * kCrop + 1));
    heatpose_examples::Canvas cell(2 * kCrop + 1, 2 * kCrop + 1);
    for (int y = 0; y < cell.height(); ++y)
      for (int x = 0; x < cell.width(); ++x) cell.at(x, y) = heatpose_examples::colormap(view(k, y0 + y, x0 + x));
    heatpose_examples::Canvas big = cell.upscaled(kZoom);
    // Heatmap px -> tile px: pixel centre i sits at (i - x0 + 0.5) * zoom.
    auto to_tile = [&](const Eigen::Vector2d& p) {
      return Eigen::Vector2d((p.x() - x0 + 0.5) * kZoom, (p.y() - y0 + 0.5) * kZoom);
    };
    const Eigen::Vector2d t = to_tile(truth_hm);
    big.circle(t.x(), t.y(), 9, heatpose_examples::kWhite);
    for (int r = 0; r < 4; ++r) {
      const auto& kp = decoded[static_cast<std::size_t>(r)][static_cast<std::size_t>(k)];
      if (!kp.valid) continue;
      const Eigen::Vector2d d = to_tile(kp.xy_hm);
      big.cross(d.x(), d.y(), 6, kColours[r]);
    }
    char label[96];  // room for five ints of any value (GCC checks the worst case)
    std::snprintf(label, sizeof label, "keypoint %d, map px (%d..%d, %d..%d)", k, x0, x0 + 2 * kCrop, y0,
                  y0 + 2 * kCrop);
    big.text(4, 4, label, heatpose_examples::kWhite, 1);
    grid.paste(big, 8 + (k % 3) * (tile + 8), 8 + (k / 3) * (tile + 8));
  }
  char title[96];
  std::snprintf(title, sizeof title, "Decoding noisy heatmaps (noise sigma %.3f), 15x15 map px", noise);
  std::vector<heatpose_examples::LegendEntry> legend = {
      {heatpose_examples::Marker::Circle, heatpose_examples::kWhite, "truth"}};
  for (int r = 0; r < 4; ++r) legend.push_back({heatpose_examples::Marker::Cross, kColours[r], kNames[r]});
  const heatpose_examples::Canvas canvas = heatpose_examples::captioned(grid, title, legend);
  if (!canvas.write_png(output)) {
    std::fprintf(stderr, "decode_heatmaps: cannot write %s\n", output.c_str());
    return 1;
  }
  std::printf("wrote %s (white ring: truth; crosses: red Argmax, blue QuarterOffset, green Dark, yellow SoftArgmax)\n",
              output.c_str());
  return 0;
}
