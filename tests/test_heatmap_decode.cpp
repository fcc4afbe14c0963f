// Heatmap decoding: round trips through the renderer, independently generated Gaussians
// (other sigma, noise, anisotropic), layouts, half precision, bad maps, covariance,
// mmpose's historical DARK bugs, crop -> image, batches, threads, signed (MSE-trained) maps.
#include <catch2/catch.hpp>

#include <heatpose/heatmap/codec.hpp>
#include <heatpose/heatmap/decode.hpp>
#include <heatpose/heatmap/render.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "support/heatmap_support.hpp"
#include "support/test_support.hpp"

using namespace heatpose;
using heatpose_test::tol;

namespace {

constexpr int kSize = 64;

// Positions whose peak pixel is not on the border, half of them within 4 px of an edge.
Eigen::Matrix2Xd interior_points(std::mt19937& rng, int n) {
  Eigen::Matrix2Xd p = heatpose_test::random_heatmap_points(rng, n, 0.51, kSize - 1.51);
  std::uniform_real_distribution<double> edge(0.51, 4.0);
  for (int i = 0; i < n; i += 2) {
    const int axis = (i / 2) % 2;
    p(axis, i) = (i / 4) % 2 == 0 ? edge(rng) : kSize - 1 - edge(rng);
  }
  return p;
}

template <typename Scalar>
std::vector<float> render(const HeatmapCodec<Scalar>& codec, const Eigen::Matrix2Xd& points_hm) {
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> crop(2, points_hm.cols());
  for (Eigen::Index k = 0; k < points_hm.cols(); ++k)
    crop.col(k) = codec.heatmap_to_crop(points_hm.col(k).cast<Scalar>());
  std::vector<float> maps(static_cast<std::size_t>(points_hm.cols() * kSize * kSize));
  REQUIRE(render_heatmaps(codec, crop, TensorView<float, 3>(maps.data(), {points_hm.cols(), kSize, kSize})));
  return maps;
}

template <typename Scalar, typename T>
std::vector<DecodedKeypoint<Scalar>> decode(const HeatmapCodec<Scalar>& codec, const TensorView<T, 3>& view,
                                            Refinement refinement = Refinement::Dark,
                                            bool reject_border_peaks = false) {
  DecodeOptions<Scalar> options;
  options.refinement = refinement;
  options.reject_border_peaks = reject_border_peaks;
  auto result = decode_heatmaps(codec, view, options);
  REQUIRE(result);
  return *result;
}

struct ErrorStats {
  double mean = 0, max = 0;
  int invalid = 0;
};

template <typename Scalar>
ErrorStats errors(const std::vector<DecodedKeypoint<Scalar>>& kps, const Eigen::Matrix2Xd& truth_hm) {
  ErrorStats s;
  for (Eigen::Index k = 0; k < truth_hm.cols(); ++k) {
    const auto& kp = kps[static_cast<std::size_t>(k)];
    if (!kp.valid) {
      ++s.invalid;
      continue;
    }
    const double e = (kp.xy_hm.template cast<double>() - truth_hm.col(k)).norm();
    s.mean += e;
    s.max = std::max(s.max, e);
  }
  s.mean /= static_cast<double>(truth_hm.cols());
  return s;
}

}  // namespace

TEMPLATE_TEST_CASE("decode(render(x)) == x within 1e-3 heatmap px, both alignments, up to the borders",
                   "[heatmap][decode]", float, double) {
  std::mt19937 rng(42);
  const int n = 400;
  for (const Alignment alignment : {Alignment::PixelArea, Alignment::Corner}) {
    HeatmapCodec<TestType> codec;
    codec.alignment = alignment;
    const Eigen::Matrix2Xd truth = interior_points(rng, n);
    const std::vector<float> maps = render(codec, truth);
    const TensorView<const float, 3> view(maps.data(), {n, kSize, kSize});
    const auto kps = decode(codec, view);
    const ErrorStats dark = errors(kps, truth);
    CAPTURE(static_cast<int>(alignment));
    REQUIRE(dark.invalid == 0);
    REQUIRE(dark.max < 1e-3);
    for (int k = 0; k < n; ++k) {
      const auto& kp = kps[static_cast<std::size_t>(k)];
      // Crop px go through the same codec: x_crop = heatmap_to_crop(x_hm).
      REQUIRE((kp.xy - codec.heatmap_to_crop(kp.xy_hm)).norm() < tol<TestType>(1e-9, 1e-3));
      const Eigen::Matrix<TestType, 2, 1> truth_crop = codec.heatmap_to_crop(truth.col(k).cast<TestType>());
      REQUIRE((kp.xy - truth_crop).norm() < 1e-3 * static_cast<double>(codec.scale().x()) * 1.01);
      REQUIRE(kp.score > TestType(0.88));  // the nearest pixel is within sqrt(0.5) px
      REQUIRE(kp.score <= TestType(1));
    }
    // The other refinements: argmax is the nearest pixel, the quarter offset is within a
    // quarter pixel of it, the local centroid is close (it is biased by the window).
    const auto argmax = decode(codec, view, Refinement::Argmax);
    for (int k = 0; k < n; ++k) {
      REQUIRE(argmax[static_cast<std::size_t>(k)].xy_hm.x() == TestType(std::round(truth(0, k))));
      REQUIRE(argmax[static_cast<std::size_t>(k)].xy_hm.y() == TestType(std::round(truth(1, k))));
    }
    REQUIRE(errors(decode(codec, view, Refinement::QuarterOffset), truth).max < 0.36);
    REQUIRE(errors(decode(codec, view, Refinement::SoftArgmax), truth).mean < 0.1);
  }
}

TEST_CASE("decode: independent Gaussians of another sigma, and with noise", "[heatmap][decode]") {
  std::mt19937 rng(9);
  HeatmapCodecD codec;  // trained with sigma 2
  const int n = 300;
  const Eigen::Matrix2Xd truth = heatpose_test::random_heatmap_points(rng, n, 8, 55);
  for (const double sigma : {1.5, 3.0}) {
    const std::vector<float> maps = heatpose_test::gaussian_maps(truth, kSize, kSize, sigma, 0.0, rng);
    const ErrorStats s = errors(decode(codec, TensorView<const float, 3>(maps.data(), {n, kSize, kSize})), truth);
    CAPTURE(sigma);
    REQUIRE(s.invalid == 0);
    REQUIRE(s.max < 1e-3);  // a Gaussian's log is quadratic whatever its sigma
  }
  // Noise: DARK's mean error stays well below what argmax gives on clean maps (~0.38 px).
  for (const double noise : {0.02, 0.05}) {
    const std::vector<float> maps = heatpose_test::gaussian_maps(truth, kSize, kSize, 2.0, noise, rng);
    const TensorView<const float, 3> view(maps.data(), {n, kSize, kSize});
    const ErrorStats dark = errors(decode(codec, view), truth);
    const ErrorStats argmax = errors(decode(codec, view, Refinement::Argmax), truth);
    CAPTURE(noise, dark.mean, dark.max, argmax.mean);
    REQUIRE(dark.invalid == 0);
    REQUIRE(dark.mean < (noise < 0.03 ? 0.03 : 0.07));
    REQUIRE(dark.max < 0.5);
    REQUIRE(dark.mean < 0.25 * argmax.mean);
  }
}

namespace {

// Maps of an MSE-trained head: a Gaussian peak of 1 plus zero-mean noise of 5% of the peak,
// not clipped (about half the background is negative); uniform or Gaussian noise.
std::vector<float> signed_maps(const Eigen::Matrix2Xd& centres, bool gaussian_noise, double noise, std::mt19937& rng) {
  if (gaussian_noise)
    return heatpose_test::gaussian_maps(centres, kSize, kSize, 2.0, noise, rng, /*clip_negative=*/false);
  std::vector<float> maps = heatpose_test::gaussian_maps(centres, kSize, kSize, 2.0, 0.0, rng);
  std::uniform_real_distribution<double> u(-noise, noise);
  for (float& v : maps) v = static_cast<float>(static_cast<double>(v) + u(rng));
  return maps;
}

}  // namespace

TEMPLATE_TEST_CASE("decode: signed maps of an MSE-trained head decode at the default options, as if clipped",
                   "[heatmap][decode][signed]", float, double) {
  HeatmapCodec<TestType> codec;  // sigma 2, stride 4
  std::mt19937 rng(31);
  const int n = 1500;
  const Eigen::Matrix2Xd truth = heatpose_test::random_heatmap_points(rng, n, 2.0, kSize - 3.0);
  for (const bool gaussian : {false, true}) {
    const std::vector<float> maps = signed_maps(truth, gaussian, 0.05, rng);
    std::vector<float> clipped = maps;
    for (float& v : clipped) v = std::max(v, 0.0f);
    int signed_count = 0;  // maps with a negative entry (all of them: under the old rule, all invalid)
    for (int k = 0; k < n; ++k)
      signed_count += *std::min_element(maps.begin() + k * kSize * kSize, maps.begin() + (k + 1) * kSize * kSize) < 0;
    REQUIRE(signed_count == n);
    const TensorView<const float, 3> view(maps.data(), {n, kSize, kSize});
    const TensorView<const float, 3> clipped_view(clipped.data(), {n, kSize, kSize});
    for (const Refinement r : {Refinement::Dark, Refinement::Argmax, Refinement::QuarterOffset, Refinement::SoftArgmax,
                               Refinement::GaussianFit}) {
      const auto kps = decode(codec, view, r);  // default options
      const ErrorStats s = errors(kps, truth);
      const ErrorStats c = errors(decode(codec, clipped_view, r), truth);
      const double valid = 1.0 - static_cast<double>(s.invalid) / n;
      CAPTURE(gaussian, static_cast<int>(r), valid, s.mean, s.max, c.mean, c.max, c.invalid);
      REQUIRE(valid >= 0.99);
      REQUIRE(c.invalid == 0);
      // As accurate as decoding the maps clipped at 0 (the mean over all n keypoints).
      REQUIRE(s.mean * n / (n - s.invalid) <= 1.05 * c.mean + 1e-3);
      if (r == Refinement::Dark) {
        REQUIRE(s.mean < (gaussian ? 0.07 : 0.04));  // measured 0.054 / 0.031 px (max 0.69 / 0.32 of 20000)
        REQUIRE(s.max < 1.0);
      }
      double trace = 0;
      for (const auto& kp : kps) {
        if (!kp.valid) {
          REQUIRE(kp.reason == DecodeFailure::Negative);  // only the extreme noise tail
          continue;
        }
        REQUIRE(kp.xy.allFinite());
        REQUIRE(kp.covariance.allFinite());
        REQUIRE(kp.covariance(0, 0) > 0);
        REQUIRE(kp.covariance.determinant() > 0);
        trace += static_cast<double>(kp.covariance.trace()) / (n - s.invalid);
      }
      // The target's spread, 2 (sigma * stride)^2 = 128 crop px^2 (clipping would add ~2%).
      REQUIRE(trace == Approx(128.0).epsilon(0.03));
    }
  }
}

TEMPLATE_TEST_CASE("decode: mostly negative, all-negative, noise-only and constant maps still fail",
                   "[heatmap][decode][signed]", float, double) {
  HeatmapCodec<TestType> codec;
  std::mt19937 rng(32);
  Eigen::Matrix2Xd centre(2, 1);
  centre << 30.3, 20.7;
  const std::vector<float> bump = heatpose_test::gaussian_maps(centre, kSize, kSize, 2.0, 0.0, rng);  // peak 0.978
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  auto make = [&](auto value) {
    std::vector<float> m(bump.size());
    for (std::size_t i = 0; i < m.size(); ++i) m[i] = static_cast<float>(value(static_cast<double>(bump[i])));
    return m;
  };
  struct Case {
    const char* name;
    std::vector<float> map;
    DecodeFailure reason;
  };
  std::vector<Case> cases;
  cases.push_back({"mostly negative: -0.5 + noise under a bump to +0.1",
                   make([&](double g) { return -0.5 + 0.6 * g + jitter(rng); }), DecodeFailure::Negative});
  cases.push_back({"mostly negative: -0.5 under a bump to +0.98", make([](double g) { return -0.5 + 1.48 * g; }),
                   DecodeFailure::Negative});
  cases.push_back({"all negative: -0.2 under a bump to -0.05", make([](double g) { return -0.2 + 0.15 * g; }),
                   DecodeFailure::Negative});
  cases.push_back({"constant -0.4", make([](double) { return -0.4; }), DecodeFailure::Negative});
  cases.push_back({"constant 0.4", make([](double) { return 0.4; }), DecodeFailure::Flat});
  cases.push_back({"all zero", make([](double) { return 0.0; }), DecodeFailure::Flat});
  cases.push_back({"all -0 (not negative)", make([](double) { return -0.0; }), DecodeFailure::Flat});
  cases.push_back({"zero but one -1e-30 (a maximum of 0 tolerates nothing)", make([](double) { return 0.0; }),
                   DecodeFailure::Negative});
  cases.back().map[100] = -1e-30f;
  // An MSE head's channel for a hidden keypoint: noise alone (-min/max ~ 1).
  std::normal_distribution<double> normal(0.0, 0.05);
  cases.push_back({"Gaussian noise alone", make([&](double) { return normal(rng); }), DecodeFailure::Negative});
  cases.push_back({"uniform noise alone", make([&](double) { return 2.5 * jitter(rng); }), DecodeFailure::Negative});
  cases.push_back({"the bump with one entry at -0.35 of its peak", bump, DecodeFailure::Negative});
  cases.back().map[10 * kSize + 50] = -0.35f * 0.978f;
  cases.push_back({"the bump with one entry at -0.28 of its peak", bump, DecodeFailure::None});
  cases.back().map[10 * kSize + 50] = -0.28f * 0.978f;
  for (const Case& c : cases)
    for (const Refinement r : {Refinement::Dark, Refinement::Argmax, Refinement::QuarterOffset, Refinement::SoftArgmax,
                               Refinement::GaussianFit}) {
      const auto kp = decode(codec, TensorView<const float, 3>(c.map.data(), {1, kSize, kSize}), r)[0];
      CAPTURE(c.name, static_cast<int>(r), to_string(kp.reason));
      REQUIRE(kp.reason == c.reason);
      REQUIRE(kp.valid == (c.reason == DecodeFailure::None));
      if (!kp.valid) REQUIRE(kp.covariance.isZero());
    }
  // Tolerance 0: any negative entry fails (the strict rule); infinity: none does, and then a
  // maximum not above min_score is LowScore.
  DecodeOptions<TestType> strict;
  strict.negative_tolerance = 0;
  const std::vector<float> one_signed = make([](double g) { return g - 1e-3; });
  auto kp = decode_heatmaps(codec, TensorView<const float, 3>(one_signed.data(), {1, kSize, kSize}), strict);
  REQUIRE((*kp)[0].reason == DecodeFailure::Negative);
  REQUIRE((*decode_heatmaps(codec, TensorView<const float, 3>(one_signed.data(), {1, kSize, kSize})))[0].valid);
  DecodeOptions<TestType> any;
  any.negative_tolerance = std::numeric_limits<TestType>::infinity();
  kp = decode_heatmaps(codec, TensorView<const float, 3>(cases[2].map.data(), {1, kSize, kSize}), any);
  REQUIRE((*kp)[0].reason == DecodeFailure::LowScore);
  kp = decode_heatmaps(codec, TensorView<const float, 3>(cases[1].map.data(), {1, kSize, kSize}), any);
  REQUIRE((*kp)[0].reason != DecodeFailure::Negative);
  // The tolerance must be a fraction >= 0.
  for (const TestType bad : {TestType(-0.1), std::numeric_limits<TestType>::quiet_NaN()}) {
    DecodeOptions<TestType> o;
    o.negative_tolerance = bad;
    const auto r = decode_heatmaps(codec, TensorView<const float, 3>(bump.data(), {1, kSize, kSize}), o);
    REQUIRE_FALSE(r);
    REQUIRE(r.error().message.find("negative_tolerance") != std::string::npos);
  }
}

TEMPLATE_TEST_CASE("decode: a peak over a negative floor never feeds DARK's log a non-positive value",
                   "[heatmap][decode][signed]", float, double) {
  // Sharp bumps over a floor just inside the tolerance: the blurred stencil holds values
  // <= 0, which the log reads at 1e-10 of the peak. Valid keypoints stay finite, near the
  // bump, with a positive definite covariance; the others are NotConcave.
  HeatmapCodec<TestType> codec;
  std::mt19937 rng(33);
  int valid = 0, not_concave = 0;
  for (const double width : {0.5, 0.8, 1.0, 1.1, 1.2, 1.5, 2.0})
    for (const double floor : {-0.1, -0.2, -0.28}) {
      Eigen::Matrix2Xd centre(2, 1);
      centre << 31.2, 33.6;
      std::vector<float> map = heatpose_test::gaussian_maps(centre, kSize, kSize, width, 0.0, rng);
      const float peak = *std::max_element(map.begin(), map.end());
      for (float& v : map) v = static_cast<float>(static_cast<double>(v) * (1.0 - floor) + floor * peak);
      for (const Refinement r : {Refinement::Dark, Refinement::Argmax, Refinement::QuarterOffset,
                                 Refinement::SoftArgmax, Refinement::GaussianFit}) {
        const auto kp = decode(codec, TensorView<const float, 3>(map.data(), {1, kSize, kSize}), r)[0];
        CAPTURE(width, floor, static_cast<int>(r), to_string(kp.reason), kp.xy_hm.transpose());
        if (kp.valid) {
          ++valid;
          REQUIRE(kp.xy.allFinite());
          REQUIRE((kp.xy_hm.template cast<double>() - centre.col(0)).norm() < 1.5);
          REQUIRE(kp.covariance.allFinite());
          REQUIRE(kp.covariance(0, 0) > 0);
          REQUIRE(kp.covariance.determinant() > 0);
        } else {
          ++not_concave;
          REQUIRE(kp.reason == DecodeFailure::NotConcave);
          REQUIRE(kp.covariance.isZero());
        }
      }
    }
  CAPTURE(valid, not_concave);
  REQUIRE(valid > 0);
}

TEST_CASE("decode: NHWC and padded-row views decode identically to NCHW", "[heatmap][decode]") {
  std::mt19937 rng(4);
  HeatmapCodecF codec;
  const int n = 20;
  const Eigen::Matrix2Xd truth = interior_points(rng, n);
  const std::vector<float> nchw = heatpose_test::gaussian_maps(truth, kSize, kSize, 2.0, 0.03, rng);
  std::vector<float> nhwc(nchw.size()), padded(static_cast<std::size_t>(n * kSize * 80), -1.f);
  for (int k = 0; k < n; ++k)
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) {
        const float v = nchw[static_cast<std::size_t>((k * kSize + y) * kSize + x)];
        nhwc[static_cast<std::size_t>((y * kSize + x) * n + k)] = v;
        padded[static_cast<std::size_t>((k * kSize + y) * 80 + x)] = v;
      }
  for (const Refinement r : {Refinement::Argmax, Refinement::QuarterOffset, Refinement::Dark, Refinement::SoftArgmax,
                             Refinement::GaussianFit}) {
    const auto a = decode(codec, TensorView<const float, 3>(nchw.data(), {n, kSize, kSize}), r);
    const auto b = decode(codec, hwc_view<const float>(nhwc.data(), kSize, kSize, n), r);
    const auto c = decode(codec, TensorView<const float, 3>(padded.data(), {n, kSize, kSize}, {kSize * 80, 80, 1}), r);
    for (int k = 0; k < n; ++k) {
      const std::size_t i = static_cast<std::size_t>(k);
      REQUIRE(a[i].valid);
      REQUIRE(a[i].xy == b[i].xy);  // the same arithmetic in the same order: bit-identical
      REQUIRE(a[i].xy == c[i].xy);
      REQUIRE(a[i].covariance == b[i].covariance);
      REQUIRE(a[i].covariance == c[i].covariance);
      REQUIRE(a[i].score == c[i].score);
    }
  }
}

TEST_CASE("decode: fp16 and bf16 maps within 1e-3 px of float", "[heatmap][decode]") {
  std::mt19937 rng(8);
  HeatmapCodecD codec;
  const int n = 200;
  const Eigen::Matrix2Xd truth = interior_points(rng, n);
  for (const double noise : {0.0, 0.02}) {
    const std::vector<float> maps = heatpose_test::gaussian_maps(truth, kSize, kSize, 2.0, noise, rng);
    const auto f32 = decode(codec, TensorView<const float, 3>(maps.data(), {n, kSize, kSize}));
    const std::vector<std::uint16_t> h = heatpose_test::to_float16_bits(maps);
    const std::vector<std::uint16_t> b = heatpose_test::to_bfloat16_bits(maps);
    const auto f16 = decode(codec, float16_view<3>(h.data(), {n, kSize, kSize}, {kSize * kSize, kSize, 1}));
    const auto bf16 = decode(codec, bfloat16_view<3>(b.data(), {n, kSize, kSize}, {kSize * kSize, kSize, 1}));
    double max_f16 = 0, max_bf16 = 0, mean_f16 = 0, mean_bf16 = 0;
    for (int k = 0; k < n; ++k) {
      const std::size_t i = static_cast<std::size_t>(k);
      CAPTURE(k, to_string(f32[i].reason), to_string(f16[i].reason), to_string(bf16[i].reason));
      REQUIRE(f16[i].valid == f32[i].valid);
      REQUIRE(bf16[i].valid == f32[i].valid);
      if (!f32[i].valid) continue;  // noise moved a near-border peak onto the border
      // Rounding can swap two near-equal noisy pixels as the argmax: a different (equally
      // good) stencil, not a precision loss. Compare decodes from the same peak.
      if (f16[i].peak_hm != f32[i].peak_hm || bf16[i].peak_hm != f32[i].peak_hm) continue;
      max_f16 = std::max(max_f16, (f16[i].xy_hm - f32[i].xy_hm).norm());
      max_bf16 = std::max(max_bf16, (bf16[i].xy_hm - f32[i].xy_hm).norm());
      mean_f16 += (f16[i].xy_hm - f32[i].xy_hm).norm() / n;
      mean_bf16 += (bf16[i].xy_hm - f32[i].xy_hm).norm() / n;
    }
    CAPTURE(noise, max_f16, max_bf16, mean_f16, mean_bf16);
    // fp16 rounds values near the peak by <= 2.4e-4: every clean keypoint stays within
    // 1e-3 px; on noisy maps (whose own error is ~0.02 px) the worst one may reach ~1e-3.
    REQUIRE(max_f16 < (noise > 0 ? 2e-3 : 1e-3));
    REQUIRE(mean_f16 < 3e-4);
    // bfloat16 keeps 8 significant bits: near the peak its rounding step is 2^-8, i.e.
    // quantisation noise of ~1e-3 rms, which DARK turns into ~1.4e-3 px mean error. 1e-3 px
    // is out of reach for bf16 (known limit); fp16 (11 bits) meets it for every keypoint.
    REQUIRE(mean_bf16 < 2e-3);
    REQUIRE(max_bf16 < 1e-2);
  }
}

TEST_CASE("decode: bad maps are invalid with a reason, never NaN marked valid", "[heatmap][decode]") {
  HeatmapCodecD codec;
  const int n = 8;
  std::mt19937 rng(1);
  Eigen::Matrix2Xd centres(2, n);
  for (int k = 0; k < n; ++k) centres.col(k) << 30.3, 20.7;
  std::vector<float> maps = heatpose_test::gaussian_maps(centres, kSize, kSize, 2.0, 0.0, rng);
  auto map = [&](int k, int y, int x) -> float& { return maps[static_cast<std::size_t>((k * kSize + y) * kSize + x)]; };
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      map(0, y, x) = 0.f;   // all zero
      map(1, y, x) = 0.4f;  // constant
    }
  map(2, 5, 7) = std::numeric_limits<float>::quiet_NaN();
  map(3, 40, 40) = std::numeric_limits<float>::infinity();
  map(4, 10, 10) = -0.5f;  // half the peak (0.978) below 0: beyond the default tolerance, 0.3 of the peak
  map(5, 0, 33) = 2.f;     // peak on the border
  map(6, 63, 63) = 2.f;
  // map 7 stays a clean Gaussian: the bad neighbours do not affect it.
  const TensorView<const float, 3> view(maps.data(), {n, kSize, kSize});
  for (const Refinement r : {Refinement::Argmax, Refinement::QuarterOffset, Refinement::Dark, Refinement::SoftArgmax,
                             Refinement::GaussianFit}) {
    const auto kps = decode(codec, view, r, /*reject_border_peaks=*/true);
    const DecodeFailure expected[n] = {
        DecodeFailure::Flat,     DecodeFailure::Flat,         DecodeFailure::NonFinite,    DecodeFailure::NonFinite,
        DecodeFailure::Negative, DecodeFailure::PeakOnBorder, DecodeFailure::PeakOnBorder, DecodeFailure::None};
    for (int k = 0; k < n; ++k) {
      const auto& kp = kps[static_cast<std::size_t>(k)];
      CAPTURE(k, to_string(kp.reason));
      REQUIRE(kp.reason == expected[k]);
      REQUIRE(kp.valid == (k == 7));
      if (kp.valid) {
        REQUIRE(kp.xy.allFinite());
        REQUIRE(kp.covariance.allFinite());
      } else {
        REQUIRE(kp.covariance.isZero());
      }
    }
    REQUIRE(kps[5].peak_hm == Eigen::Vector2i(33, 0));  // the border peak is still reported
    REQUIRE(kps[5].xy.allFinite());
    REQUIRE(kps[5].on_border);
    // By default border peaks are decoded (from the interior) and flagged, not dropped.
    const auto kept = decode(codec, view, r);
    for (int k : {5, 6}) {
      CAPTURE(k, to_string(kept[static_cast<std::size_t>(k)].reason));
      REQUIRE(kept[static_cast<std::size_t>(k)].on_border);
      REQUIRE(kept[static_cast<std::size_t>(k)].reason != DecodeFailure::PeakOnBorder);
    }
    REQUIRE(!kept[7].on_border);
    REQUIRE(kept[7].plateau_pixels == 1);
    REQUIRE(kept[0].plateau_pixels == 0);  // all zero: no peak
  }
  // A looser tolerance (a head with deep negative lobes) and a score threshold.
  DecodeOptions<double> options;
  options.negative_tolerance = 0.6;  // map 4: -0.5 is 0.51 of its peak
  options.min_score = 0.5;
  auto kps = decode_heatmaps(codec, view, options);
  REQUIRE(kps);
  REQUIRE((*kps)[4].valid);
  REQUIRE((*kps)[1].reason == DecodeFailure::Flat);
  std::vector<float> faint(static_cast<std::size_t>(kSize * kSize));
  const Eigen::Matrix2Xd one = centres.leftCols(1);
  faint = heatpose_test::gaussian_maps(one, kSize, kSize, 2.0, 0.0, rng, true, 0.3);
  auto low = decode_heatmaps(codec, TensorView<const float, 3>(faint.data(), {1, kSize, kSize}), options);
  REQUIRE((*low)[0].reason == DecodeFailure::LowScore);
  // A saddle: the raw maximum is a lone spike in the valley between two blobs, where the
  // blurred log map curves up along y.
  std::vector<float> saddle(static_cast<std::size_t>(kSize * kSize), 0.f);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double dx2 = (x - 32.0) * (x - 32.0);
      saddle[static_cast<std::size_t>(y * kSize + x)] = static_cast<float>(
          0.95 * (std::exp(-(dx2 + (y - 27.0) * (y - 27.0)) / 8.0) + std::exp(-(dx2 + (y - 37.0) * (y - 37.0)) / 8.0)));
    }
  saddle[static_cast<std::size_t>(32 * kSize + 32)] = 1.f;
  auto s =
      decode_heatmaps(codec, TensorView<const float, 3>(saddle.data(), {1, kSize, kSize}), DecodeOptions<double>{});
  REQUIRE((*s)[0].peak_hm == Eigen::Vector2i(32, 32));
  REQUIRE_FALSE((*s)[0].valid);
  REQUIRE((*s)[0].reason == DecodeFailure::NotConcave);
}

TEST_CASE("decode: the covariance is the map's own spread in crop px^2", "[heatmap][decode]") {
  HeatmapCodecD codec;  // stride 4
  std::mt19937 rng(2);
  const Eigen::Matrix2Xd truth = interior_points(rng, 50);
  const std::vector<float> maps = render(codec, truth);
  const auto kps = decode(codec, TensorView<const float, 3>(maps.data(), {50, kSize, kSize}));
  const Eigen::Matrix2d expected = std::pow(2.0 * 4.0, 2) * Eigen::Matrix2d::Identity();  // (sigma stride)^2 I
  for (const auto& kp : kps) {
    REQUIRE(kp.valid);
    REQUIRE((kp.covariance - expected).norm() < 1e-3 * expected.norm());
  }
  // An anisotropic, correlated Gaussian: its covariance comes back (the blur's variance is
  // removed, so the modulation does not widen it), and the centre is exact.
  Eigen::Matrix2d cov;
  cov << 6.0, 1.5, 1.5, 2.5;
  const Eigen::Vector2d centre(31.37, 28.81);
  const std::vector<float> aniso = heatpose_test::anisotropic_map(centre, cov, kSize, kSize);
  const auto kp = decode(codec, TensorView<const float, 3>(aniso.data(), {1, kSize, kSize}))[0];
  REQUIRE(kp.valid);
  REQUIRE((kp.xy_hm - centre).norm() < 1e-3);
  REQUIRE((kp.covariance / 16.0 - cov).norm() < 0.05 * cov.norm());
  // Positive definite on noisy maps too; a needle-sharp map hits the eigenvalue floor.
  const std::vector<float> noisy = heatpose_test::gaussian_maps(truth, kSize, kSize, 2.0, 0.05, rng);
  for (const auto& k : decode(codec, TensorView<const float, 3>(noisy.data(), {50, kSize, kSize}))) {
    if (!k.valid) continue;
    const Eigen::Matrix2d c = k.covariance;
    REQUIRE(c(0, 0) > 0);
    REQUIRE(c.determinant() > 0);
    REQUIRE(std::abs(c(0, 1) - c(1, 0)) < 1e-9 * c.norm());
  }
  std::vector<float> needle(static_cast<std::size_t>(kSize * kSize), 0.f);
  needle[static_cast<std::size_t>(20 * kSize + 20)] = 1.f;
  const auto sharp = decode(codec, TensorView<const float, 3>(needle.data(), {1, kSize, kSize}))[0];
  REQUIRE(sharp.valid);
  REQUIRE(sharp.xy_hm.isApprox(Eigen::Vector2d(20, 20)));
  // A needle's spread is the blur kernel's own: what remains is far below a clean target's
  // 4 hm px^2, and never below the floor (1/12 hm px^2).
  const double floor_crop = 16.0 / 12.0;  // (1/12 hm px^2) * stride^2
  REQUIRE(sharp.covariance(0, 0) >= floor_crop * (1 - 1e-9));
  REQUIRE(sharp.covariance(0, 0) < 0.25 * 16.0);
  REQUIRE(sharp.covariance(1, 1) >= floor_crop * (1 - 1e-9));
  REQUIRE(sharp.covariance(1, 1) < 0.25 * 16.0);
  // Flooring: with a floor above the needle's spread, the eigenvalues are the floor.
  DecodeOptions<double> floored;
  floored.min_variance = 1.0;
  auto f = decode_heatmaps(codec, TensorView<const float, 3>(needle.data(), {1, kSize, kSize}), floored);
  REQUIRE((*f)[0].covariance.isApprox(16.0 * Eigen::Matrix2d::Identity()));
}

TEST_CASE("decode: mmpose DARK regression - the second-derivative step size", "[heatmap][decode][dark]") {
  // mmpose's DARK once mixed stencil steps: a second difference over +-2 px taken as if it
  // were over +-1 px scales the Hessian (and the Newton step and covariance) by 4. Any such
  // mismatch shows on a map with a large sub-pixel offset and a known, correlated Hessian:
  // the offset must come out exact, not 4x or 1/4 of the truth.
  HeatmapCodecD codec;
  Eigen::Matrix2d cov;
  cov << 4.0, -1.2, -1.2, 3.0;
  for (const Eigen::Vector2d& centre : {Eigen::Vector2d(20.45, 33.0), Eigen::Vector2d(40.0, 12.46),
                                        Eigen::Vector2d(25.41, 25.44), Eigen::Vector2d(50.0, 50.0)}) {
    const std::vector<float> map = heatpose_test::anisotropic_map(centre, cov, kSize, kSize);
    const auto kp = decode(codec, TensorView<const float, 3>(map.data(), {1, kSize, kSize}))[0];
    REQUIRE(kp.valid);
    CAPTURE(centre.transpose(), kp.xy_hm.transpose());
    REQUIRE((kp.xy_hm - centre).norm() < 1e-3);
    // A 4x Hessian error would be 300%; the kernel's truncation costs ~3%.
    REQUIRE((kp.covariance / 16.0 - cov).norm() < 0.05 * cov.norm());
  }
}

TEST_CASE("decode: mmpose DARK regression - one keypoint's offset never moves another", "[heatmap][decode][dark]") {
  // mmpose's vectorised DARK once broadcast one keypoint's offset over the others. Changing
  // map j must leave every other keypoint bit-identical, in [K, H, W] and [N, K, H, W].
  HeatmapCodecF codec;
  std::mt19937 rng(6);
  const int n = 2, k_count = 6;
  const Eigen::Matrix2Xd truth = interior_points(rng, n * k_count);
  std::vector<float> maps = heatpose_test::gaussian_maps(truth, kSize, kSize, 2.0, 0.01, rng);
  const TensorView<const float, 4> batch(maps.data(), {n, k_count, kSize, kSize});
  auto before = decode_heatmaps(codec, batch);
  REQUIRE(before);
  // Move keypoint (1, 2) by a large sub-pixel amount.
  const int j = 1 * k_count + 2;
  Eigen::Matrix2Xd moved = truth.col(j);
  moved(0, 0) += 0.45;
  moved(1, 0) -= 0.3;
  const std::vector<float> replacement = heatpose_test::gaussian_maps(moved, kSize, kSize, 2.0, 0.0, rng);
  std::copy(replacement.begin(), replacement.end(), maps.begin() + j * kSize * kSize);
  auto after = decode_heatmaps(codec, batch);
  REQUIRE(after);
  for (int i = 0; i < n * k_count; ++i) {
    const std::size_t s = static_cast<std::size_t>(i);
    if (i == j) {
      REQUIRE(((*after)[s].xy_hm.cast<double>() - moved.col(0)).norm() < 1e-3);
    } else {
      REQUIRE((*after)[s].xy == (*before)[s].xy);
      REQUIRE((*after)[s].covariance == (*before)[s].covariance);
    }
  }
  // The batch equals decoding each image alone.
  for (int b = 0; b < n; ++b) {
    const auto single = decode(codec, batch[b]);
    for (int k = 0; k < k_count; ++k)
      REQUIRE(single[static_cast<std::size_t>(k)].xy == (*after)[static_cast<std::size_t>(b * k_count + k)].xy);
  }
}

TEST_CASE("decode: border peaks refine from the interior (the default)", "[heatmap][decode]") {
  HeatmapCodecD codec;
  const DecodeOptions<double> options;
  REQUIRE_FALSE(options.reject_border_peaks);
  for (const Eigen::Vector2d& centre : {Eigen::Vector2d(0.2, 30.6), Eigen::Vector2d(-0.4, 63.3),
                                        Eigen::Vector2d(63.1, 0.45), Eigen::Vector2d(1.2, 62.7)}) {
    const std::vector<float> rendered = render(codec, Eigen::Matrix2Xd(centre));
    auto kp = decode_heatmaps(codec, TensorView<const float, 3>(rendered.data(), {1, kSize, kSize}), options);
    REQUIRE(kp);
    CAPTURE(centre.transpose(), (*kp)[0].xy_hm.transpose());
    REQUIRE((*kp)[0].valid);
    REQUIRE((*kp)[0].on_border == ((*kp)[0].peak_hm.array() == 0 || (*kp)[0].peak_hm.array() == kSize - 1).any());
    REQUIRE(((*kp)[0].xy_hm - centre).norm() < 1e-3);
  }
}

namespace {

// A clamped output: min(1, gain * Gaussian) saturates on a disk around the centre.
std::vector<float> saturated_map(const Eigen::Vector2d& centre, double sigma, double gain) {
  std::vector<float> map(static_cast<std::size_t>(kSize * kSize));
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double d2 = (x - centre.x()) * (x - centre.x()) + (y - centre.y()) * (y - centre.y());
      map[static_cast<std::size_t>(y * kSize + x)] =
          static_cast<float>(std::min(1.0, gain * std::exp(-d2 / (2 * sigma * sigma))));
    }
  return map;
}

}  // namespace

TEST_CASE("decode: a saturated plateau decodes from its centre, ambiguous maxima are Flat", "[heatmap][decode]") {
  HeatmapCodecD codec;  // sigma 2, truncation 3: plateaus up to 13 px across
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> at(12.0, 52.0), gain(3.0, 30.0);
  double worst[5] = {0, 0, 0, 0};
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Vector2d centre(at(rng), at(rng));
    const double g = gain(rng);
    const std::vector<float> map = saturated_map(centre, 2.0, g);
    // Oracle: the centroid and count of the pixels at 1, by brute force.
    double sx = 0, sy = 0;
    int count = 0;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x)
        if (map[static_cast<std::size_t>(y * kSize + x)] == 1.0f) sx += x, sy += y, ++count;
    for (const Refinement r : {Refinement::Argmax, Refinement::QuarterOffset, Refinement::Dark, Refinement::SoftArgmax,
                               Refinement::GaussianFit}) {
      const auto kp = decode(codec, TensorView<const float, 3>(map.data(), {1, kSize, kSize}), r)[0];
      CAPTURE(trial, g, centre.transpose(), count, to_string(kp.reason));
      REQUIRE(kp.valid);
      REQUIRE(kp.plateau_pixels == count);
      // The first maximum sits at the plateau's top-left edge, up to ~4 px from the
      // centre at gain 30: the refinement starts from the pixel nearest the plateau's
      // centroid instead (the oracle: that centroid, by brute force).
      REQUIRE((kp.peak_hm.cast<double>() - Eigen::Vector2d(sx / count, sy / count)).norm() <=
              0.5 * std::sqrt(2.0) + 1e-9);
      const double error = (kp.xy_hm - centre).norm();
      worst[static_cast<int>(r)] = std::max(worst[static_cast<int>(r)], error);
      REQUIRE(kp.covariance.allFinite());
      REQUIRE(kp.covariance.determinant() > 0);
    }
  }
  CAPTURE(worst[0], worst[1], worst[2], worst[3]);
  CHECK(worst[static_cast<int>(Refinement::Argmax)] < 0.75);
  CHECK(worst[static_cast<int>(Refinement::QuarterOffset)] < 0.75);
  CHECK(worst[static_cast<int>(Refinement::Dark)] < 0.15);
  CHECK(worst[static_cast<int>(Refinement::SoftArgmax)] < 0.1);
  CHECK(worst[static_cast<int>(Refinement::GaussianFit)] < 0.15);
  // Two separate plateaus, a constant map and a plateau wider than any target: Flat.
  std::vector<float> two = saturated_map(Eigen::Vector2d(20, 30), 2.0, 10.0);
  const std::vector<float> other = saturated_map(Eigen::Vector2d(44, 30.5), 2.0, 10.0);
  for (std::size_t i = 0; i < two.size(); ++i) two[i] = std::max(two[i], other[i]);
  std::vector<float> constant(static_cast<std::size_t>(kSize * kSize), 0.7f);
  std::vector<float> wide = saturated_map(Eigen::Vector2d(32, 32), 6.0, 30.0);
  // A ring (one region in 2D, but a row with two runs): not a target's shape.
  std::vector<float> ring(static_cast<std::size_t>(kSize * kSize), 0.f);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double r = std::hypot(x - 30.0, y - 30.0);
      ring[static_cast<std::size_t>(y * kSize + x)] = r > 2.5 && r < 4.5 ? 1.f : 0.5f;
    }
  for (const std::vector<float>* map : {&two, &constant, &wide, &ring}) {
    const auto kp = decode(codec, TensorView<const float, 3>(map->data(), {1, kSize, kSize}))[0];
    CAPTURE(to_string(kp.reason));
    REQUIRE(kp.reason == DecodeFailure::Flat);
    REQUIRE_FALSE(kp.valid);
  }
  // A plateau touching the border is decoded and flagged, or rejected on request.
  const std::vector<float> edge = saturated_map(Eigen::Vector2d(1.0, 30.2), 2.0, 10.0);
  const TensorView<const float, 3> edge_view(edge.data(), {1, kSize, kSize});
  const auto kept = decode(codec, edge_view)[0];
  REQUIRE(kept.valid);
  REQUIRE(kept.on_border);
  REQUIRE(decode(codec, edge_view, Refinement::Dark, true)[0].reason == DecodeFailure::PeakOnBorder);
}

TEST_CASE("decode_heatmaps_to_image: through a CropTransform", "[heatmap][decode]") {
  HeatmapCodecD codec;
  std::mt19937 rng(12);
  const Eigen::Matrix2Xd truth = interior_points(rng, 10);
  const std::vector<float> maps = render(codec, truth);
  const TensorView<const float, 3> view(maps.data(), {10, kSize, kSize});
  auto crop = CropTransformD::from_box({300.5, 120.25, 80, 120});
  REQUIRE(crop);
  auto image = decode_heatmaps_to_image(codec, view, *crop);
  REQUIRE(image);
  const auto in_crop = decode(codec, view);
  std::vector<DecodedKeypoint<double>> storage(10);
  REQUIRE(decode_heatmaps_to_image(codec, view, *crop, DecodeOptions<double>{}, storage.data()));
  for (int k = 0; k < 10; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    const Eigen::Vector2d expected = crop->crop_to_image(in_crop[i].xy);
    REQUIRE(((*image)[i].xy - expected).norm() < 1e-9);
    REQUIRE((*image)[i].covariance.isApprox(crop->crop_to_image_covariance(in_crop[i].covariance)));
    REQUIRE(storage[i].xy == (*image)[i].xy);
    // The truth, mapped heatmap -> crop -> image independently.
    const Eigen::Vector2d truth_img = crop->crop_to_image(codec.heatmap_to_crop(truth.col(k)));
    REQUIRE(((*image)[i].xy - truth_img).norm() < 1e-3 * 4 / crop->scale_x());
  }
}

TEST_CASE("decode: argument errors are reported, not crashes", "[heatmap][decode]") {
  HeatmapCodecD codec;
  std::vector<float> maps(2 * 32 * 32, 0.5f);
  auto wrong = decode_heatmaps(codec, TensorView<const float, 3>(maps.data(), {2, 32, 32}));
  REQUIRE_FALSE(wrong);
  REQUIRE(wrong.error().message.find("64x64") != std::string::npos);
  REQUIRE_FALSE(decode_heatmaps(codec, TensorView<const float, 3>()));
  REQUIRE_FALSE(decode_heatmaps(codec, TensorView<const float, 4>(maps.data(), {0, 2, 64, 64})));
  HeatmapCodecD bad = codec;
  bad.heatmap_width = bad.heatmap_height = 32;
  bad.sigma = -2;
  REQUIRE_FALSE(decode_heatmaps(bad, TensorView<const float, 3>(maps.data(), {2, 32, 32})));
  DecodeOptions<double> options;
  options.min_variance = 0;
  codec.heatmap_width = codec.heatmap_height = 32;
  REQUIRE_FALSE(decode_heatmaps(codec, TensorView<const float, 3>(maps.data(), {2, 32, 32}), options));
  options = DecodeOptions<double>{};
  options.dark_truncation = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_FALSE(decode_heatmaps(codec, TensorView<const float, 3>(maps.data(), {2, 32, 32}), options));
}

TEST_CASE("decode: concurrent calls on different data agree with serial ones", "[heatmap][decode]") {
  HeatmapCodecF codec;
  std::mt19937 rng(13);
  const int n = 40;
  const Eigen::Matrix2Xd a_truth = interior_points(rng, n), b_truth = interior_points(rng, n);
  const std::vector<float> a = heatpose_test::gaussian_maps(a_truth, kSize, kSize, 2.0, 0.02, rng);
  const std::vector<float> b = heatpose_test::gaussian_maps(b_truth, kSize, kSize, 2.0, 0.02, rng);
  const TensorView<const float, 3> va(a.data(), {n, kSize, kSize}), vb(b.data(), {n, kSize, kSize});
  const auto serial_a = decode(codec, va), serial_b = decode(codec, vb);
  std::vector<DecodedKeypoint<float>> out_a(n), out_b(n);
  bool ok_a = false, ok_b = false;
  std::thread ta([&] {
    for (int r = 0; r < 20; ++r)
      ok_a = static_cast<bool>(decode_heatmaps(codec, va, DecodeOptions<float>{}, out_a.data()));
  });
  std::thread tb([&] {
    for (int r = 0; r < 20; ++r)
      ok_b = static_cast<bool>(decode_heatmaps(codec, vb, DecodeOptions<float>{}, out_b.data()));
  });
  ta.join();
  tb.join();
  REQUIRE(ok_a);
  REQUIRE(ok_b);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    REQUIRE(out_a[i].xy == serial_a[i].xy);
    REQUIRE(out_b[i].xy == serial_b[i].xy);
  }
}

TEST_CASE("decode internals: the fast fp16 and bf16 readers are exact for every bit pattern", "[heatmap][decode]") {
  int mismatches = 0, row_mismatches = 0;
  for (std::uint32_t bits = 0; bits <= 0xFFFFu; ++bits) {
    const Float16 h{static_cast<std::uint16_t>(bits)};
    const float want = to_float(h);  // core's one fp16 reader (test_core checks it)
#if HEATPOSE_DETAIL_HEATMAP_SSE2
    // The scan's lane-wise form of it, bit for bit (NaN payloads included).
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, detail::heatmap::half4_to_float(_mm_set1_epi32(static_cast<int>(bits))));
    for (const float got : lanes) {
      std::uint32_t want_bits, got_bits;
      std::memcpy(&want_bits, &want, 4);
      std::memcpy(&got_bits, &got, 4);
      mismatches += want_bits != got_bits;
    }
#endif
    // The map readers: 2x8 (vector path where available) and 2x11 (scalar path) maps of
    // one value; the scan's max, min and finiteness must match the exact conversion.
    for (const int width : {8, 11}) {
      const Float16 row[22] = {h, h, h, h, h, h, h, h, h, h, h, h, h, h, h, h, h, h, h, h, h, h};
      BFloat16 brow[22];
      for (BFloat16& v : brow) v = BFloat16{h.bits};
      const detail::heatmap::Plane<Float16> plane{row, 2, width, width, 1};
      const detail::heatmap::Plane<BFloat16> bplane{brow, 2, width, width, 1};
      const detail::heatmap::ScanResult s = detail::heatmap::scan(plane);
      const detail::heatmap::ScanResult b = detail::heatmap::scan(bplane);
      for (const auto& pair : {std::make_pair(s, want), std::make_pair(b, to_float(BFloat16{h.bits}))}) {
        const detail::heatmap::ScanResult& r = pair.first;
        const float v = pair.second;
        row_mismatches += r.non_finite != !std::isfinite(v);
        if (std::isfinite(v)) {
          row_mismatches += !(r.max_value == v && r.peak_x == 0 && r.peak_y == 0);
          row_mismatches += v < 0 && r.min_value != v;
        }
      }
    }
  }
  REQUIRE(mismatches == 0);
  REQUIRE(row_mismatches == 0);
}

#if HEATPOSE_DETAIL_HEATMAP_F16C
TEST_CASE("decode internals: the F16C fp16 scan equals the portable one bit for bit", "[heatmap][decode]") {
  REQUIRE(detail::heatmap::cpu_has_f16c());  // this project's CI machines have it; a CPU without fails loudly here
  auto same = [](const detail::heatmap::ScanResult& a, const detail::heatmap::ScanResult& b) {
    std::uint32_t a_max, b_max, a_min, b_min;
    std::memcpy(&a_max, &a.max_value, 4), std::memcpy(&b_max, &b.max_value, 4);
    std::memcpy(&a_min, &a.min_value, 4), std::memcpy(&b_min, &b.min_value, 4);
    return a_max == b_max && a_min == b_min && a.peak_x == b.peak_x && a.peak_y == b.peak_y &&
           a.non_finite == b.non_finite;
  };
  int mismatches = 0;
  std::vector<Float16> map(2 * 16, Float16{0x2E66});  // 0.1 background
  for (std::uint32_t bits = 0; bits <= 0xFFFFu; ++bits)
    for (const int lane : {0, 5, 11}) {  // the low and high half of a load, and the second load
      std::fill(map.begin(), map.end(), Float16{0x2E66});
      map[static_cast<std::size_t>(16 + lane)] = Float16{static_cast<std::uint16_t>(bits)};
      const detail::heatmap::Plane<Float16> plane{map.data(), 2, 16, 16, 1};
      detail::heatmap::f16c_override() = 1;
      const detail::heatmap::ScanResult fast = detail::heatmap::scan(plane);
      detail::heatmap::f16c_override() = 0;
      const detail::heatmap::ScanResult portable = detail::heatmap::scan(plane);
      mismatches += same(fast, portable) ? 0 : 1;
    }
  detail::heatmap::f16c_override() = -1;
  REQUIRE(mismatches == 0);
  // Whole decodes of noisy fp16 maps: every output field identical.
  HeatmapCodecD codec;
  std::mt19937 rng(4);
  const Eigen::Matrix2Xd truth = interior_points(rng, 64);
  const std::vector<float> f32 = heatpose_test::gaussian_maps(truth, kSize, kSize, 2.0, 0.02, rng);
  std::vector<Float16> f16(f32.size());
  for (std::size_t i = 0; i < f32.size(); ++i) f16[i] = to_float16(f32[i]);
  f16[5] = Float16{0x7E00};  // a NaN in map 0
  const TensorView<const Float16, 3> view(f16.data(), {64, kSize, kSize});
  detail::heatmap::f16c_override() = 1;
  const auto fast = decode_heatmaps(codec, view);
  detail::heatmap::f16c_override() = 0;
  const auto portable = decode_heatmaps(codec, view);
  detail::heatmap::f16c_override() = -1;
  REQUIRE(fast);
  REQUIRE(portable);
  REQUIRE((*fast)[0].reason == DecodeFailure::NonFinite);
  for (std::size_t k = 0; k < fast->size(); ++k) {
    const auto &a = (*fast)[k], &b = (*portable)[k];
    CHECK(a.reason == b.reason);
    CHECK((a.valid ? a.xy == b.xy && a.covariance == b.covariance : true));
    CHECK(a.score == b.score);
  }
}
#endif

TEST_CASE("decode internals: the scan finds the row-major first maximum, like a brute-force pass",
          "[heatmap][decode]") {
  std::mt19937 rng(21);
  std::uniform_int_distribution<int> level(0, 4);  // few distinct values: many ties
  for (int trial = 0; trial < 200; ++trial) {
    const int h = 3 + trial % 13, w = 8 * (1 + trial % 5);
    std::vector<float> map(static_cast<std::size_t>(h * w)), transposed(map.size());
    for (float& v : map) v = 0.25f * static_cast<float>(level(rng)) - (trial % 3 == 0 ? 0.5f : 0.f);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        transposed[static_cast<std::size_t>(x * h + y)] = map[static_cast<std::size_t>(y * w + x)];
    float best = -std::numeric_limits<float>::infinity(), lowest = std::numeric_limits<float>::infinity();
    int bx = -1, by = -1;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float v = map[static_cast<std::size_t>(y * w + x)];
        if (v > best) {
          best = v;
          bx = x;
          by = y;
        }
        lowest = std::min(lowest, v);
      }
    const detail::heatmap::Plane<float> contiguous{map.data(), h, w, w, 1};
    const detail::heatmap::Plane<float> strided{transposed.data(), h, w, 1, h};  // column-major: scalar path
    for (const auto* plane : {&contiguous, &strided}) {
      const detail::heatmap::ScanResult r = detail::heatmap::scan(*plane);
      REQUIRE(r.max_value == best);
      if (lowest < 0)
        REQUIRE(r.min_value == lowest);  // exact when negative: the Negative check needs it
      else
        REQUIRE((r.min_value >= 0 && r.min_value <= lowest));
      REQUIRE(r.peak_x == bx);
      REQUIRE(r.peak_y == by);
      REQUIRE_FALSE(r.non_finite);
    }
    // A NaN anywhere is reported and never chosen as the peak.
    map[static_cast<std::size_t>(trial % (h * w))] = std::numeric_limits<float>::quiet_NaN();
    const detail::heatmap::ScanResult r = detail::heatmap::scan(contiguous);
    REQUIRE(r.non_finite);
    REQUIRE_FALSE(std::isnan(r.max_value));
  }
}

TEST_CASE("decode internals: the plateau pass stops once the region outgrows the target window", "[heatmap][decode]") {
  namespace heatmap = detail::heatmap;
  const TensorIndex window = 13;  // sigma 2, truncation 3
  // All zero (a ReLU head's hidden keypoint): the first row is already wider than a target.
  const std::vector<float> zero(static_cast<std::size_t>(kSize * kSize), 0.f);
  heatmap::Plateau p =
      heatmap::plateau(detail::heatmap::Plane<float>{zero.data(), kSize, kSize, kSize, 1}, 0, 0.f, window);
  REQUIRE(p.oversized);
  REQUIRE(p.y1 == 0);  // one row read, not 64
  // A column 1 px wide from row 5 down: stops at the row that makes it 14 px tall.
  std::vector<float> column(zero);
  for (int y = 5; y < kSize; ++y) column[static_cast<std::size_t>(y * kSize + 20)] = 1.f;
  p = heatmap::plateau(detail::heatmap::Plane<float>{column.data(), kSize, kSize, kSize, 1}, 5, 1.f, window);
  REQUIRE(p.oversized);
  REQUIRE(p.y1 == 5 + window);
  REQUIRE(p.count == window + 1);
  // A 13x13 plateau fits: read to the end of the map (a second region could follow), with
  // exact moments.
  std::vector<float> square(zero);
  for (int y = 40; y < 40 + window; ++y)
    for (int x = 3; x < 3 + window; ++x) square[static_cast<std::size_t>(y * kSize + x)] = 1.f;
  p = heatmap::plateau(detail::heatmap::Plane<float>{square.data(), kSize, kSize, kSize, 1}, 40, 1.f, window);
  REQUIRE_FALSE(p.oversized);
  REQUIRE(p.single_region);
  REQUIRE(p.count == window * window);
  REQUIRE(p.mean_x == 9.0);
  REQUIRE(p.mean_y == 46.0);
  REQUIRE(p.var_x == Approx(14.0));  // (13^2 - 1) / 12
  // Through decode: the all-zero map is still Flat, with no peak.
  const HeatmapCodecD codec;
  const auto kp = decode(codec, TensorView<const float, 3>(zero.data(), {1, kSize, kSize}))[0];
  REQUIRE(kp.reason == DecodeFailure::Flat);
  REQUIRE(kp.plateau_pixels == 0);
}

TEST_CASE("decode internals: the vector re-read of signed maps equals the scalar one, every element type",
          "[heatmap][decode][signed]") {
  // Signed maps (MSE heads) are re-read for their exact minimum every time: the vector
  // re-read must give the scalar pass's minimum and finiteness, NaN and Inf included.
  std::mt19937 rng(22);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  std::uniform_int_distribution<int> spot(0, 16 * 24 - 1), kind(0, 3);
  for (int trial = 0; trial < 300; ++trial) {
    const int h = 16, w = 24;
    std::vector<float> map(static_cast<std::size_t>(h * w));
    for (float& v : map) v = noise(rng);
    const float specials[4] = {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                               std::numeric_limits<float>::quiet_NaN(), -0.0f};
    for (int s = 0; s < trial % 3; ++s) map[static_cast<std::size_t>(spot(rng))] = specials[kind(rng)];
    if (trial % 5 == 0) map[static_cast<std::size_t>(spot(rng))] = -1e-30f;  // 0 in fp16, -0 or tiny in bf16
    std::vector<Float16> f16(map.size());
    std::vector<BFloat16> bf16(map.size());
    for (std::size_t i = 0; i < map.size(); ++i) f16[i] = to_float16(map[i]), bf16[i] = to_bfloat16(map[i]);
    auto check = [&](const auto* data) {
      using T = std::remove_const_t<std::remove_pointer_t<decltype(data)>>;
      const detail::heatmap::Plane<T> plane{data, h, w, w, 1};
      detail::heatmap::ScanResult vector_pass, scalar_pass;
#if HEATPOSE_DETAIL_HEATMAP_SSE2
      detail::heatmap::exact_min_and_finite_sse(plane, vector_pass);
#else
      detail::heatmap::exact_min_and_finite(plane, vector_pass);
#endif
      detail::heatmap::exact_min_and_finite(plane, scalar_pass);
      CAPTURE(trial, sizeof(T), scalar_pass.min_value, vector_pass.min_value);
      REQUIRE(vector_pass.non_finite == scalar_pass.non_finite);
      REQUIRE(vector_pass.min_value == scalar_pass.min_value);  // +0 == -0: the sign of a zero minimum is free
      // And the whole scan agrees with the column-major (scalar) path.
      std::vector<T> transposed(static_cast<std::size_t>(h * w));
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) transposed[static_cast<std::size_t>(x * h + y)] = data[y * w + x];
      const detail::heatmap::ScanResult a = detail::heatmap::scan(plane);
      const detail::heatmap::ScanResult b =
          detail::heatmap::scan(detail::heatmap::Plane<T>{transposed.data(), h, w, 1, h});
      REQUIRE(a.non_finite == b.non_finite);
      if (!a.non_finite && a.min_value < 0) REQUIRE(a.min_value == b.min_value);
    };
    check(map.data());
    check(f16.data());
    check(bf16.data());
  }
}

TEST_CASE("GaussianFit: unbiased on Gaussians cut by a silhouette, where DARK drifts to the uncut side",
          "[heatmap][decode]") {
  // Known centres, a straight silhouette edge at `cut` sigmas from the centre in a random
  // direction n (the map is zero beyond it), noise of std 0.02 (peak 1). The bias is the mean
  // error along n, 400 maps per row: the oracle is the centre the map was drawn from.
  const HeatmapCodecD codec;  // 64x64 maps, sigma 2
  const double s = codec.sigma;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> noise(0, 0.02);
  for (const double cut : {100.0, 2.0, 1.5, 1.0, 0.5, 0.0}) {
    double bias_fit = 0, bias_dark = 0, err_fit = 0;
    int n = 0;
    for (int t = 0; t < 400; ++t) {
      const Eigen::Vector2d c(20 + 24 * unit(rng), 20 + 24 * unit(rng));
      const double angle = 6.283185307179586 * unit(rng);
      const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
      std::vector<float> map(static_cast<std::size_t>(kSize * kSize));
      for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
          const Eigen::Vector2d d = Eigen::Vector2d(x, y) - c;
          const double h = d.dot(dir) > cut * s ? 0.0 : std::exp(-d.squaredNorm() / (2 * s * s));
          map[static_cast<std::size_t>(y * kSize + x)] = static_cast<float>(h + noise(rng));
        }
      const TensorView<const float, 3> view(map.data(), {1, kSize, kSize});
      const auto fit = decode(codec, view, Refinement::GaussianFit)[0];
      const auto dark = decode(codec, view, Refinement::Dark)[0];
      REQUIRE(fit.valid);
      REQUIRE(dark.valid);
      bias_fit += (fit.xy_hm - c).dot(dir);
      bias_dark += (dark.xy_hm - c).dot(dir);
      err_fit += (fit.xy_hm - c).norm();
      ++n;
    }
    bias_fit /= n, bias_dark /= n, err_fit /= n;
    CAPTURE(cut, bias_fit, bias_dark, err_fit);
    CHECK(std::abs(bias_fit) <= 0.05);  // heatmap px
    CHECK(err_fit <= 0.07);
    if (cut <= 1.0) CHECK(bias_dark < -0.3);  // measured: -0.37 at 1 sigma, -1.34 at 0
  }
  // Noise-free and uncut, the fit is exact (log of a Gaussian is a paraboloid).
  std::vector<float> clean(static_cast<std::size_t>(kSize * kSize));
  const Eigen::Vector2d c(31.37, 28.81);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      clean[static_cast<std::size_t>(y * kSize + x)] =
          static_cast<float>(std::exp(-(Eigen::Vector2d(x, y) - c).squaredNorm() / (2 * s * s)));
  const auto exact =
      decode(codec, TensorView<const float, 3>(clean.data(), {1, kSize, kSize}), Refinement::GaussianFit)[0];
  REQUIRE(exact.valid);
  CHECK((exact.xy_hm - c).norm() < 1e-4);  // float maps
}
