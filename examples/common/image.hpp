// Example-only helpers: an RGB canvas with a few drawing primitives, text and PNG output
// (stb's easy_font and image_write, Debian's libstb-dev), and a colormap for heatmaps. Not
// part of the library.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <stb_easy_font.h>
// The implementation in this program, with internal linkage (one example = one TU).
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>

namespace heatpose_examples {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};
inline constexpr Rgb kRed{230, 40, 40};
inline constexpr Rgb kGreen{40, 200, 60};
inline constexpr Rgb kBlue{40, 90, 230};
inline constexpr Rgb kYellow{250, 210, 30};
inline constexpr Rgb kGrey{150, 150, 150};

class Canvas {
 public:
  Canvas(int width, int height, Rgb background = kWhite)
      : width_(width), height_(height), pixels_(static_cast<std::size_t>(width * height), background) {}

  int width() const { return width_; }
  int height() const { return height_; }
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  Rgb& at(int x, int y) { return pixels_[static_cast<std::size_t>(y * width_ + x)]; }
  Rgb at(int x, int y) const { return pixels_[static_cast<std::size_t>(y * width_ + x)]; }

  void set(int x, int y, Rgb c) {
    if (inside(x, y)) at(x, y) = c;
  }
  /// Alpha-blends `c` over the pixel (alpha in [0, 1]).
  void blend(int x, int y, Rgb c, double alpha) {
    if (!inside(x, y)) return;
    Rgb& p = at(x, y);
    const double a = std::clamp(alpha, 0.0, 1.0);
    p.r = static_cast<std::uint8_t>(std::lround(p.r * (1 - a) + c.r * a));
    p.g = static_cast<std::uint8_t>(std::lround(p.g * (1 - a) + c.g * a));
    p.b = static_cast<std::uint8_t>(std::lround(p.b * (1 - a) + c.b * a));
  }
  void fill_rect(int x0, int y0, int w, int h, Rgb c) {
    for (int y = std::max(0, y0); y < std::min(height_, y0 + h); ++y)
      for (int x = std::max(0, x0); x < std::min(width_, x0 + w); ++x) at(x, y) = c;
  }
  /// A line between pixel-centre coordinates, `thickness` pixels wide; dashed (dashes and
  /// gaps `dash` px long) when dash > 0.
  void line(double x0, double y0, double x1, double y1, Rgb c, double thickness = 1.0, double dash = 0.0) {
    const double len = std::hypot(x1 - x0, y1 - y0);
    const int steps = std::max(1, static_cast<int>(std::ceil(len * 2)));
    const int r = std::max(0, static_cast<int>(std::floor((thickness - 1) / 2)));
    for (int i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps;
      if (dash > 0 && std::fmod(t * len, 2 * dash) >= dash) continue;
      const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0)));
      const int y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) set(x + dx, y + dy, c);
    }
  }
  void circle(double cx, double cy, double radius, Rgb c, bool filled = false) {
    const int x_lo = static_cast<int>(std::floor(cx - radius - 1)), x_hi = static_cast<int>(std::ceil(cx + radius + 1));
    const int y_lo = static_cast<int>(std::floor(cy - radius - 1)), y_hi = static_cast<int>(std::ceil(cy + radius + 1));
    for (int y = y_lo; y <= y_hi; ++y)
      for (int x = x_lo; x <= x_hi; ++x) {
        const double d = std::hypot(x - cx, y - cy);
        if (filled ? d <= radius : std::abs(d - radius) <= 0.6) set(x, y, c);
      }
  }
  void cross(double cx, double cy, double half, Rgb c, double thickness = 1.0) {
    line(cx - half, cy - half, cx + half, cy + half, c, thickness);
    line(cx - half, cy + half, cx + half, cy - half, c, thickness);
  }
  /// Text with its top-left corner at (x, y), glyphs `scale` px per font unit (about 7
  /// units tall); returns the width drawn. ASCII only.
  int text(int x, int y, const std::string& s, Rgb c, int scale = 1) {
    std::vector<char> chars(s.begin(), s.end());
    chars.push_back('\0');
    std::vector<char> quads(270 * chars.size() + 64);
    const int n = stb_easy_font_print(0, 0, chars.data(), nullptr, quads.data(), static_cast<int>(quads.size()));
    for (int q = 0; q < n; ++q) {
      float lo[2] = {1e9f, 1e9f}, hi[2] = {-1e9f, -1e9f};
      for (int v = 0; v < 4; ++v) {
        float xy[2];
        std::memcpy(xy, quads.data() + (4 * q + v) * 16, sizeof xy);  // vertex: x, y, z, rgba
        for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], xy[d]), hi[d] = std::max(hi[d], xy[d]);
      }
      const int qx = static_cast<int>(std::lround(lo[0])), qy = static_cast<int>(std::lround(lo[1]));
      fill_rect(x + qx * scale, y + qy * scale, static_cast<int>(std::lround(hi[0] - lo[0])) * scale,
                static_cast<int>(std::lround(hi[1] - lo[1])) * scale, c);
    }
    return text_width(s, scale);
  }
  static int text_width(const std::string& s, int scale = 1) {
    std::vector<char> chars(s.begin(), s.end());
    chars.push_back('\0');
    return stb_easy_font_width(chars.data()) * scale;
  }
  /// Copies `other` with its top-left corner at (x0, y0).
  void paste(const Canvas& other, int x0, int y0) {
    for (int y = 0; y < other.height(); ++y)
      for (int x = 0; x < other.width(); ++x) set(x0 + x, y0 + y, other.at(x, y));
  }
  /// The w x h window with its top-left corner at (x0, y0), clamped to the canvas.
  Canvas cropped(int x0, int y0, int w, int h) const {
    x0 = std::clamp(x0, 0, width_ - 1), y0 = std::clamp(y0, 0, height_ - 1);
    w = std::clamp(w, 1, width_ - x0), h = std::clamp(h, 1, height_ - y0);
    Canvas out(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) out.at(x, y) = at(x0 + x, y0 + y);
    return out;
  }
  /// Nearest-neighbour upscaling by an integer factor.
  Canvas upscaled(int factor) const {
    Canvas out(width_ * factor, height_ * factor);
    for (int y = 0; y < out.height(); ++y)
      for (int x = 0; x < out.width(); ++x) out.at(x, y) = at(x / factor, y / factor);
    return out;
  }

  bool write_png(const std::string& path) const;

 private:
  int width_;
  int height_;
  std::vector<Rgb> pixels_;
};

/// A perceptual dark-blue -> teal -> yellow colormap (viridis-like), t in [0, 1].
inline Rgb colormap(double t) {
  static constexpr std::array<std::array<double, 3>, 5> stops = {
      {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};
  if (!(t >= 0)) t = 0;  // also NaN
  if (t > 1) t = 1;
  const double s = t * 4;
  const int i = std::min(3, static_cast<int>(s));
  const double f = s - i;
  Rgb c;
  c.r = static_cast<std::uint8_t>(
      std::lround(stops[static_cast<std::size_t>(i)][0] * (1 - f) + stops[static_cast<std::size_t>(i + 1)][0] * f));
  c.g = static_cast<std::uint8_t>(
      std::lround(stops[static_cast<std::size_t>(i)][1] * (1 - f) + stops[static_cast<std::size_t>(i + 1)][1] * f));
  c.b = static_cast<std::uint8_t>(
      std::lround(stops[static_cast<std::size_t>(i)][2] * (1 - f) + stops[static_cast<std::size_t>(i + 1)][2] * f));
  return c;
}

inline bool Canvas::write_png(const std::string& path) const {
  static_assert(sizeof(Rgb) == 3, "pixels must be packed RGB bytes");
  return stbi_write_png(path.c_str(), width_, height_, 3, pixels_.data(), width_ * 3) != 0;
}

}  // namespace heatpose_examples
