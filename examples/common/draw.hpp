// Example-only drawing of pipeline results: rendered images, keypoints, a pose as a 3D
// box, heatmap grids. Not part of the library.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <heatpose/core/camera.hpp>
#include <heatpose/core/pose.hpp>
#include <heatpose/core/tensor_view.hpp>

#include "common/image.hpp"

namespace heatpose_examples {

/// A grey image (row-major bytes) as a canvas.
inline Canvas grey_canvas(const std::vector<std::uint8_t>& grey, int width, int height) {
  Canvas c(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::uint8_t g = grey[static_cast<std::size_t>(y * width + x)];
      c.at(x, y) = Rgb{g, g, g};
    }
  return c;
}

/// A window of an image, its top-left pixel at (x0, y0), shown upscaled by `zoom`: image px
/// p lands at (p - x0 + 0.5) zoom - 0.5, so pixel centres stay pixel centres.
struct ZoomWindow {
  int x0 = 0, y0 = 0, zoom = 1;
  double x(double image_x) const { return (image_x - x0 + 0.5) * zoom - 0.5; }
  double y(double image_y) const { return (image_y - y0 + 0.5) * zoom - 0.5; }
  /// The camera whose projections land in the zoomed window.
  heatpose::PinholeCameraD camera(const heatpose::PinholeCameraD& c) const {
    return heatpose::PinholeCameraD{c.fx * zoom, c.fy * zoom, x(c.cx), y(c.cy)};
  }
};

/// The 12 edges of the axis-aligned box [lo, hi] (object frame) drawn at `cam_T_obj`,
/// dashed when dash > 0 (Canvas::line).
inline void draw_box(Canvas& canvas, const heatpose::PinholeCameraD& camera, const heatpose::PoseD& cam_T_obj,
                     const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Rgb colour, double thickness = 2.0,
                     double dash = 0.0) {
  Eigen::Matrix3Xd corners(3, 8);
  for (int i = 0; i < 8; ++i)
    corners.col(i) = Eigen::Vector3d(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  const Eigen::Matrix3Xd p_cam = cam_T_obj.apply(corners);
  if ((p_cam.row(2).array() <= 0).any()) return;
  const Eigen::Matrix2Xd uv = camera.project(p_cam);
  const int edges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                            {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (const auto& e : edges) canvas.line(uv(0, e[0]), uv(1, e[0]), uv(0, e[1]), uv(1, e[1]), colour, thickness, dash);
}

/// How a legend entry's sample is drawn: the same marker the picture uses.
enum class Marker { Circle, Disc, Ring, Cross, Line, DashedLine };

struct LegendEntry {
  Marker marker;
  Rgb colour;
  std::string label;
};

/// Draws one legend sample centred at (x, y).
inline void draw_marker(Canvas& c, Marker m, double x, double y, Rgb colour) {
  switch (m) {
    case Marker::Circle: c.circle(x, y, 5, colour); break;
    case Marker::Disc: c.circle(x, y, 5, colour, true); break;
    case Marker::Ring: c.circle(x, y, 6, colour), c.circle(x, y, 5, colour); break;
    case Marker::Cross: c.cross(x, y, 4, colour, 2); break;
    case Marker::Line: c.line(x - 10, y, x + 10, y, colour, 3); break;
    case Marker::DashedLine: c.line(x - 10, y, x + 10, y, colour, 3, 4); break;
  }
}

/// `picture` below a white band holding a title and, wrapped to the width, a legend in
/// words: what a reader needs without the README.
inline Canvas captioned(const Canvas& picture, const std::string& title, const std::vector<LegendEntry>& legend,
                        const std::string& note = "") {
  const int margin = 8, line_h = 20, scale = 2;
  // Lay the legend out first to know the band's height.
  std::vector<std::pair<int, int>> at;  // top-left of each entry
  int x = margin, y = margin + 24;
  for (const LegendEntry& e : legend) {
    const int w = 28 + Canvas::text_width(e.label, scale) + 18;
    if (x > margin && x + w > picture.width() - margin) x = margin, y += line_h;
    at.emplace_back(x, y);
    x += w;
  }
  const int legend_bottom = legend.empty() ? margin + 24 : y + line_h;
  const int band = legend_bottom + (note.empty() ? 0 : line_h) + 4;
  Canvas out(picture.width(), picture.height() + band, kWhite);
  out.text(margin, margin, title, kBlack, scale);
  for (std::size_t i = 0; i < legend.size(); ++i) {
    // Dark swatch ground so light markers (yellow, white) stay visible.
    out.fill_rect(at[i].first, at[i].second - 2, 24, 16, Rgb{60, 60, 60});
    draw_marker(out, legend[i].marker, at[i].first + 12, at[i].second + 6, legend[i].colour);
    out.text(at[i].first + 28, at[i].second, legend[i].label, kBlack, scale);
  }
  if (!note.empty()) out.text(margin, legend_bottom, note, Rgb{90, 90, 90}, scale);
  out.paste(picture, 0, band);
  return out;
}

/// K heatmaps [K, H, W] tiled in a grid (`columns` wide), each upscaled by `zoom`, with
/// optional markers in heatmap px (true: green circle, decoded: red cross; NaN = none).
inline Canvas heatmap_grid(const heatpose::TensorView<const float, 3>& maps, int columns, int zoom,
                           const Eigen::Matrix2Xd& truth_hm = Eigen::Matrix2Xd(),
                           const Eigen::Matrix2Xd& decoded_hm = Eigen::Matrix2Xd()) {
  const int k_count = static_cast<int>(maps.extent(0)), h = static_cast<int>(maps.extent(1)),
            w = static_cast<int>(maps.extent(2));
  const int rows = (k_count + columns - 1) / columns, pad = 4;
  Canvas grid(columns * (w * zoom + pad) + pad, rows * (h * zoom + pad) + pad, kWhite);
  for (int k = 0; k < k_count; ++k) {
    float peak = 1e-6f;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) peak = std::max(peak, maps(k, y, x));
    Canvas tile(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) tile.at(x, y) = colormap(static_cast<double>(maps(k, y, x) / peak));
    Canvas big = tile.upscaled(zoom);
    auto to_big = [&](double v) { return (v + 0.5) * zoom - 0.5; };  // pixel-centre convention
    if (truth_hm.cols() > k && std::isfinite(truth_hm(0, k)))
      big.circle(to_big(truth_hm(0, k)), to_big(truth_hm(1, k)), zoom * 1.5, kGreen);
    if (decoded_hm.cols() > k && std::isfinite(decoded_hm(0, k)))
      big.cross(to_big(decoded_hm(0, k)), to_big(decoded_hm(1, k)), zoom * 1.2, kRed);
    big.text(3, 3, std::to_string(k), kWhite, 1);  // the keypoint's index
    grid.paste(big, pad + (k % columns) * (w * zoom + pad), pad + (k / columns) * (h * zoom + pad));
  }
  return grid;
}

}  // namespace heatpose_examples
