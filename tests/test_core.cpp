// Core types: version, assertions, Expected, Pose, PinholeCamera, CropTransform,
// TensorView, half precision, DLPack adapter.
#include <catch2/catch.hpp>

#include <heatpose/heatpose.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/fake_dlpack.hpp"
#include "support/test_support.hpp"

using namespace heatpose;
using heatpose_test::tol;

namespace {

struct AssertionFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};
void throwing_handler(const char* expression, const char* message, const char*, int) {
  throw AssertionFailure(std::string(expression) + ": " + message);
}
struct ScopedThrowingHandler {
  AssertHandler previous = set_assert_handler(&throwing_handler);
  ~ScopedThrowingHandler() { set_assert_handler(previous); }
};

}  // namespace

TEST_CASE("version: numbers and string agree", "[core][version]") {
  const Version v = version();
  REQUIRE(v.major == HEATPOSE_VERSION_MAJOR);
  REQUIRE(v.minor == HEATPOSE_VERSION_MINOR);
  REQUIRE(v.patch == HEATPOSE_VERSION_PATCH);
  const std::string expected = std::to_string(v.major) + "." + std::to_string(v.minor) + "." + std::to_string(v.patch);
  REQUIRE(expected == version_string());
  REQUIRE(HEATPOSE_VERSION == v.major * 10000 + v.minor * 100 + v.patch);
}

TEST_CASE("HEATPOSE_ASSERT calls the installed handler", "[core][assert]") {
  ScopedThrowingHandler guard;
  REQUIRE_NOTHROW(HEATPOSE_ASSERT(1 + 1 == 2, "arithmetic"));
  REQUIRE_THROWS_WITH(HEATPOSE_ASSERT(1 + 1 == 3, "arithmetic is broken"), Catch::Contains("arithmetic is broken"));
  // Out-of-range element access is caught before the read.
  std::vector<float> data(6, 0.f);
  TensorView<float, 2> view(data.data(), {2, 3});
  REQUIRE_THROWS_AS(view(2, 0), AssertionFailure);
  REQUIRE_THROWS_AS(view(0, -1), AssertionFailure);
  REQUIRE_THROWS_AS(view.extent(2), AssertionFailure);
  // Value access on an error.
  Expected<int> failed(ErrorCode::Degenerate, "collinear");
  REQUIRE_THROWS_AS(*failed, AssertionFailure);
}

TEST_CASE("set_assert_handler(nullptr) restores the default and returns the previous", "[core][assert]") {
  const AssertHandler original = set_assert_handler(&throwing_handler);
  REQUIRE(set_assert_handler(nullptr) == &throwing_handler);
  REQUIRE(set_assert_handler(original) != &throwing_handler);
}

TEST_CASE("Expected and Status", "[core][expected]") {
  Expected<std::string> ok(std::string("pose"));
  REQUIRE(ok);
  REQUIRE(ok.has_value());
  REQUIRE(*ok == "pose");
  REQUIRE(ok->size() == 4);
  Expected<std::string> bad(ErrorCode::NoConsensus, "only 3 inliers");
  REQUIRE_FALSE(bad);
  REQUIRE(bad.error().code == ErrorCode::NoConsensus);
  REQUIRE(bad.error().message == "only 3 inliers");
  REQUIRE(bad.value_or("fallback") == "fallback");
  REQUIRE(std::string(to_string(ErrorCode::ParseError)) == "parse error");
  Status s;
  REQUIRE(s);
  Status f(ErrorCode::IoError, "cannot open x.ply");
  REQUIRE_FALSE(f);
  REQUIRE(f.error().message == "cannot open x.ply");
}

TEMPLATE_TEST_CASE("Pose: default identity, apply, inverse, compose", "[core][pose]", float, double) {
  using P = Pose<TestType>;
  using V3 = Eigen::Matrix<TestType, 3, 1>;
  std::mt19937 rng(7);
  const P identity;
  REQUIRE(identity.R == Eigen::Matrix<TestType, 3, 3>::Identity());
  REQUIRE(identity.t == V3::Zero());

  const P a = heatpose_test::random_pose<TestType>(rng);
  const P b = heatpose_test::random_pose<TestType>(rng);
  const auto pts = heatpose_test::random_points<TestType>(rng, 20);
  const TestType eps = TestType(tol<TestType>(1e-9, 2e-3));  // mm at ~1 m

  // apply == R p + t, column by column.
  const auto moved = a.apply(pts);
  for (Eigen::Index i = 0; i < pts.cols(); ++i) REQUIRE((moved.col(i) - (a.R * pts.col(i) + a.t)).norm() <= eps);
  // (a * b)(p) == a(b(p)).
  const auto ab = (a * b).apply(pts);
  const auto a_b = a.apply(b.apply(pts));
  REQUIRE((ab - a_b).cwiseAbs().maxCoeff() <= eps);
  // a^-1 * a == identity.
  const P round = a.inverse() * a;
  REQUIRE((round.R - Eigen::Matrix<TestType, 3, 3>::Identity()).cwiseAbs().maxCoeff() <=
          TestType(tol<TestType>(1e-12, 1e-5)));
  REQUIRE(round.t.norm() <= eps);
  REQUIRE((a.inverse().apply(moved) - pts).cwiseAbs().maxCoeff() <= eps);
  // Single-point operator* agrees with apply.
  REQUIRE(((a * V3(pts.col(0))) - moved.col(0)).norm() <= eps);
}

TEMPLATE_TEST_CASE("Pose: 4x4, axis-angle and quaternion round trips", "[core][pose]", float, double) {
  using P = Pose<TestType>;
  using V3 = Eigen::Matrix<TestType, 3, 1>;
  using M4 = Eigen::Matrix<TestType, 4, 4>;
  std::mt19937 rng(11);
  const TestType eps = TestType(tol<TestType>(1e-12, 2e-6));
  for (int trial = 0; trial < 50; ++trial) {
    const P pose = heatpose_test::random_pose<TestType>(rng);
    const auto back = P::from_matrix(pose.matrix());
    REQUIRE(back);
    REQUIRE((back->R - pose.R).cwiseAbs().maxCoeff() <= eps);
    REQUIRE(back->t == pose.t);
    const P from_aa = P::from_axis_angle(pose.axis_angle(), pose.t);
    REQUIRE((from_aa.R - pose.R).cwiseAbs().maxCoeff() <= TestType(tol<TestType>(1e-9, 1e-4)));
    const P from_q = P::from_quaternion(pose.quaternion(), pose.t);
    REQUIRE((from_q.R - pose.R).cwiseAbs().maxCoeff() <= TestType(tol<TestType>(1e-12, 1e-5)));
  }
  // Axis-angle against Eigen's AngleAxis, a rotation of 90 degrees about z.
  const TestType half_pi = TestType(1.5707963267948966);
  const P rz = P::from_axis_angle(V3(0, 0, half_pi));
  REQUIRE((rz * V3(1, 0, 0) - V3(0, 1, 0)).norm() <= TestType(tol<TestType>(1e-12, 1e-6)));
  // Zero and tiny angles: identity and orthonormal.
  REQUIRE(P::from_axis_angle(V3::Zero()).R == Eigen::Matrix<TestType, 3, 3>::Identity());
  const P tiny = P::from_axis_angle(V3(TestType(1e-9), TestType(-2e-9), TestType(3e-9)));
  REQUIRE((tiny.R.transpose() * tiny.R - Eigen::Matrix<TestType, 3, 3>::Identity()).cwiseAbs().maxCoeff() <=
          TestType(tol<TestType>(1e-15, 1e-7)));
  // Unnormalised quaternion is normalised.
  const P q2 = P::from_quaternion(Eigen::Quaternion<TestType>(2, 0, 0, 0));
  REQUIRE((q2.R - Eigen::Matrix<TestType, 3, 3>::Identity()).cwiseAbs().maxCoeff() <= TestType(1e-6));

  SECTION("from_matrix rejects what is not a rigid transform") {
    M4 m = P().matrix();
    m(0, 1) = TestType(0.5);
    REQUIRE_FALSE(P::from_matrix(m));
    m = P().matrix();
    m(3, 0) = 1;
    REQUIRE_FALSE(P::from_matrix(m));
    m = P().matrix();
    m(0, 3) = std::numeric_limits<TestType>::quiet_NaN();
    const auto nan_result = P::from_matrix(m);
    REQUIRE_FALSE(nan_result);
    REQUIRE_THAT(nan_result.error().message, Catch::Contains("non-finite"));
    m = P().matrix();
    m(2, 2) = -1;  // reflection: orthonormal but det = -1
    REQUIRE_FALSE(P::from_matrix(m));
  }
  SECTION("normalize repairs drift") {
    P p = heatpose_test::random_pose<TestType>(rng);
    p.R(0, 0) += TestType(1e-3);
    p.normalize();
    REQUIRE((p.R.transpose() * p.R - Eigen::Matrix<TestType, 3, 3>::Identity()).cwiseAbs().maxCoeff() <=
            TestType(tol<TestType>(1e-12, 1e-5)));
    REQUIRE(p.R.determinant() > 0);
  }
}

TEMPLATE_TEST_CASE("PinholeCamera: projection, unprojection, K, validation", "[core][camera]", float, double) {
  using Cam = PinholeCamera<TestType>;
  using V2 = Eigen::Matrix<TestType, 2, 1>;
  using V3 = Eigen::Matrix<TestType, 3, 1>;
  const Cam cam = linemod_camera<TestType>();
  REQUIRE(cam.validate());
  Eigen::Matrix<TestType, 3, Eigen::Dynamic> p(3, 3);
  p << 10, -40, 0, 20, 5, 0, 800, 1000, -5;
  const auto uv = cam.project(p);
  REQUIRE(uv.cols() == 3);
  REQUIRE(uv(0, 0) == Approx(cam.fx * TestType(10) / TestType(800) + cam.cx).epsilon(1e-6));
  REQUIRE(uv(1, 1) == Approx(cam.fy * TestType(5) / TestType(1000) + cam.cy).epsilon(1e-6));
  const auto front = cam.in_front(p);
  REQUIRE(front(0));
  REQUIRE(front(1));
  REQUIRE_FALSE(front(2));
  // unproject(project(p), z) == p
  const V3 q = cam.unproject(cam.project(V3(p.col(1))), p(2, 1));
  REQUIRE((q - p.col(1)).norm() <= TestType(tol<TestType>(1e-9, 1e-3)));
  // K reproduces the projection.
  const V3 h = cam.K() * V3(p.col(0));
  REQUIRE((V2(h.x() / h.z(), h.y() / h.z()) - uv.col(0)).norm() <= TestType(tol<TestType>(1e-9, 1e-3)));
  REQUIRE(Cam::from_K(cam.K()).fx == cam.fx);
  // The principal point projects the optical axis.
  REQUIRE((cam.project(V3(0, 0, 1)) - V2(cam.cx, cam.cy)).norm() == 0);

  SECTION("bad intrinsics are rejected") {
    const TestType nan = std::numeric_limits<TestType>::quiet_NaN();
    const TestType inf = std::numeric_limits<TestType>::infinity();
    REQUIRE_FALSE(Cam{0, 500, 320, 240}.validate());
    REQUIRE_FALSE(Cam{500, -1, 320, 240}.validate());
    REQUIRE_FALSE(Cam{nan, 500, 320, 240}.validate());
    REQUIRE_FALSE(Cam{500, 500, inf, 240}.validate());
    REQUIRE_FALSE(Cam{500, 500, 320, nan}.is_valid());
    const Status zero_focal = Cam{0, 500, 320, 240}.validate();
    REQUIRE_THAT(zero_focal.error().message, Catch::Contains("positive"));
  }
}

TEMPLATE_TEST_CASE("CropTransform: exact image <-> crop maps and the crop camera", "[core][crop]", float, double) {
  using Crop = CropTransform<TestType>;
  using V2 = Eigen::Matrix<TestType, 2, 1>;
  using V3 = Eigen::Matrix<TestType, 3, 1>;
  const Box<TestType> box{TestType(300.25), TestType(200.5), TestType(80), TestType(120)};
  CropOptions<TestType> options;
  options.padding = TestType(1.25);
  const auto crop = Crop::from_box(box, options);
  REQUIRE(crop);
  // Square region: side = max(w, h) * padding, centred on the box centre.
  const Box<TestType> region = crop->region();
  REQUIRE(region.w == Approx(150.0));
  REQUIRE(region.h == Approx(150.0));
  REQUIRE(region.center_x() == Approx(box.center_x()));
  REQUIRE(region.center_y() == Approx(box.center_y()));
  REQUIRE(crop->scale_x() == crop->scale_y());
  // The region's outer edges map to the crop's outer edges: -0.5 and 255.5.
  const V2 tl = crop->image_to_crop(V2(region.x, region.y));
  const V2 br = crop->image_to_crop(V2(region.x + region.w, region.y + region.h));
  REQUIRE(tl.x() == Approx(-0.5).margin(1e-4));
  REQUIRE(tl.y() == Approx(-0.5).margin(1e-4));
  REQUIRE(br.x() == Approx(255.5).epsilon(1e-5));
  REQUIRE(br.y() == Approx(255.5).epsilon(1e-5));
  // The box centre is the crop centre (127.5, 127.5).
  const V2 c = crop->image_to_crop(V2(box.center_x(), box.center_y()));
  REQUIRE(c.x() == Approx(127.5).epsilon(1e-6));
  // Round trip image -> crop -> image.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-50, 700);
  Eigen::Matrix<TestType, 2, Eigen::Dynamic> pts(2, 200);
  for (Eigen::Index i = 0; i < pts.cols(); ++i) pts.col(i) = V2(TestType(u(rng)), TestType(u(rng)));
  const auto back = crop->crop_to_image(crop->image_to_crop(pts));
  REQUIRE((back - pts).cwiseAbs().maxCoeff() <= TestType(tol<TestType>(1e-9, 1e-3)));
  // Projecting with the crop camera == mapping the image projection into the crop.
  const auto cam = linemod_camera<TestType>();
  const auto crop_cam = crop->crop_camera(cam);
  for (int i = 0; i < 20; ++i) {
    const V3 p(TestType(u(rng) / 10), TestType(u(rng) / 10), TestType(700 + u(rng)));
    REQUIRE((crop_cam.project(p) - crop->image_to_crop(cam.project(p))).norm() <= TestType(tol<TestType>(1e-9, 1e-2)));
  }
  // Covariance: isotropic 1 crop px^2 -> (1/s)^2 image px^2.
  const auto cov = crop->crop_to_image_covariance(Eigen::Matrix<TestType, 2, 2>::Identity());
  REQUIRE(cov(0, 0) == Approx(1.0 / (crop->scale_x() * crop->scale_x())));
  REQUIRE(cov(0, 1) == 0);

  SECTION("stretch keeps the box's aspect in the map") {
    CropOptions<TestType> stretch;
    stretch.aspect = CropAspect::Stretch;
    stretch.output_width = 128;
    stretch.output_height = 64;
    const auto s = Crop::from_box(box, stretch);
    REQUIRE(s);
    REQUIRE(s->scale_x() == Approx(128.0 / 80.0));
    REQUIRE(s->scale_y() == Approx(64.0 / 120.0));
    const V2 corner = s->image_to_crop(V2(box.x, box.y));
    REQUIRE(corner.x() == Approx(-0.5).margin(1e-4));
  }
  SECTION("keep-aspect with a non-square output") {
    CropOptions<TestType> wide;
    wide.output_width = 192;
    wide.output_height = 256;
    const auto s = Crop::from_box(box, wide);
    REQUIRE(s);
    REQUIRE(s->scale_x() == Approx(s->scale_y()));
    REQUIRE(s->region().h == Approx(120.0));  // h limits: w' = 120 * 192/256 = 90 >= 80
  }
  SECTION("pixel-corner boxes are shifted by half a pixel") {
    CropOptions<TestType> corner = options;
    corner.origin = BoxOrigin::PixelCorner;
    const auto s = Crop::from_box(box, corner);
    REQUIRE(s);
    REQUIRE(s->left() == Approx(crop->left() - 0.5));
    REQUIRE(s->top() == Approx(crop->top() - 0.5));
  }
  SECTION("bad boxes are errors") {
    const TestType nan = std::numeric_limits<TestType>::quiet_NaN();
    REQUIRE_FALSE(Crop::from_box({0, 0, 0, 10}));
    REQUIRE_FALSE(Crop::from_box({0, 0, 10, -1}));
    REQUIRE_FALSE(Crop::from_box({nan, 0, 10, 10}));
    CropOptions<TestType> bad;
    bad.padding = 0;
    REQUIRE_FALSE(Crop::from_box(box, bad));
    bad = CropOptions<TestType>();
    bad.output_width = 0;
    REQUIRE_FALSE(Crop::from_box(box, bad));
    REQUIRE_THAT(Crop::from_box({0, 0, 0, 10}).error().message, Catch::Contains("zero"));
  }
  SECTION("default transform is the identity") {
    const Crop id;
    REQUIRE((id.image_to_crop(V2(3, 4)) - V2(3, 4)).norm() == 0);
  }
}

TEST_CASE("CropTransform round trip within 1e-9 in double", "[core][crop]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-100, 700), size(1, 400), pad(1, 2);
  for (int trial = 0; trial < 100; ++trial) {
    CropOptions<double> options;
    options.padding = pad(rng);
    const auto crop = CropTransformD::from_box({pos(rng), pos(rng), size(rng), size(rng)}, options);
    REQUIRE(crop);
    const Eigen::Vector2d p(pos(rng), pos(rng));
    REQUIRE((crop->crop_to_image(crop->image_to_crop(p)) - p).norm() < 1e-9);
  }
}

TEST_CASE("TensorView: row-major, strided, sub-views, factories", "[core][tensor]") {
  std::vector<float> nchw(2 * 3 * 4 * 5);
  for (std::size_t i = 0; i < nchw.size(); ++i) nchw[i] = static_cast<float>(i);
  const TensorView<float, 4> v(nchw.data(), {2, 3, 4, 5});
  REQUIRE(v.stride(0) == 60);
  REQUIRE(v.stride(1) == 20);
  REQUIRE(v.stride(2) == 5);
  REQUIRE(v.stride(3) == 1);
  REQUIRE(v.size() == 120);
  REQUIRE(v.is_contiguous());
  REQUIRE(v(1, 2, 3, 4) == 119.f);
  REQUIRE(v(1, 0, 2, 1) == 60.f + 10.f + 1.f);
  // Sub-views over the leading index.
  const TensorView<float, 3> k = v[1];
  REQUIRE(k.extent(0) == 3);
  REQUIRE(k(2, 3, 4) == 119.f);
  const TensorView<float, 2> hw = k[2];
  REQUIRE(hw(3, 4) == 119.f);
  REQUIRE(v.subview(0).subview(0)(0, 0) == 0.f);
  // Writable through a non-const view, readable through a const one.
  v(0, 0, 0, 0) = -1.f;
  const TensorView<const float, 4> cv = v;
  REQUIRE(cv(0, 0, 0, 0) == -1.f);

  // The same logical tensor stored NHWC reads identically.
  std::vector<float> nhwc(nchw.size());
  for (int n = 0; n < 2; ++n)
    for (int c = 0; c < 3; ++c)
      for (int h = 0; h < 4; ++h)
        for (int w = 0; w < 5; ++w) nhwc[static_cast<std::size_t>(((n * 4 + h) * 5 + w) * 3 + c)] = v(n, c, h, w);
  const auto channels_last = nhwc_view(nhwc.data(), 2, 4, 5, 3);
  REQUIRE_FALSE(channels_last.is_contiguous());
  for (int n = 0; n < 2; ++n)
    for (int c = 0; c < 3; ++c)
      for (int h = 0; h < 4; ++h)
        for (int w = 0; w < 5; ++w) REQUIRE(channels_last(n, c, h, w) == v(n, c, h, w));
  const auto hwc = hwc_view(nhwc.data(), 4, 5, 3);
  REQUIRE(hwc(2, 3, 4) == v(0, 2, 3, 4));
  REQUIRE(chw_view(nchw.data(), 3, 4, 5)(1, 1, 1) == v(0, 1, 1, 1));
  REQUIRE(nchw_view(nchw.data(), 2, 3, 4, 5)(1, 1, 1, 1) == v(1, 1, 1, 1));

  // Padded rows: a 4x5 image stored with a row pitch of 8.
  std::vector<float> padded(4 * 8, 99.f);
  for (int h = 0; h < 4; ++h)
    for (int w = 0; w < 5; ++w) padded[static_cast<std::size_t>(h * 8 + w)] = v(0, 0, h, w);
  const TensorView<const float, 2> pv(padded.data(), {4, 5}, {8, 1});
  for (int h = 0; h < 4; ++h)
    for (int w = 0; w < 5; ++w) REQUIRE(pv(h, w) == v(0, 0, h, w));
}

TEST_CASE("TensorView validation: null, empty, negative, wrong extents", "[core][tensor]") {
  float x = 0;
  REQUIRE(validate_view(TensorView<float, 3>(&x, {1, 1, 1})));
  const Status null_view = validate_view(TensorView<float, 3>(nullptr, {1, 2, 3}), "heatmaps");
  REQUIRE_FALSE(null_view);
  REQUIRE_THAT(null_view.error().message, Catch::Contains("heatmaps") && Catch::Contains("null"));
  REQUIRE_FALSE(validate_view(TensorView<float, 3>(&x, {1, 0, 3})));
  REQUIRE_FALSE(validate_view(TensorView<float, 3>(&x, {1, -2, 3})));
  REQUIRE_FALSE(validate_view(TensorView<float, 3>()));
  REQUIRE(TensorView<float, 3>(&x, {1, -2, 3}).size() == 0);
  const Status wrong = validate_view(TensorView<float, 3>(&x, {1, 1, 1}), {50, -1, -1}, "heatmaps");
  REQUIRE_FALSE(wrong);
  REQUIRE_THAT(wrong.error().message, Catch::Contains("expected 50"));
  REQUIRE(validate_view(TensorView<float, 3>(&x, {1, 1, 1}), {1, -1, 1}));
}

TEST_CASE("Float16: exact conversion of all 65536 values and round trip", "[core][half]") {
  for (std::uint32_t bits = 0; bits <= 0xFFFFu; ++bits) {
    const Float16 h{static_cast<std::uint16_t>(bits)};
    const float f = to_float(h);
    const std::uint32_t sign = bits >> 15, exponent = (bits >> 10) & 0x1F, mantissa = bits & 0x3FF;
    // Independent oracle: the binary16 definition evaluated in double.
    double expected;
    if (exponent == 0x1F) {
      expected = mantissa ? std::numeric_limits<double>::quiet_NaN() : std::numeric_limits<double>::infinity();
    } else if (exponent == 0) {
      expected = std::ldexp(static_cast<double>(mantissa), -24);
    } else {
      expected = std::ldexp(1.0 + static_cast<double>(mantissa) / 1024.0, static_cast<int>(exponent) - 15);
    }
    if (sign) expected = -expected;
    if (std::isnan(expected)) {
      REQUIRE(std::isnan(f));
      REQUIRE(std::isnan(to_float(to_float16(f))));
      continue;
    }
    REQUIRE(static_cast<double>(f) == expected);
    REQUIRE(std::signbit(f) == (sign != 0));
    REQUIRE(to_float16(f).bits == bits);
  }
}

namespace {
// The textbook branchy binary16 -> float (core's reader before it went branch-free), kept
// as an oracle for the bits, NaN payloads included.
float branchy_half_to_float(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exponent = (h >> 10) & 0x1Fu;
  std::uint32_t mantissa = h & 0x3FFu;
  std::uint32_t bits;
  if (exponent == 0x1Fu) {
    bits = sign | 0x7F800000u | (mantissa << 13);
  } else if (exponent != 0) {
    bits = sign | ((exponent + 112u) << 23) | (mantissa << 13);
  } else if (mantissa == 0) {
    bits = sign;
  } else {
    std::uint32_t e = 113u;
    while ((mantissa & 0x400u) == 0) {
      mantissa <<= 1;
      --e;
    }
    bits = sign | (e << 23) | ((mantissa & 0x3FFu) << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}
}  // namespace

TEST_CASE("Float16: to_float and load_as_float equal the branchy conversion bit for bit (all 65536)", "[core][half]") {
  int mismatches = 0;
  for (std::uint32_t bits = 0; bits <= 0xFFFFu; ++bits) {
    const Float16 h{static_cast<std::uint16_t>(bits)};
    const float want = branchy_half_to_float(h.bits);
    for (const float got : {to_float(h), load_as_float(h)}) {
      std::uint32_t want_bits, got_bits;
      std::memcpy(&want_bits, &want, 4);
      std::memcpy(&got_bits, &got, 4);
      mismatches += want_bits != got_bits;
    }
  }
  REQUIRE(mismatches == 0);
}

TEST_CASE("Float16: rounding from float is nearest-even (brute-force oracle)", "[core][half]") {
  // All finite non-negative binary16 values, ascending.
  std::vector<double> values;
  for (std::uint32_t bits = 0; bits < 0x7C00u; ++bits)
    values.push_back(static_cast<double>(to_float(Float16{static_cast<std::uint16_t>(bits)})));
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> logmag(-26, 16.5);
  for (int trial = 0; trial < 20000; ++trial) {
    const float f = static_cast<float>(std::pow(2.0, logmag(rng)));
    const double x = static_cast<double>(f);
    const std::uint16_t got = to_float16(f).bits;
    if (x >= 65520.0) {
      REQUIRE(got == 0x7C00u);
      continue;
    }
    const auto it = std::lower_bound(values.begin(), values.end(), x);
    std::size_t hi = static_cast<std::size_t>(it - values.begin());
    if (hi >= values.size()) hi = values.size() - 1;
    const std::size_t lo = hi > 0 ? hi - 1 : 0;
    std::size_t best = (std::abs(values[lo] - x) <= std::abs(values[hi] - x)) ? lo : hi;
    if (std::abs(values[lo] - x) == std::abs(values[hi] - x)) best = (lo % 2 == 0) ? lo : hi;  // ties to even
    REQUIRE(got == best);
    REQUIRE(to_float16(-f).bits == (best | 0x8000u));
  }
  REQUIRE(to_float16(65504.f).bits == 0x7BFFu);
  REQUIRE(to_float16(1e9f).bits == 0x7C00u);
  REQUIRE(to_float16(-std::numeric_limits<float>::infinity()).bits == 0xFC00u);
}

TEST_CASE("BFloat16: exact conversion and nearest-even rounding", "[core][half]") {
  for (std::uint32_t bits = 0; bits <= 0xFFFFu; ++bits) {
    const BFloat16 b{static_cast<std::uint16_t>(bits)};
    const float f = to_float(b);
    std::uint32_t fbits;
    std::memcpy(&fbits, &f, 4);
    REQUIRE(fbits == (bits << 16));
    if (!std::isnan(f))
      REQUIRE(to_bfloat16(f).bits == bits);
    else
      REQUIRE(std::isnan(to_float(to_bfloat16(f))));
  }
  // 1 + 2^-8 is exactly halfway between 1 and 1 + 2^-7: ties to even (1.0).
  REQUIRE(to_bfloat16(1.0f + 1.0f / 256.0f).bits == 0x3F80u);
  REQUIRE(to_bfloat16(1.0f + 3.0f / 256.0f).bits == 0x3F82u);
  REQUIRE(load_as_float(BFloat16{0x3F80u}) == 1.0f);
}

TEST_CASE("float16_view reads 16-bit words as elements", "[core][half][tensor]") {
  std::vector<std::uint16_t> words = {to_float16(0.5f).bits, to_float16(-2.f).bits, to_float16(1.f / 3.f).bits, 0};
  const auto view = float16_view<2>(words.data(), {2, 2}, {2, 1});
  REQUIRE(load_as_float(view(0, 0)) == 0.5f);
  REQUIRE(load_as_float(view(0, 1)) == -2.f);
  REQUIRE(std::abs(load_as_float(view(1, 0)) - 1.f / 3.f) < 1e-3f);
  const auto bview = bfloat16_view<1>(words.data(), {4}, {1});
  REQUIRE(bview.extent(0) == 4);
}

using heatpose_test::FakeDLTensor;

TEST_CASE("view_from_dlpack: strides, byte offset and rejections", "[core][dlpack]") {
  std::vector<float> buffer(1 + 2 * 3 * 4);
  for (std::size_t i = 0; i < buffer.size(); ++i) buffer[i] = static_cast<float>(i);
  std::int64_t shape[3] = {2, 3, 4};
  FakeDLTensor t{buffer.data(), {1, 0}, 3, {2, 32, 1}, shape, nullptr, sizeof(float)};
  auto view = view_from_dlpack<float, 3>(t);
  REQUIRE(view);
  REQUIRE(view->stride(0) == 12);
  REQUIRE((*view)(0, 0, 0) == 1.f);  // byte_offset skips one float
  REQUIRE((*view)(1, 2, 3) == 24.f);
  // Explicit strides (a transposed view).
  std::int64_t strides[3] = {1, 8, 2};
  t.strides = strides;
  view = view_from_dlpack<float, 3>(t);
  REQUIRE(view);
  REQUIRE((*view)(1, 1, 1) == buffer[1 + 1 + 8 + 2]);
  t.strides = nullptr;

  FakeDLTensor bad = t;
  bad.device.device_type = 2;  // CUDA
  REQUIRE_THAT((view_from_dlpack<float, 3>(bad).error().message), Catch::Contains("host memory"));
  bad = t;
  bad.ndim = 4;
  REQUIRE_THAT((view_from_dlpack<float, 3>(bad).error().message), Catch::Contains("rank 4"));
  REQUIRE_FALSE(view_from_dlpack<Float16, 3>(t));  // dtype mismatch
  bad = t;
  bad.dtype.lanes = 4;
  REQUIRE_FALSE(view_from_dlpack<float, 3>(bad));
  bad = t;
  bad.data = nullptr;
  REQUIRE_FALSE(view_from_dlpack<float, 3>(bad));
  bad = t;
  bad.byte_offset = 2;
  REQUIRE_FALSE(view_from_dlpack<float, 3>(bad));
  std::int64_t zero_shape[3] = {2, 0, 4};
  bad = t;
  bad.shape = zero_shape;
  REQUIRE_FALSE(view_from_dlpack<float, 3>(bad));

  std::vector<std::uint16_t> halves(24, to_float16(0.25f).bits);
  FakeDLTensor h{halves.data(), {1, 0}, 3, {2, 16, 1}, shape, nullptr, 0};
  const auto hv = view_from_dlpack<Float16, 3>(h);
  REQUIRE(hv);
  REQUIRE(load_as_float((*hv)(1, 2, 3)) == 0.25f);
  h.dtype.code = 4;  // bfloat16
  REQUIRE(view_from_dlpack<BFloat16, 3>(h));
}

// ---- core/detail/linalg.hpp: the hand-written small decompositions, against Eigen's own
// (dynamic-size here, so this file pays for one instantiation of each).

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>

namespace {

template <int N>
Eigen::Matrix<double, N, N> random_symmetric(std::mt19937_64& rng, double spread) {
  // Q diag(lambda) Q^T with eigenvalues over `spread` decades (and some negative ones).
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd g(N, N);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) g(r, c) = u(rng);
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
  Eigen::VectorXd lambda(N);
  for (int i = 0; i < N; ++i) lambda(i) = (u(rng) < -0.6 ? -1.0 : 1.0) * std::pow(10.0, spread * (u(rng) + 1) / 2);
  const Eigen::MatrixXd a = q * lambda.asDiagonal() * q.transpose();
  return Eigen::Matrix<double, N, N>(0.5 * (a + a.transpose()));
}

template <int N>
void check_symmetric_eigen(std::mt19937_64& rng) {
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix<double, N, N> a = random_symmetric<N>(rng, trial % 2 ? 12.0 : 2.0);
    Eigen::Matrix<double, N, 1> values;
    Eigen::Matrix<double, N, N> vectors;
    REQUIRE(detail::linalg::symmetric_eigen(a, values, vectors));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> oracle{Eigen::MatrixXd(a)};
    const double scale = a.norm();
    for (int i = 0; i < N; ++i) CHECK(std::abs(values(i) - oracle.eigenvalues()(i)) <= 1e-13 * scale);
    for (int i = 0; i + 1 < N; ++i) CHECK(values(i) <= values(i + 1));
    CHECK((vectors.transpose() * vectors - Eigen::Matrix<double, N, N>::Identity()).norm() < 1e-13);
    CHECK((vectors * values.asDiagonal() * vectors.transpose() - a).norm() <= 1e-13 * scale);
  }
}

}  // namespace

TEST_CASE("linalg: Jacobi eigen-decomposition matches Eigen's solver (3, 4, 9, 12)", "[core][linalg]") {
  std::mt19937_64 rng(5);
  check_symmetric_eigen<3>(rng);
  check_symmetric_eigen<4>(rng);
  check_symmetric_eigen<9>(rng);
  check_symmetric_eigen<12>(rng);
  SECTION("exact special cases: diagonal, repeated, zero, rank one") {
    Eigen::Vector3d values;
    Eigen::Matrix3d vectors;
    REQUIRE(detail::linalg::symmetric_eigen(Eigen::Matrix3d(Eigen::Vector3d(3, -1, 2).asDiagonal()), values, vectors));
    CHECK(values == Eigen::Vector3d(-1, 2, 3));
    REQUIRE(detail::linalg::symmetric_eigen(Eigen::Matrix3d(Eigen::Matrix3d::Identity()), values, vectors));
    CHECK(values == Eigen::Vector3d(1, 1, 1));
    REQUIRE(detail::linalg::symmetric_eigen(Eigen::Matrix3d(Eigen::Matrix3d::Zero()), values, vectors));
    CHECK(values == Eigen::Vector3d::Zero());
    const Eigen::Vector3d d(1, 2, 3);
    REQUIRE(detail::linalg::symmetric_eigen(Eigen::Matrix3d(d * d.transpose()), values, vectors));
    CHECK(values(2) == Approx(14.0));
    CHECK(std::abs(values(0)) < 1e-14);
    CHECK(std::abs(values(1)) < 1e-14);
    CHECK(std::abs(std::abs(vectors.col(2).dot(d.normalized())) - 1.0) < 1e-14);
  }
  SECTION("non-finite input is refused, float works") {
    Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
    a(0, 1) = a(1, 0) = std::numeric_limits<double>::quiet_NaN();
    Eigen::Vector3d values;
    Eigen::Matrix3d vectors;
    CHECK_FALSE(detail::linalg::symmetric_eigen(a, values, vectors));
    Eigen::Matrix3f af;
    af << 2, 1, 0, 1, 2, 0, 0, 0, 5;
    Eigen::Vector3f vf;
    Eigen::Matrix3f ef;
    REQUIRE(detail::linalg::symmetric_eigen(af, vf, ef));
    CHECK(vf(0) == Approx(1.0f));
    CHECK(vf(1) == Approx(3.0f));
    CHECK(vf(2) == Approx(5.0f));
  }
}

TEST_CASE("linalg: 3x3 SVD and nearest rotation match Eigen's JacobiSVD", "[core][linalg]") {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    Eigen::Matrix3d h;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) h(r, c) = u(rng);
    if (trial % 5 == 1) h.col(2) = 0.3 * h.col(0) - 2.0 * h.col(1);  // rank 2 (planar moments)
    if (trial % 5 == 2) h = h.col(0) * h.row(1);                     // rank 1
    if (trial % 5 == 3) h *= 1e-150;                                 // tiny scale
    Eigen::Matrix3d uu, vv;
    Eigen::Vector3d sv;
    REQUIRE(detail::linalg::svd3(h, uu, sv, vv));
    const Eigen::JacobiSVD<Eigen::MatrixXd> oracle(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double scale = oracle.singularValues()(0);
    for (int i = 0; i < 3; ++i) CHECK(std::abs(sv(i) - oracle.singularValues()(i)) <= 1e-14 * scale);
    CHECK((uu.transpose() * uu - Eigen::Matrix3d::Identity()).norm() < 1e-13);
    CHECK((vv.transpose() * vv - Eigen::Matrix3d::Identity()).norm() < 1e-13);
    CHECK((uu * sv.asDiagonal() * vv.transpose() - h).norm() <= 1e-14 * scale);
    // Nearest rotation: a rotation, and no other rotation is closer (Eigen's SVD recipe).
    Eigen::Matrix3d r;
    REQUIRE(detail::linalg::nearest_rotation(h, r));
    CHECK((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-13);
    CHECK(r.determinant() == Approx(1.0));
    if (trial % 5 != 2) {  // unique when rank >= 2
      Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
      const Eigen::MatrixXd ou = oracle.matrixU(), ov = oracle.matrixV();
      if ((ou * ov.transpose()).determinant() < 0) d(2, 2) = -1;
      const Eigen::Matrix3d expected = ou * d * ov.transpose();
      CHECK((r - expected).norm() < 1e-10);
    }
  }
  Eigen::Matrix3d zero = Eigen::Matrix3d::Zero(), uu, vv;
  Eigen::Vector3d sv;
  REQUIRE(detail::linalg::svd3(zero, uu, sv, vv));
  CHECK(sv == Eigen::Vector3d::Zero());
  CHECK((uu.transpose() * uu - Eigen::Matrix3d::Identity()).norm() < 1e-14);
  zero(1, 1) = std::numeric_limits<double>::infinity();
  CHECK_FALSE(detail::linalg::svd3(zero, uu, sv, vv));
}

TEST_CASE("linalg: Cholesky, triangular inverse, 3x3 inverse and least squares", "[core][linalg]") {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix<double, 6, 6> g;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) g(r, c) = u(rng);
    const Eigen::Matrix<double, 6, 6> spd = g * g.transpose() + 1e-3 * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::Matrix<double, 6, 6> l = spd;
    REQUIRE(detail::linalg::cholesky(l));
    const Eigen::Matrix<double, 6, 6> lower = l.triangularView<Eigen::Lower>();
    CHECK((lower * lower.transpose() - spd).norm() < 1e-12 * spd.norm());
    Eigen::Matrix<double, 6, 1> b, x;
    for (int r = 0; r < 6; ++r) b(r) = u(rng);
    x = b;
    detail::linalg::cholesky_solve(l, x);
    CHECK((spd * x - b).norm() < 1e-9 * (1 + x.norm()));
    CHECK((detail::solver::lower_inverse(l) * lower - Eigen::Matrix<double, 6, 6>::Identity()).norm() < 1e-9);
    const Eigen::Matrix3d m3 = g.topLeftCorner<3, 3>();
    if (std::abs(m3.determinant()) > 1e-3) {
      CHECK(detail::linalg::det3(m3) == Approx(m3.determinant()).margin(1e-14));
      CHECK((detail::solver::inverse3(m3) * m3 - Eigen::Matrix3d::Identity()).norm() < 1e-10);
    }
    // Least squares: over-determined full rank (the normal equations' solution), and a
    // rank-deficient square system where both give a basic solution with the same residual.
    Eigen::Matrix<double, 6, 4> a64 = g.leftCols<4>();
    Eigen::Matrix<double, 4, 1> x4;
    CHECK(detail::solver::least_squares(a64, b, x4) == 4);
    const Eigen::VectorXd oracle = Eigen::MatrixXd(a64).colPivHouseholderQr().solve(Eigen::VectorXd(b));
    CHECK((x4 - oracle).norm() < 1e-10 * (1 + oracle.norm()));
    Eigen::Matrix<double, 6, 6> deficient = g;
    deficient.col(5) = deficient.col(0) + deficient.col(1);
    Eigen::Matrix<double, 6, 1> x6;
    CHECK(detail::solver::least_squares(deficient, b, x6) == 5);
    // Oracle: the minimum-norm solution of the complete orthogonal decomposition has the
    // least-squares residual. (Eigen's ColPivHouseholderQR::solve is no oracle here: it
    // keeps a 1e-16 pivot and returns 1e15-sized unknowns on some of these systems.)
    const Eigen::VectorXd o6 = Eigen::MatrixXd(deficient).completeOrthogonalDecomposition().solve(Eigen::VectorXd(b));
    CHECK((deficient * x6 - b).norm() == Approx((deficient * o6 - b).norm()).epsilon(1e-8));
    int zeros = 0;
    for (int i = 0; i < 6; ++i) zeros += x6(i) == 0.0 ? 1 : 0;
    CHECK(zeros == 1);  // a basic solution: one unknown per dependent column is zero
  }
  Eigen::Matrix3d not_spd;
  not_spd << 1, 2, 0, 2, 1, 0, 0, 0, 1;
  CHECK_FALSE(detail::linalg::cholesky(not_spd));
  Eigen::Matrix<double, 3, 2> zero = Eigen::Matrix<double, 3, 2>::Zero();
  Eigen::Vector2d xz;
  CHECK(detail::solver::least_squares(zero, Eigen::Vector3d(1, 2, 3), xz) == 0);
  CHECK(xz == Eigen::Vector2d::Zero());
}

TEST_CASE("validate_view and view_from_dlpack: overflowing extents and strides, null shape", "[core][errors]") {
  float cell = 0;
  // Extents whose product overflows int64 (the row-major constructor wraps instead of UB).
  const TensorView<const float, 3> huge(&cell, {TensorIndex(1) << 40, TensorIndex(1) << 40, 4});
  const Status s = validate_view(huge, "huge");
  REQUIRE_FALSE(s);
  CHECK(s.error().message.find("overflow") != std::string::npos);
  // Small extents, strides whose reach overflows.
  const TensorView<const float, 2> far(&cell, {3, 3}, {TensorIndex(1) << 62, 1});
  const Status f = validate_view(far, "far");
  REQUIRE_FALSE(f);
  CHECK(f.error().message.find("stride") != std::string::npos);
  const TensorView<const float, 2> min_stride(&cell, {2, 1}, {std::numeric_limits<TensorIndex>::min(), 1});
  CHECK_FALSE(validate_view(min_stride, "min"));
  // A plausible view passes (broadcast stride 0, negative strides).
  std::vector<float> buffer(12);
  CHECK(validate_view(TensorView<const float, 2>(buffer.data() + 11, {3, 4}, {-4, -1}), "flipped"));
  CHECK(validate_view(TensorView<const float, 2>(buffer.data(), {3, 4}, {0, 1}), "broadcast"));

  std::int64_t strides[2] = {std::int64_t(1) << 62, 1};
  std::int64_t shape[2] = {3, 3};
  FakeDLTensor t{buffer.data(), {1, 0}, 2, {2, 32, 1}, nullptr, nullptr, 0};
  const auto no_shape = view_from_dlpack<float, 2>(t);
  REQUIRE_FALSE(no_shape);
  CHECK(no_shape.error().message.find("null shape") != std::string::npos);
  t.shape = shape;
  t.strides = strides;
  CHECK_FALSE(view_from_dlpack<float, 2>(t));
  std::int64_t big_shape[2] = {std::int64_t(1) << 40, std::int64_t(1) << 40};
  t.shape = big_shape;
  t.strides = nullptr;
  CHECK_FALSE(view_from_dlpack<float, 2>(t));
}
