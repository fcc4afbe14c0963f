// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file synth/network_sim.hpp
/// What a keypoint-heatmap network outputs, simulated: one map per keypoint with a Gaussian
/// blob near the projected keypoint, with the failure modes real networks show: position
/// noise, blur (a blob wider than the training sigma), lower confidence, outliers (the
/// strongest peak somewhere else), spurious secondary peaks, missing keypoints (flat maps)
/// and self-occluded keypoints (weak peaks), plus background noise. Also the other inputs of
/// the pipeline: a jittered detection box and a noisy depth map.
///
/// The blob is drawn independently of heatmap/render.hpp (direct evaluation of
/// A exp(-d^2 / (2 s^2)) at every pixel centre), so tests of the decoder do not test the
/// renderer against itself.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/crop.hpp"
#include "heatpose/core/tensor_view.hpp"

namespace heatpose {
namespace synth {

template <typename Scalar>
struct NetworkSimOptions {
  Scalar position_noise_px = Scalar(1);  ///< std of the peak position, crop px (per axis)
  Scalar sigma_scale = Scalar(1);        ///< predicted blob sigma = training sigma * this
  Scalar amplitude_min = Scalar(0.6);    ///< peak value ~ U(min, max) for a good keypoint
  Scalar amplitude_max = Scalar(1.0);
  Scalar outlier_rate = Scalar(0);          ///< P(strongest peak at a random wrong place)
  Scalar spurious_peak_rate = Scalar(0);    ///< P(an extra, weaker peak elsewhere)
  Scalar missing_rate = Scalar(0);          ///< P(no peak at all: a flat, noisy map)
  Scalar occluded_amplitude = Scalar(0.3);  ///< amplitude factor for self-occluded keypoints
  Scalar background_noise = Scalar(0.01);   ///< std of additive noise (the map is clamped >= 0)
};

/// What was drawn for one keypoint (ground truth for tests and reports).
template <typename Scalar>
struct SimulatedKeypoint {
  Eigen::Matrix<Scalar, 2, 1> true_heatmap;  ///< the exact projection, heatmap px
  Eigen::Matrix<Scalar, 2, 1> peak_heatmap;  ///< where the strongest blob was drawn, heatmap px
  Scalar amplitude = 0;
  bool outlier = false;
  bool missing = false;
  bool occluded = false;
};

/// Fills `out` [K, H, W] (any strides). `keypoints_heatmap` (2xK) are the true keypoint
/// positions in heatmap px (map crop px there with the codec you decode with);
/// `occluded[k]` marks self-occluded keypoints (may be empty). `sigma` is the training sigma
/// in heatmap px. Deterministic for a given engine state.
template <typename Scalar, typename Derived, typename Rng>
std::vector<SimulatedKeypoint<Scalar>> simulate_heatmaps(const Eigen::MatrixBase<Derived>& keypoints_heatmap,
                                                         const std::vector<bool>& occluded, Scalar sigma,
                                                         Scalar crop_per_heatmap_px,
                                                         const NetworkSimOptions<Scalar>& options, Rng& rng,
                                                         const TensorView<float, 3>& out) {
  HEATPOSE_ASSERT(keypoints_heatmap.rows() == 2, "simulate_heatmaps: keypoints must be 2xK");
  HEATPOSE_ASSERT(out.extent(0) == keypoints_heatmap.cols(), "simulate_heatmaps: K mismatch");
  HEATPOSE_ASSERT(occluded.empty() || occluded.size() == static_cast<std::size_t>(keypoints_heatmap.cols()),
                  "simulate_heatmaps: occluded must be empty or have K entries");
  HEATPOSE_ASSERT(sigma > 0 && crop_per_heatmap_px > 0, "simulate_heatmaps: sigma and scale must be positive");
  const TensorIndex height = out.extent(1), width = out.extent(2);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Scalar blob_sigma = sigma * options.sigma_scale;
  const Scalar inv_two_s2 = Scalar(1) / (Scalar(2) * blob_sigma * blob_sigma);
  const Scalar noise_hm = options.position_noise_px / crop_per_heatmap_px;
  // Every draw is its own statement: the order of a call's arguments is unspecified (GCC
  // evaluates them right to left, Clang left to right), so draws inside one call give another
  // scene per compiler. The order below (y before x) is the one GCC gave before.
  auto random_location = [&]() {
    const double y = unit(rng) * static_cast<double>(height - 1);
    const double x = unit(rng) * static_cast<double>(width - 1);
    return Eigen::Matrix<Scalar, 2, 1>(static_cast<Scalar>(x), static_cast<Scalar>(y));
  };
  auto add_blob = [&](TensorView<float, 2> map, const Eigen::Matrix<Scalar, 2, 1>& c, Scalar amplitude) {
    for (TensorIndex v = 0; v < height; ++v)
      for (TensorIndex u = 0; u < width; ++u) {
        const Scalar dx = static_cast<Scalar>(u) - c.x(), dy = static_cast<Scalar>(v) - c.y();
        const float value = static_cast<float>(amplitude * std::exp(-(dx * dx + dy * dy) * inv_two_s2));
        map(v, u) = std::max(map(v, u), value);
      }
  };

  std::vector<SimulatedKeypoint<Scalar>> drawn(static_cast<std::size_t>(keypoints_heatmap.cols()));
  for (TensorIndex k = 0; k < out.extent(0); ++k) {
    TensorView<float, 2> map = out[k];
    for (TensorIndex v = 0; v < height; ++v)
      for (TensorIndex u = 0; u < width; ++u) map(v, u) = 0.f;
    SimulatedKeypoint<Scalar>& s = drawn[static_cast<std::size_t>(k)];
    s.true_heatmap = keypoints_heatmap.col(k).template cast<Scalar>();
    s.occluded = !occluded.empty() && occluded[static_cast<std::size_t>(k)];
    s.amplitude = static_cast<Scalar>(options.amplitude_min +
                                      (options.amplitude_max - options.amplitude_min) * static_cast<Scalar>(unit(rng)));
    if (s.occluded) s.amplitude *= options.occluded_amplitude;
    s.missing = unit(rng) < static_cast<double>(options.missing_rate);
    s.outlier = !s.missing && unit(rng) < static_cast<double>(options.outlier_rate);
    const bool spurious = !s.missing && unit(rng) < static_cast<double>(options.spurious_peak_rate);
    const double noise_y = gauss(rng);  // y before x: see random_location
    const double noise_x = gauss(rng);
    s.peak_heatmap = s.true_heatmap + Eigen::Matrix<Scalar, 2, 1>(static_cast<Scalar>(noise_x) * noise_hm,
                                                                  static_cast<Scalar>(noise_y) * noise_hm);
    if (s.outlier) {
      // The network is confidently wrong: the strongest blob elsewhere, a weak one in place.
      const Eigen::Matrix<Scalar, 2, 1> right_place = s.peak_heatmap;
      s.peak_heatmap = random_location();
      add_blob(map, right_place, s.amplitude * Scalar(0.35));
    }
    if (!s.missing) add_blob(map, s.peak_heatmap, s.amplitude);
    if (spurious) add_blob(map, random_location(), s.amplitude * Scalar(0.5));
    if (options.background_noise > 0)
      for (TensorIndex v = 0; v < height; ++v)
        for (TensorIndex u = 0; u < width; ++u)
          map(v, u) =
              std::max(0.f, map(v, u) + static_cast<float>(gauss(rng) * static_cast<double>(options.background_noise)));
  }
  return drawn;
}

/// A detection box as a detector would report it: the true box with its centre moved by up
/// to `fraction` of its size and its size scaled by 1 +- `fraction` (uniform).
template <typename Scalar, typename Rng>
Box<Scalar> jitter_box(const Box<Scalar>& box, Scalar fraction, Rng& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Scalar f = fraction;
  const Scalar w = box.w * (Scalar(1) + f * static_cast<Scalar>(u(rng)));
  const Scalar h = box.h * (Scalar(1) + f * static_cast<Scalar>(u(rng)));
  const Scalar cx = box.center_x() + f * box.w * static_cast<Scalar>(u(rng));
  const Scalar cy = box.center_y() + f * box.h * static_cast<Scalar>(u(rng));
  return Box<Scalar>{cx - w / 2, cy - h / 2, w, h};
}

/// Depth-sensor noise on a depth image (0 = no measurement): Gaussian noise whose std grows
/// with depth^2 (structured-light / ToF behaviour, sigma = sigma_at_1000 * (z / 1000)^2 in
/// model units at z = 1000 units) and random dropouts.
template <typename Rng>
void add_depth_noise(std::vector<float>& depth, double sigma_at_1000, double dropout_rate, Rng& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (float& z : depth) {
    if (z <= 0) continue;
    if (unit(rng) < dropout_rate) {
      z = 0;
      continue;
    }
    const double r = static_cast<double>(z) / 1000.0;
    z = static_cast<float>(std::max(0.0, static_cast<double>(z) + gauss(rng) * sigma_at_1000 * r * r));
  }
}

}  // namespace synth
}  // namespace heatpose
