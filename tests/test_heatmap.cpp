// Heatmaps: the codec's crop <-> heatmap maps, target rendering, focal loss.
// Oracles: the closed-form formulas of the README's conventions, a brute-force 2-D Gaussian, a
// hand-evaluated CenterNet loss.
#include <catch2/catch.hpp>

#include <heatpose/heatmap/codec.hpp>
#include <heatpose/heatmap/loss.hpp>
#include <heatpose/heatmap/render.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "support/heatmap_support.hpp"
#include "support/test_support.hpp"

using namespace heatpose;
using heatpose_test::tol;

TEMPLATE_TEST_CASE("HeatmapCodec: pixel-area and corner formulas, both directions", "[heatmap][codec]", float, double) {
  using V = Eigen::Matrix<TestType, 2, 1>;
  HeatmapCodec<TestType> codec;  // 256 -> 64, stride 4
  REQUIRE(codec.validate());
  REQUIRE(codec.scale().x() == TestType(4));
  // Pixel-area: heatmap pixel 0 covers crop pixels 0..3, whose centre is 1.5.
  REQUIRE(codec.heatmap_to_crop(V(0, 0)).isApprox(V(1.5, 1.5)));
  REQUIRE(codec.heatmap_to_crop(V(-0.5, 63.5)).isApprox(V(-0.5, 255.5)));  // edges map to edges
  codec.alignment = Alignment::Corner;
  REQUIRE(codec.scale().x() == Approx(255.0 / 63.0));
  REQUIRE(codec.heatmap_to_crop(V(0, 63)).isApprox(V(0, 255)));  // first/last centres coincide
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 255.5);
  for (const Alignment a : {Alignment::PixelArea, Alignment::Corner}) {
    codec.alignment = a;
    codec.input_width = 200;
    codec.heatmap_width = 50;  // anisotropic: 200/50 in x, 256/64 in y
    for (int i = 0; i < 100; ++i) {
      const V p(static_cast<TestType>(u(rng)), static_cast<TestType>(u(rng)));
      const V back = codec.heatmap_to_crop(codec.crop_to_heatmap(p));
      REQUIRE((back - p).norm() < tol<TestType>(1e-10, 1e-4));
    }
    // The map is affine with slope scale(): covariance maps with S C S.
    const V s = codec.scale();
    const V d = codec.heatmap_to_crop(V(1, 1)) - codec.heatmap_to_crop(V(0, 0));
    REQUIRE(d.isApprox(s));
    const Eigen::Matrix<TestType, 2, 2> c = codec.heatmap_to_crop_covariance(Eigen::Matrix<TestType, 2, 2>::Identity());
    REQUIRE(c(0, 0) == Approx(s.x() * s.x()));
    REQUIRE(c(1, 1) == Approx(s.y() * s.y()));
  }
}

TEST_CASE("HeatmapCodec::validate rejects unusable settings", "[heatmap][codec]") {
  HeatmapCodecD codec;
  codec.sigma = -1;
  REQUIRE_FALSE(codec.validate());
  codec.sigma = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_FALSE(codec.validate());
  codec = HeatmapCodecD{};
  codec.heatmap_width = 2;
  REQUIRE_FALSE(codec.validate());
  REQUIRE(codec.validate().error().message.find("3x3") != std::string::npos);
  codec = HeatmapCodecD{};
  codec.truncation = 0;
  REQUIRE_FALSE(codec.validate());
  codec = HeatmapCodecD{};
  codec.input_width = 1;
  codec.alignment = Alignment::Corner;
  REQUIRE_FALSE(codec.validate());
}

namespace {

// The brute-force target: every pixel of every map from the 2-D formula.
double oracle_value(const Eigen::Vector2d& c, double sigma, double radius, double x, double y) {
  if (std::abs(x - c.x()) > radius || std::abs(y - c.y()) > radius) return 0.0;
  return std::exp(-((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y())) / (2 * sigma * sigma));
}

}  // namespace

TEMPLATE_TEST_CASE("render_heatmaps matches the 2-D Gaussian formula in any layout", "[heatmap][render]", float,
                   double) {
  HeatmapCodec<TestType> codec;
  codec.heatmap_width = 40;
  codec.heatmap_height = 32;
  codec.input_width = 160;
  codec.input_height = 128;
  codec.sigma = TestType(1.7);
  const int k_count = 12, h = 32, w = 40;
  std::mt19937 rng(3);
  // Keypoints on, near and beyond the border (a tail may still reach the map).
  std::uniform_real_distribution<double> ux(-30, 190), uy(-30, 158);
  Eigen::Matrix<TestType, 2, Eigen::Dynamic> kp(2, k_count);
  for (int k = 0; k < k_count; ++k) kp.col(k) << static_cast<TestType>(ux(rng)), static_cast<TestType>(uy(rng));
  kp.col(0) << TestType(5000), TestType(5000);  // window misses the map

  // NCHW, NHWC and padded rows (row stride 48), all pre-filled with garbage.
  std::vector<float> nchw(static_cast<std::size_t>(k_count * h * w), 7.f);
  std::vector<float> nhwc(nchw.size(), 7.f);
  std::vector<float> padded(static_cast<std::size_t>(k_count * h * 48), 7.f);
  const TensorView<float, 3> v_nchw(nchw.data(), {k_count, h, w});
  const TensorView<float, 3> v_nhwc = hwc_view(nhwc.data(), h, w, k_count);
  const TensorView<float, 3> v_pad(padded.data(), {k_count, h, w}, {h * 48, 48, 1});
  for (const TensorView<float, 3>* view : {&v_nchw, &v_nhwc, &v_pad}) {
    auto result = render_heatmaps(codec, kp, *view);
    REQUIRE(result);
    REQUIRE(result->size() == static_cast<std::size_t>(k_count));
    const double radius = static_cast<double>(codec.truncation * codec.sigma);
    for (int k = 0; k < k_count; ++k) {
      const Eigen::Vector2d c = codec.crop_to_heatmap(kp.col(k)).template cast<double>();
      double written_max = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const double want = oracle_value(c, static_cast<double>(codec.sigma), radius, x, y);
          REQUIRE(std::abs((*view)(k, y, x) - want) < tol<TestType>(1e-6, 2e-6));
          written_max = std::max(written_max, static_cast<double>((*view)(k, y, x)));
        }
      const bool on_map = c.x() >= -0.5 && c.x() <= w - 0.5 && c.y() >= -0.5 && c.y() <= h - 0.5;
      const double visibility = static_cast<double>((*result)[static_cast<std::size_t>(k)].visibility);
      if (on_map)
        REQUIRE(visibility == 1.0);
      else
        REQUIRE(visibility == Approx(written_max).margin(1e-6));
      REQUIRE(((*result)[static_cast<std::size_t>(k)].center_hm.template cast<double>() - c).norm() < 1e-4);
    }
    REQUIRE((*result)[0].visibility == 0);
  }
  // The padding between rows is never touched.
  for (int k = 0; k < k_count; ++k)
    for (int y = 0; y < h; ++y)
      for (int x = w; x < 48; ++x) REQUIRE(padded[static_cast<std::size_t>((k * h + y) * 48 + x)] == 7.f);
}

TEST_CASE("render_heatmaps: CenterNet peak on a pixel, exactly 1, with the offset", "[heatmap][render]") {
  HeatmapCodecF codec;
  Eigen::Matrix2Xf kp(2, 3);
  kp << 100.3f, 17.9f, 250.2f, 40.6f, 3.1f, 128.0f;
  std::vector<float> buf(3 * 64 * 64);
  const TensorView<float, 3> view(buf.data(), {3, 64, 64});
  HeatmapTargetOptions options;
  options.peak_on_pixel = true;
  auto result = render_heatmaps(codec, kp, view, options);
  REQUIRE(result);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2f exact = codec.crop_to_heatmap(kp.col(k));
    const auto& r = (*result)[static_cast<std::size_t>(k)];
    REQUIRE(r.center_hm.x() == std::round(exact.x()));
    REQUIRE(r.center_hm.y() == std::round(exact.y()));
    REQUIRE((r.center_hm + r.offset_hm - exact).norm() < 1e-6f);
    REQUIRE(view(k, static_cast<int>(r.center_hm.y()), static_cast<int>(r.center_hm.x())) == 1.0f);
    int ones = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) ones += view(k, y, x) == 1.0f;
    REQUIRE(ones == 1);  // exactly one focal-loss positive
  }
  // Without the option the sub-pixel centre gives no pixel equal to 1.
  REQUIRE(render_heatmaps(codec, kp, view));
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) REQUIRE(view(0, y, x) < 1.0f);
}

TEST_CASE("render_heatmaps: bad input is an error or an empty map, never a crash", "[heatmap][render]") {
  HeatmapCodecD codec;
  std::vector<float> buf(2 * 64 * 64, 3.f);
  const TensorView<float, 3> view(buf.data(), {2, 64, 64});
  Eigen::Matrix2Xd kp(2, 2);
  kp << std::numeric_limits<double>::quiet_NaN(), 10, 5, std::numeric_limits<double>::infinity();
  auto result = render_heatmaps(codec, kp, view);
  REQUIRE(result);
  for (const float v : buf) REQUIRE(v == 0.f);
  REQUIRE((*result)[0].visibility == 0);
  REQUIRE((*result)[1].visibility == 0);
  // Wrong keypoint count, wrong map size, bad codec, null view: errors, nothing written.
  std::fill(buf.begin(), buf.end(), 3.f);
  REQUIRE_FALSE(render_heatmaps(codec, Eigen::Matrix2Xd::Zero(2, 3), view));
  const TensorView<float, 3> wrong(buf.data(), {2, 32, 128});
  auto wrong_result = render_heatmaps(codec, kp, wrong);
  REQUIRE_FALSE(wrong_result);
  REQUIRE(wrong_result.error().message.find("64x64") != std::string::npos);
  HeatmapCodecD bad = codec;
  bad.sigma = 0;
  REQUIRE_FALSE(render_heatmaps(bad, kp, view));
  REQUIRE_FALSE(render_heatmaps(codec, kp, TensorView<float, 3>()));
  for (const float v : buf) REQUIRE(v == 3.f);
}

TEST_CASE("render_heatmaps: the batch form equals rendering each image", "[heatmap][render]") {
  HeatmapCodecD codec;
  const int n = 3, k_count = 4;
  std::mt19937 rng(11);
  const Eigen::Matrix2Xd kp = heatpose_test::random_heatmap_points(rng, n * k_count, -10, 266);
  std::vector<float> batch(static_cast<std::size_t>(n * k_count * 64 * 64));
  auto result = render_heatmaps(codec, kp, TensorView<float, 4>(batch.data(), {n, k_count, 64, 64}));
  REQUIRE(result);
  REQUIRE(result->size() == static_cast<std::size_t>(n * k_count));
  for (int i = 0; i < n; ++i) {
    std::vector<float> single(static_cast<std::size_t>(k_count * 64 * 64));
    auto one = render_heatmaps(codec, kp.middleCols(i * k_count, k_count),
                               TensorView<float, 3>(single.data(), {k_count, 64, 64}));
    REQUIRE(one);
    for (std::size_t e = 0; e < single.size(); ++e)
      REQUIRE(single[e] == batch[static_cast<std::size_t>(i) * single.size() + e]);
    for (int k = 0; k < k_count; ++k)
      REQUIRE((*one)[static_cast<std::size_t>(k)].visibility ==
              (*result)[static_cast<std::size_t>(i * k_count + k)].visibility);
  }
  REQUIRE_FALSE(render_heatmaps(codec, kp, TensorView<float, 4>(batch.data(), {n, k_count + 1, 64, 64})));
}

namespace {

// CenterNet's loss written out element by element (the independent oracle).
double centernet_loss(const std::vector<float>& pred, const std::vector<float>& gt, double alpha, double beta) {
  double pos = 0, neg = 0;
  int num_pos = 0;
  for (std::size_t i = 0; i < pred.size(); ++i) {
    const double p = std::min(std::max(static_cast<double>(pred[i]), 1e-4), 1 - 1e-4);
    const double y = gt[i];
    if (y == 1) {
      pos += std::log(p) * std::pow(1 - p, alpha);
      ++num_pos;
    } else {
      neg += std::log(1 - p) * std::pow(p, alpha) * std::pow(1 - y, beta);
    }
  }
  return num_pos == 0 ? -neg : -(pos + neg) / num_pos;
}

}  // namespace

TEST_CASE("focal_heatmap_loss: CenterNet's definition", "[heatmap][loss]") {
  // Two pixels by hand: a positive predicted 0.5 and a negative (y = 0.5) predicted 0.25.
  std::vector<float> pred = {0.5f, 0.25f};
  std::vector<float> gt = {1.0f, 0.5f};
  auto loss =
      focal_heatmap_loss(TensorView<const float, 1>(pred.data(), {2}), TensorView<const float, 1>(gt.data(), {2}));
  REQUIRE(loss);
  const double by_hand = -(0.25 * std::log(0.5) + std::pow(0.5, 4) * 0.0625 * std::log(0.75));
  REQUIRE(*loss == Approx(by_hand).epsilon(1e-12));

  // Rendered CenterNet targets against a noisy prediction, over [K, H, W], and fp16 pred.
  HeatmapCodecD codec;
  Eigen::Matrix2Xd kp(2, 3);
  kp << 50, 120.4, 200, 70, 33.3, 190;
  std::vector<float> target(3 * 64 * 64);
  HeatmapTargetOptions centernet;
  centernet.peak_on_pixel = true;
  REQUIRE(render_heatmaps(codec, kp, TensorView<float, 3>(target.data(), {3, 64, 64}), centernet));
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> prediction(target.size());
  for (std::size_t i = 0; i < target.size(); ++i) prediction[i] = 0.7f * target[i] + 0.3f * u(rng);
  const TensorView<const float, 3> pv(prediction.data(), {3, 64, 64}), tv(target.data(), {3, 64, 64});
  auto l = focal_heatmap_loss(pv, tv, 2.0, 4.0);
  REQUIRE(l);
  REQUIRE(*l == Approx(centernet_loss(prediction, target, 2, 4)).epsilon(1e-12));
  auto l3 = focal_heatmap_loss(pv, tv, 3.0, 2.0);
  REQUIRE(*l3 == Approx(centernet_loss(prediction, target, 3, 2)).epsilon(1e-12));
  // The loss's minimiser: 1 on the positives, 0 elsewhere, costs (almost) nothing; the
  // target itself is penalised (its tail is a negative) but less than the noisy prediction.
  std::vector<float> ideal(target.size());
  for (std::size_t i = 0; i < target.size(); ++i) ideal[i] = target[i] == 1.f ? 1.f : 0.f;
  auto best = focal_heatmap_loss(TensorView<const float, 3>(ideal.data(), {3, 64, 64}), tv);
  REQUIRE(best);
  REQUIRE(*best < 1e-6);
  auto as_target = focal_heatmap_loss(tv, tv);
  REQUIRE(as_target);
  REQUIRE(*best < *as_target);
  REQUIRE(*as_target < *l);
  const std::vector<std::uint16_t> half = heatpose_test::to_float16_bits(prediction);
  auto lh = focal_heatmap_loss(float16_view<3>(half.data(), {3, 64, 64}, {64 * 64, 64, 1}), tv);
  REQUIRE(lh);
  REQUIRE(*lh == Approx(*l).epsilon(1e-2));
  // No positives: the negative sum, undivided.
  std::vector<float> zeros(target.size(), 0.f);
  auto none = focal_heatmap_loss(pv, TensorView<const float, 3>(zeros.data(), {3, 64, 64}));
  REQUIRE(*none == Approx(centernet_loss(prediction, zeros, 2, 4)).epsilon(1e-12));
}

TEST_CASE("focal_heatmap_loss: bad input is an error", "[heatmap][loss]") {
  std::vector<float> a = {0.5f, 0.2f}, b = {1.f, 0.f}, c = {0.5f, 0.2f, 0.1f};
  const TensorView<const float, 1> va(a.data(), {2}), vb(b.data(), {2}), vc(c.data(), {3});
  REQUIRE_FALSE(focal_heatmap_loss(va, vc));
  REQUIRE_FALSE(focal_heatmap_loss(va, vb, -1.0));
  REQUIRE_FALSE(focal_heatmap_loss(va, vb, 2.0, 4.0, 0.7));
  a[1] = std::numeric_limits<float>::quiet_NaN();
  REQUIRE_FALSE(focal_heatmap_loss(va, vb));
  a[1] = 1.5f;
  REQUIRE_FALSE(focal_heatmap_loss(va, vb));
  a = {0.f, 0.2f};  // p = 0 at a positive, no clamp: infinite
  const TensorView<const float, 1> vz(a.data(), {2});
  auto inf = focal_heatmap_loss(vz, vb, 2.0, 4.0, 0.0);
  REQUIRE_FALSE(inf);
  REQUIRE(inf.error().code == ErrorCode::Degenerate);
  REQUIRE(focal_heatmap_loss(vz, vb));  // clamped like CenterNet's sigmoid: finite
  REQUIRE_FALSE(focal_heatmap_loss(TensorView<const float, 1>(), vb));
}

TEST_CASE("HeatmapCodec: encode, decode and the codec overloads use the codec's target and decoding",
          "[heatmap][codec]") {
  HeatmapCodecD codec;
  codec.target.peak_on_pixel = true;
  codec.decoding.refinement = Refinement::QuarterOffset;
  Eigen::Matrix2Xd kps(2, 6);
  kps << 20.3, 100.7, 200.1, 128.0, 50.5, 230.9,  //
      40.2, 60.6, 100.4, 128.0, 220.5, 10.1;
  // N = 2 images of K = 3: one rank-generic call each way, and the grid functions with
  // explicit options as oracle.
  std::vector<float> a(2 * 3 * 64 * 64), b(a.size()), c(a.size());
  const TensorView<float, 4> va(a.data(), {2, 3, 64, 64}), vb(b.data(), {2, 3, 64, 64}), vc(c.data(), {2, 3, 64, 64});
  REQUIRE(codec.encode(kps, va));
  REQUIRE(render_heatmaps(codec.grid(), kps, vb, codec.target, nullptr));
  CHECK(a == b);
  REQUIRE(render_heatmaps(codec, kps, vc));  // the codec overload draws with codec.target
  CHECK(a == c);
  std::vector<float> plain(a.size());
  REQUIRE(render_heatmaps(codec.grid(), kps, TensorView<float, 4>(plain.data(), {2, 3, 64, 64})));
  CHECK(plain != a);  // ... which is not the default (sub-pixel) style
  const TensorView<const float, 4> maps(a.data(), {2, 3, 64, 64});
  const auto decoded = codec.decode(maps);
  REQUIRE(decoded);
  const auto oracle = decode_heatmaps(codec.grid(), maps, codec.decoding);
  REQUIRE(oracle);
  const auto overload = decode_heatmaps(codec, maps);  // reads with codec.decoding
  REQUIRE(overload);
  DecodeOptionsD strict;
  strict.min_score = 2;                                                // above every peak
  const auto explicit_options = decode_heatmaps(codec, maps, strict);  // explicit options win
  REQUIRE(explicit_options);
  REQUIRE(decoded->size() == 6);
  for (std::size_t k = 0; k < 6; ++k) {
    CHECK((*decoded)[k].xy == (*oracle)[k].xy);
    CHECK((*overload)[k].xy == (*oracle)[k].xy);
    CHECK((*oracle)[k].valid);
    CHECK_FALSE((*explicit_options)[k].valid);
    // A peak-on-pixel target sits on the nearest heatmap pixel and is symmetric there, so the
    // quarter offset adds nothing: within half a heatmap px (2 crop px) per axis.
    const Eigen::Vector2d err = (*decoded)[k].xy - kps.col(static_cast<Eigen::Index>(k));
    CHECK(std::abs(err.x()) <= 2.0 + 1e-9);
    CHECK(std::abs(err.y()) <= 2.0 + 1e-9);
  }
  // The rank-3 form of the same maps is the batch form's first image.
  const auto first = codec.decode(TensorView<const float, 3>(a.data(), {3, 64, 64}));
  REQUIRE(first);
  for (std::size_t k = 0; k < 3; ++k) CHECK((*first)[k].xy == (*decoded)[k].xy);
  // To image px through a crop: the codec overload equals the grid call with codec.decoding.
  const auto crop = CropTransformD::from_box({10, 20, 128, 128});
  REQUIRE(crop);
  const TensorView<const float, 3> one(a.data(), {3, 64, 64});
  const auto in_image = decode_heatmaps_to_image(codec, one, *crop);
  const auto in_image_oracle = decode_heatmaps_to_image(codec.grid(), one, *crop, codec.decoding);
  REQUIRE(in_image);
  REQUIRE(in_image_oracle);
  for (std::size_t k = 0; k < 3; ++k) CHECK((*in_image)[k].xy == (*in_image_oracle)[k].xy);
  // Null output storage is an error in every build.
  const Status s = codec.decode(TensorView<const float, 3>(a.data(), {3, 64, 64}), nullptr);
  REQUIRE_FALSE(s);
  CHECK(s.error().message.find("null") != std::string::npos);
  // validate() checks the decoding options too, naming them.
  codec.decoding.min_score = std::numeric_limits<double>::quiet_NaN();
  const Status bad = codec.validate();
  REQUIRE_FALSE(bad);
  CHECK(bad.error().message.find("HeatmapCodec.decoding") != std::string::npos);
  CHECK(codec.grid().validate());
}

TEST_CASE("decoder_mismatch: the target style's rule, then the codec's record", "[heatmap][codec]") {
  // Truth table, written out: peak-on-pixel targets match argmax and GaussianFit (the fit
  // that ignores a blob's cut side), not the refinements that read an uncut symmetric blob;
  // sub-pixel Gaussian targets match every refinement but argmax; the codec's record decides
  // among those.
  const Refinement all[] = {Refinement::Argmax, Refinement::QuarterOffset, Refinement::Dark, Refinement::SoftArgmax,
                            Refinement::GaussianFit};
  const bool matches_pixel_peaks[] = {true, false, false, false, true};
  HeatmapTargetOptions pixel, subpixel;
  pixel.peak_on_pixel = true;
  for (int i = 0; i < 5; ++i) {
    const Refinement r = all[i];
    const bool is_argmax = r == Refinement::Argmax;
    CHECK(decoder_mismatch(pixel, r) ==
          (matches_pixel_peaks[i] ? DecoderMismatch::None : DecoderMismatch::UncutBlobOnPixelPeaks));
    CHECK(decoder_mismatch(subpixel, r) == (is_argmax ? DecoderMismatch::ArgmaxOnSubpixel : DecoderMismatch::None));
  }
  HeatmapCodecF codec;  // sub-pixel targets, DARK recorded: the defaults agree
  CHECK(decoder_mismatch(codec, codec.decoding.refinement) == DecoderMismatch::None);
  CHECK(decoder_mismatch(codec, Refinement::GaussianFit) == DecoderMismatch::NotRecorded);
  CHECK(decoder_mismatch(codec, Refinement::Argmax) == DecoderMismatch::ArgmaxOnSubpixel);
  codec.decoding.refinement = Refinement::GaussianFit;  // a network measured best with GaussianFit
  CHECK(decoder_mismatch(codec, Refinement::GaussianFit) == DecoderMismatch::None);
  CHECK(decoder_mismatch(codec, Refinement::Dark) == DecoderMismatch::NotRecorded);
  codec.target.peak_on_pixel = true;  // GaussianFit recorded on peak-on-pixel targets (the shipped network)
  CHECK(decoder_mismatch(codec, Refinement::GaussianFit) == DecoderMismatch::None);
  CHECK(decoder_mismatch(codec, Refinement::Argmax) == DecoderMismatch::NotRecorded);
  CHECK(decoder_mismatch(codec, Refinement::Dark) == DecoderMismatch::UncutBlobOnPixelPeaks);
  codec.decoding.refinement = Refinement::SoftArgmax;  // a record against the rule is reported for itself too
  CHECK(decoder_mismatch(codec, codec.decoding.refinement) == DecoderMismatch::UncutBlobOnPixelPeaks);
  codec.decoding.refinement = Refinement::Argmax;
  CHECK(decoder_mismatch(codec, Refinement::Argmax) == DecoderMismatch::None);
  CHECK(decoder_mismatch(codec, Refinement::GaussianFit) == DecoderMismatch::NotRecorded);
  CHECK(decoder_mismatch(codec, Refinement::Dark) == DecoderMismatch::UncutBlobOnPixelPeaks);
  for (const DecoderMismatch m : {DecoderMismatch::None, DecoderMismatch::UncutBlobOnPixelPeaks,
                                  DecoderMismatch::ArgmaxOnSubpixel, DecoderMismatch::NotRecorded})
    CHECK(std::string(to_string(m)) != "unknown");
  static_assert(decoder_mismatch(HeatmapTargetOptions{}, Refinement::Dark) == DecoderMismatch::None);
}
