// Hostile input to decode_heatmaps: codecs and options out of range, null outputs, maps of
// the wrong size, and maps holding NaN, Inf, negative values (beyond the tolerance, or a
// peak over a negative floor), plateaus or nothing at all.
#include <catch2/catch.hpp>

#include <heatpose/core/half.hpp>
#include <heatpose/heatmap/codec.hpp>
#include <heatpose/heatmap/decode.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "hostile/hostile_support.hpp"

using namespace heatpose;
using heatpose_hostile::contains;

TEST_CASE("hostile decode: codecs, options and outputs out of range are errors naming them", "[heatmap][errors]") {
  std::vector<float> maps(2 * 64 * 64, 0.5f);
  const TensorView<const float, 3> view(maps.data(), {2, 64, 64});
  std::vector<DecodedKeypointD> out(2);
  auto fails = [&](const HeatmapCodecD& codec, const DecodeOptionsD& options, const char* part) {
    const Status s = decode_heatmaps(codec, view, options, out.data());
    REQUIRE_FALSE(s);
    CAPTURE(s.error().message);
    CHECK(s.error().code == ErrorCode::InvalidArgument);
    CHECK(contains(s.error().message, part));
  };
  const HeatmapCodecD codec;
  const DecodeOptionsD options;
  REQUIRE(decode_heatmaps(codec, view, options, out.data()));
  CHECK(contains(decode_heatmaps(codec, view, options, nullptr).error().message, "out"));
  HeatmapCodecD c = codec;
  c.sigma = std::numeric_limits<double>::quiet_NaN();
  fails(c, options, "sigma");
  c = codec;
  c.truncation = 0;
  fails(c, options, "truncation");
  c = codec;
  c.heatmap_width = 32;
  fails(c, options, "codec expects");
  c = codec;
  c.input_width = 0;
  fails(c, options, "input size");
  DecodeOptionsD o = options;
  o.dark_truncation = std::numeric_limits<double>::infinity();
  fails(codec, o, "dark_truncation");
  o = options;
  o.min_variance = 0;
  fails(codec, o, "min_variance");
  o = options;
  o.min_score = std::numeric_limits<double>::quiet_NaN();
  fails(codec, o, "min_score");
  o = options;
  o.refinement = static_cast<Refinement>(7);  // a value from a corrupted config, not an enumerator
  fails(codec, o, "refinement 7 is not a Refinement");
  o = options;
  o.dark_sigma = std::numeric_limits<double>::infinity();
  fails(codec, o, "dark_sigma");
  for (const double t : {-0.1, -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    o = options;
    o.negative_tolerance = t;
    fails(codec, o, "negative_tolerance");
  }
  // Legal extremes: a huge sigma (the windows are capped, no overflowing cast) and a huge
  // SoftArgmax radius (clipped to the map).
  c = codec;
  c.sigma = 1e30;
  CHECK(decode_heatmaps(c, view, options, out.data()));
  o = options;
  o.refinement = Refinement::SoftArgmax;
  o.soft_argmax_radius = std::numeric_limits<int>::max();
  CHECK(decode_heatmaps(codec, view, o, out.data()));
}

TEST_CASE("hostile decode: bad maps are invalid keypoints with a reason, never valid garbage", "[heatmap][errors]") {
  const HeatmapCodecD codec;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  struct Case {
    float fill, special;
    DecodeFailure reason;
  };
  const Case cases[] = {{0.f, nan, DecodeFailure::NonFinite},
                        {0.f, inf, DecodeFailure::NonFinite},
                        {0.f, -inf, DecodeFailure::NonFinite},
                        {0.2f, -0.5f, DecodeFailure::Negative},    // -0.5 is 2.5x the peak
                        {-0.5f, 0.1f, DecodeFailure::Negative},    // mostly negative, a positive spike
                        {-0.2f, -0.05f, DecodeFailure::Negative},  // all negative
                        {-0.4f, -0.4f, DecodeFailure::Negative},   // constant negative
                        {0.f, -std::numeric_limits<float>::denorm_min(), DecodeFailure::Negative},  // peak 0
                        {0.f, -0.f, DecodeFailure::Flat},  // -0 is not negative
                        {-std::numeric_limits<float>::max(), 1.f, DecodeFailure::Negative},
                        {0.f, 0.f, DecodeFailure::Flat},
                        {1.f, 1.f, DecodeFailure::Flat},
                        {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(), DecodeFailure::Flat},
                        {std::numeric_limits<float>::denorm_min(), 0.f, DecodeFailure::Flat}};
  for (const Case& c : cases) {
    std::vector<float> map(64 * 64, c.fill);
    map[64 * 20 + 30] = c.special;
    for (const Refinement r :
         {Refinement::Argmax, Refinement::QuarterOffset, Refinement::Dark, Refinement::SoftArgmax}) {
      DecodeOptionsD o;
      o.refinement = r;
      const auto kp = decode_heatmaps(codec, TensorView<const float, 3>(map.data(), {1, 64, 64}), o);
      REQUIRE(kp);
      CAPTURE(c.fill, c.special, to_string((*kp)[0].reason));
      CHECK_FALSE((*kp)[0].valid);
      CHECK((*kp)[0].reason == c.reason);
      CHECK((*kp)[0].covariance.isZero());
    }
  }
  // A lone spike on a constant floor: a peak without curvature information after the blur
  // is still either a valid, finite keypoint or NotConcave, and values near FLT_MAX do not
  // overflow the log map into a valid NaN. The negative floors (within the default
  // tolerance) make the whole blurred stencil <= 0, which DARK's log must survive.
  for (const float floor : {0.f, -0.25f}) {
    for (const float spike : {1.f, std::numeric_limits<float>::max(), std::numeric_limits<float>::min()}) {
      std::vector<float> map(64 * 64, floor * spike);
      map[64 * 20 + 30] = spike;
      const TensorView<const float, 3> view(map.data(), {1, 64, 64});
      const auto kp = decode_heatmaps(codec, view);
      const auto kpf = decode_heatmaps(HeatmapCodecF{}, view);  // float: 1e-10 of FLT_MIN underflows
      REQUIRE(kp);
      REQUIRE(kpf);
      CAPTURE(floor, spike, to_string((*kp)[0].reason), to_string((*kpf)[0].reason));
      CHECK(((*kp)[0].valid || (*kp)[0].reason == DecodeFailure::NotConcave));
      CHECK(((*kpf)[0].valid || (*kpf)[0].reason == DecodeFailure::NotConcave));
      if ((*kp)[0].valid) {
        CHECK((*kp)[0].xy.allFinite());
        CHECK((*kp)[0].covariance.allFinite());
        CHECK(((*kp)[0].xy_hm - Eigen::Vector2d(30, 20)).norm() <= std::sqrt(2.0) + 1e-9);
      }
      if ((*kpf)[0].valid) {
        CHECK((*kpf)[0].xy.allFinite());
        CHECK((*kpf)[0].covariance.allFinite());
        CHECK(((*kpf)[0].xy_hm - Eigen::Vector2f(30, 20)).norm() <= std::sqrt(2.0f) + 1e-5f);
      }
    }
  }
  // fp16 maps holding every NaN and Inf bit pattern class.
  std::vector<Float16> halves(64 * 64, to_float16(0.25f));
  for (const std::uint16_t bits : {std::uint16_t(0x7C00), std::uint16_t(0xFC00), std::uint16_t(0x7E00),
                                   std::uint16_t(0x7C01), std::uint16_t(0xFFFF)}) {
    halves[64 * 3 + 5] = Float16{bits};
    const auto kp = decode_heatmaps(codec, TensorView<const Float16, 3>(halves.data(), {1, 64, 64}));
    REQUIRE(kp);
    CHECK((*kp)[0].reason == DecodeFailure::NonFinite);
  }
}

TEST_CASE("hostile decode: a valid keypoint's covariance is positive definite in Scalar", "[heatmap][errors]") {
  // Found by fuzzing: a flat-topped map's DARK curvature gave a finite covariance whose
  // determinant overflowed (1e183 hm px^2), and a tiny min_variance one that underflowed
  // to zero in float. Both are NotConcave now; valid always means usable as a PnP weight.
  // A Gaussian of sigma 40 px on a 16 px map: a unique peak whose spread (1600 hm px^2)
  // exceeds the map's W^2 + H^2 = 512.
  std::vector<float> map(16 * 16, 0.f);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      map[static_cast<std::size_t>(y * 16 + x)] =
          std::exp(-static_cast<float>((x - 8) * (x - 8) + (y - 7) * (y - 7)) / 3200.f);
  HeatmapCodecF codec;
  codec.heatmap_width = codec.heatmap_height = 16;
  codec.input_width = codec.input_height = 64;
  DecodeOptionsF o;
  o.min_variance = 1e-44f;
  for (const Refinement r : {Refinement::Argmax, Refinement::Dark}) {
    o.refinement = r;
    const auto kp = decode_heatmaps(codec, TensorView<const float, 3>(map.data(), {1, 16, 16}), o);
    REQUIRE(kp);
    const auto& c = (*kp)[0].covariance;
    const float det = c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0);
    CAPTURE(to_string((*kp)[0].reason), c(0, 0), c(1, 1), det);
    CHECK_FALSE((*kp)[0].valid);
    CHECK((*kp)[0].reason == DecodeFailure::NotConcave);
    CHECK(c.isZero());
  }
}
