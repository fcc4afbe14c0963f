// Helpers for the heatmap tests, benchmark and example: independently generated Gaussian
// maps (full, untruncated, written with the 2-D formula, not through render_heatmaps),
// optional additive noise and fp16/bf16 copies. Not part of the library.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "heatpose/core/half.hpp"

namespace heatpose_test {

/// K maps of H x W, contiguous [K, H, W]: map k = amplitude exp(-|p - c_k|^2 / (2 sigma^2))
/// with c_k = centres_hm column k (heatmap px), plus N(0, noise^2) per pixel, clipped at 0
/// (as a sigmoid head would be) when clip_negative.
template <typename Rng>
std::vector<float> gaussian_maps(const Eigen::Matrix2Xd& centres_hm, int height, int width, double sigma, double noise,
                                 Rng& rng, bool clip_negative = true, double amplitude = 1.0) {
  const Eigen::Index k_count = centres_hm.cols();
  std::vector<float> maps(static_cast<std::size_t>(k_count * height * width));
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (Eigen::Index k = 0; k < k_count; ++k)
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const double dx = x - centres_hm(0, k), dy = y - centres_hm(1, k);
        double v = amplitude * std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
        if (noise > 0) v += noise * gauss(rng);
        if (clip_negative && v < 0) v = 0;
        maps[static_cast<std::size_t>((k * height + y) * width + x)] = static_cast<float>(v);
      }
  return maps;
}

/// An anisotropic Gaussian with covariance `cov` (heatmap px^2) centred at `c`.
inline std::vector<float> anisotropic_map(const Eigen::Vector2d& c, const Eigen::Matrix2d& cov, int height, int width) {
  const Eigen::Matrix2d info = cov.inverse();
  std::vector<float> map(static_cast<std::size_t>(height * width));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Eigen::Vector2d d(x - c.x(), y - c.y());
      map[static_cast<std::size_t>(y * width + x)] = static_cast<float>(std::exp(-0.5 * d.dot(info * d)));
    }
  return map;
}

inline std::vector<std::uint16_t> to_float16_bits(const std::vector<float>& v) {
  std::vector<std::uint16_t> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = heatpose::to_float16(v[i]).bits;
  return out;
}
inline std::vector<std::uint16_t> to_bfloat16_bits(const std::vector<float>& v) {
  std::vector<std::uint16_t> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = heatpose::to_bfloat16(v[i]).bits;
  return out;
}

/// Random keypoints in heatmap px, uniform in [lo, hi]^2.
template <typename Rng>
Eigen::Matrix2Xd random_heatmap_points(Rng& rng, Eigen::Index n, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::Matrix2Xd p(2, n);
  for (Eigen::Index i = 0; i < n; ++i) p.col(i) << u(rng), u(rng);
  return p;
}

}  // namespace heatpose_test
