// Tests for include/heatpose/metrics/vsd.hpp (BOP19's Visible Surface Discrepancy):
//  - the taus bit for bit (hex literals), numpy.arange's length and fill rules;
//  - vsd_error against an independent per-pixel transcription of the definition, on depth
//    images ray-cast here from analytic spheres (with walls and holes in the test depth);
//  - closed-form cases that isolate each rule (the OR of the est mask, >= tau, distance not
//    depth, the float32 visibility difference, occlusion, missing depth, empty union);
//  - overlapping_sphere_projections and depth_to_distance by hand; the bad inputs.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/metrics/vsd.hpp"

using heatpose::PinholeCamera;
using heatpose::TensorIndex;
using heatpose::TensorView;
using heatpose::VsdOptions;

namespace {

// BOP19's taus, as numpy.arange(0.05, 0.51, 0.05) makes them (the reference values).
const std::vector<double> kTaus = {
    0x1.999999999999ap-5, 0x1.999999999999ap-4, 0x1.3333333333334p-3, 0x1.999999999999ap-3, 0x1.0p-2,
    0x1.3333333333333p-2, 0x1.6666666666667p-2, 0x1.999999999999ap-2, 0x1.ccccccccccccdp-2, 0x1.0p-1};

VsdOptions bop_options(double delta = 15.0) {
  VsdOptions o;
  o.delta = delta;
  o.taus = kTaus;
  o.normalized_by_diameter = true;
  return o;
}

// ---- analytic depth images ------------------------------------------------------------

struct Sphere {
  Eigen::Vector3d centre;
  double radius;
};

// Row-major rows x cols depth image (camera-frame z, 0 = nothing), in double.
struct Depth {
  TensorIndex rows = 0, cols = 0;
  std::vector<double> z;
  Depth(TensorIndex r, TensorIndex c, double fill = 0.0) : rows(r), cols(c), z(static_cast<std::size_t>(r * c), fill) {}
  double& at(TensorIndex r, TensorIndex c) { return z[static_cast<std::size_t>(r * cols + c)]; }
  double at(TensorIndex r, TensorIndex c) const { return z[static_cast<std::size_t>(r * cols + c)]; }
};

// Ray-casts a sphere: pixel (x, y) looks along v = ((x - cx) / fx, (y - cy) / fy, 1); the
// nearest hit t v with t > 0 has depth z = t (v_z = 1). Keeps the nearer of the existing
// value and the hit (0 = nothing there yet).
void draw_sphere(Depth& depth, const PinholeCamera<double>& cam, const Sphere& s) {
  for (TensorIndex y = 0; y < depth.rows; ++y)
    for (TensorIndex x = 0; x < depth.cols; ++x) {
      const Eigen::Vector3d v((static_cast<double>(x) - cam.cx) / cam.fx, (static_cast<double>(y) - cam.cy) / cam.fy,
                              1.0);
      // |t v - c|^2 = r^2:  (v.v) t^2 - 2 (v.c) t + (c.c - r^2) = 0
      const double a = v.dot(v), b = v.dot(s.centre), c = s.centre.dot(s.centre) - s.radius * s.radius;
      const double disc = b * b - a * c;
      if (disc < 0) continue;
      const double t = (b - std::sqrt(disc)) / a;
      if (!(t > 0)) continue;
      double& z = depth.at(y, x);
      if (z == 0.0 || t < z) z = t;
    }
}

// A fronto-parallel plane z = z_wall over rows [r0, r1) x cols [c0, c1), in front of what
// is already there.
void draw_wall(Depth& depth, TensorIndex r0, TensorIndex r1, TensorIndex c0, TensorIndex c1, double z_wall) {
  for (TensorIndex y = r0; y < r1; ++y)
    for (TensorIndex x = c0; x < c1; ++x) {
      double& z = depth.at(y, x);
      if (z == 0.0 || z_wall < z) z = z_wall;
    }
}

// Sets rows [r0, r1) x cols [c0, c1) to `value` (0 = missing measurement).
void punch_hole(Depth& depth, TensorIndex r0, TensorIndex r1, TensorIndex c0, TensorIndex c1, double value = 0.0) {
  for (TensorIndex y = r0; y < r1; ++y)
    for (TensorIndex x = c0; x < c1; ++x) depth.at(y, x) = value;
}

Depth render(TensorIndex rows, TensorIndex cols, const PinholeCamera<double>& cam, const std::vector<Sphere>& spheres,
             double background = 0.0) {
  Depth d(rows, cols);
  for (const Sphere& s : spheres) draw_sphere(d, cam, s);
  if (background > 0) draw_wall(d, 0, rows, 0, cols, background);  // only where nothing is nearer
  return d;
}

template <typename T>
std::vector<T> stored_as(const Depth& d) {
  std::vector<T> out(d.z.size());
  for (std::size_t i = 0; i < d.z.size(); ++i) out[i] = static_cast<T>(d.z[i]);
  return out;
}

template <typename T>
std::vector<double> as_double(const std::vector<T>& v) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = static_cast<double>(v[i]);
  return out;
}

template <typename T>
TensorView<const T, 2> view_of(const std::vector<T>& v, TensorIndex rows, TensorIndex cols) {
  return TensorView<const T, 2>(v.data(), {rows, cols});
}

// ---- the oracle: the definition, pixel by pixel -----------------------------------------
// Each pixel of the union costs 1, except those of the intersection, which cost
// [|D_g - D_e| / diameter >= tau]; e = total cost / |union|.
std::vector<double> oracle_vsd(const std::vector<double>& test, const std::vector<double>& est,
                               const std::vector<double>& gt, TensorIndex rows, TensorIndex cols, double fx, double fy,
                               double cx, double cy, double diameter, double delta, const std::vector<double>& taus,
                               bool normalized = true) {
  std::vector<double> cost(taus.size(), 0.0);
  double union_pixels = 0;
  for (TensorIndex y = 0; y < rows; ++y)
    for (TensorIndex x = 0; x < cols; ++x) {
      const std::size_t i = static_cast<std::size_t>(y * cols + x);
      const double xr = (static_cast<double>(x) - cx) / fx;
      const double yr = (static_cast<double>(y) - cy) / fy;
      const auto distance = [&](double z) {
        if (z == 0.0) return 0.0;
        const double px = xr * z, py = yr * z;
        return std::sqrt(px * px + py * py + z * z);
      };
      const double d_test = distance(std::isfinite(test[i]) ? test[i] : 0.0);
      const double d_est = distance(est[i]), d_gt = distance(gt[i]);
      const auto visible = [&](double d_model) {
        if (!(d_model > 0)) return false;
        if (d_test == 0.0) return true;  // no measurement: visible
        const float diff = static_cast<float>(d_model) - static_cast<float>(d_test);
        return diff <= static_cast<float>(delta);
      };
      const bool vg = visible(d_gt);
      const bool ve = visible(d_est) || (vg && d_est > 0);
      if (!vg && !ve) continue;
      union_pixels += 1;
      for (std::size_t k = 0; k < taus.size(); ++k) {
        bool bad = true;
        if (vg && ve) {
          const double m = normalized ? std::abs(d_gt - d_est) / diameter : std::abs(d_gt - d_est);
          bad = m >= taus[k];
        }
        cost[k] += bad ? 1.0 : 0.0;
      }
    }
  if (union_pixels == 0) return std::vector<double>(taus.size(), 1.0);
  for (double& c : cost) c /= union_pixels;
  return cost;
}

// Runs vsd_error on the three images stored as T and compares it with the oracle on the
// same stored values; returns the library's errors.
template <typename T, typename Scalar>
std::vector<double> check_vsd(const Depth& test, const Depth& est, const Depth& gt, const PinholeCamera<Scalar>& cam,
                              double diameter, const VsdOptions& options) {
  const std::vector<T> t = stored_as<T>(test), e = stored_as<T>(est), g = stored_as<T>(gt);
  const auto result = heatpose::vsd_error(view_of(t, test.rows, test.cols), view_of(e, est.rows, est.cols),
                                          view_of(g, gt.rows, gt.cols), cam, diameter, options);
  REQUIRE(result);
  const std::vector<double> expected =
      oracle_vsd(as_double(t), as_double(e), as_double(g), test.rows, test.cols, static_cast<double>(cam.fx),
                 static_cast<double>(cam.fy), static_cast<double>(cam.cx), static_cast<double>(cam.cy), diameter,
                 options.delta, options.taus, options.normalized_by_diameter);
  REQUIRE(result->size() == options.taus.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    INFO("tau index " << k << ": vsd_error " << (*result)[k] << ", oracle " << expected[k]);
    CHECK(std::abs((*result)[k] - expected[k]) <= 1e-12);
    CHECK((*result)[k] >= 0.0);
    CHECK((*result)[k] <= 1.0);
    if (k > 0) CHECK((*result)[k] <= (*result)[k - 1]);  // a larger tau never costs more
  }
  return *result;
}

bool all_equal(const std::vector<double>& v, double value) {
  for (double x : v)
    if (x != value) return false;
  return !v.empty();
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// The scene of the oracle tests: 160 x 120 pixels, a sphere of diameter 100 mm at 600 mm
// in front of a background plane at 900 mm. The intrinsics are exact in float.
constexpr TensorIndex kRows = 120, kCols = 160;
const PinholeCamera<double> kCam{290.5, 300.25, 79.75, 61.5};
const Sphere kGt{Eigen::Vector3d(4.0, -3.0, 600.0), 50.0};
constexpr double kDiameter = 100.0;
constexpr double kBackground = 900.0;

Depth render_one(const Sphere& s) { return render(kRows, kCols, kCam, {s}); }
Depth scene_with(const Sphere& s) { return render(kRows, kCols, kCam, {s}, kBackground); }
Sphere moved(const Sphere& s, double dx, double dy, double dz) {
  return Sphere{s.centre + Eigen::Vector3d(dx, dy, dz), s.radius};
}

}  // namespace

// ---- taus and arange --------------------------------------------------------------------

TEST_CASE("bop19_vsd_taus is numpy.arange(0.05, 0.51, 0.05) bit for bit", "[metrics][vsd]") {
  const std::vector<double> taus = heatpose::bop19_vsd_taus();
  REQUIRE(taus.size() == 10);
  for (std::size_t k = 0; k < 10; ++k) {
    INFO("k = " << k);
    CHECK(taus[k] == kTaus[k]);
  }
  CHECK(taus[5] == 0x1.3333333333333p-2);  // the double nearest 0.3
  CHECK(taus[2] == 0x1.3333333333334p-3);  // 0.15000000000000002, not the double nearest 0.15
  CHECK(taus[2] != 0.15);
  CHECK(taus[6] == 0x1.6666666666667p-2);  // 0.35000000000000003
  CHECK(taus[6] != 0.35);
  // The naive ways to make them are wrong: 0.05 * (k + 1) at 0.3, and repeated += 0.05
  // (which happens to give 0.3) from 0.35 on (0.35, 0.39999999999999997, ...).
  CHECK(0.05 * 6 == 0x1.3333333333334p-2);
  CHECK(0.05 * 6 != taus[5]);
  double accumulated = 0.05;
  for (std::size_t k = 1; k < 10; ++k) {
    accumulated += 0.05;
    INFO("k = " << k);
    CHECK((accumulated == taus[k]) == (k <= 5));
  }
  // Why it matters: a VSD error of 3/10 is exactly tau[5], so it fails "e < 0.3".
  CHECK(3.0 / 10.0 == taus[5]);
  CHECK(!(3.0 / 10.0 < taus[5]));
  CHECK(3.0 / 10.0 < 0.05 * 6);
  // VsdOptions defaults to BOP19.
  const VsdOptions defaults;
  CHECK(defaults.delta == 15.0);
  CHECK(defaults.normalized_by_diameter);
  CHECK(defaults.taus == kTaus);
}

TEST_CASE("numpy_arange follows numpy's length and fill rules", "[metrics][vsd]") {
  using heatpose::numpy_arange;
  // length = ceil((stop - start) / step): (0.4 - 0.1) / 0.1 = 3.0000000000000004 -> 4 values.
  const std::vector<double> quirk = numpy_arange(0.1, 0.4, 0.1);
  REQUIRE(quirk.size() == 4);
  CHECK(quirk[0] == 0.1);
  CHECK(quirk[1] == 0.1 + 0.1);
  const double d = (0.1 + 0.1) - 0.1;
  CHECK(quirk[2] == 0.1 + 2.0 * d);
  CHECK(quirk[3] == 0.1 + 3.0 * d);
  // (0.3 - 0) / 0.1 = 2.9999999999999996 -> 3 values.
  CHECK(numpy_arange(0.0, 0.3, 0.1).size() == 3);
  // Integers (BOP's MSPD thresholds np.arange(5, 51, 5)).
  const std::vector<double> px = numpy_arange(5, 51, 5);
  REQUIRE(px.size() == 10);
  for (std::size_t k = 0; k < 10; ++k) CHECK(px[k] == 5.0 * static_cast<double>(k + 1));
  // One value, and the empty cases (numpy returns an empty array or raises).
  CHECK(numpy_arange(1.0, 1.5, 1.0) == std::vector<double>{1.0});
  CHECK(numpy_arange(1.0, 0.0, 1.0).empty());
  CHECK(numpy_arange(0.0, 0.0, 1.0).empty());
  CHECK(numpy_arange(0.0, 1.0, 0.0).empty());
  CHECK(numpy_arange(0.0, std::numeric_limits<double>::infinity(), 1.0).empty());
  CHECK(numpy_arange(0.0, std::nan(""), 1.0).empty());
  // Descending.
  CHECK(numpy_arange(1.0, 0.0, -0.25) == std::vector<double>{1.0, 0.75, 0.5, 0.25});
}

// ---- overlapping_sphere_projections -----------------------------------------------------

TEMPLATE_TEST_CASE("overlapping_sphere_projections: strict < on the normalised image plane", "[metrics][vsd]", float,
                   double) {
  using V = Eigen::Matrix<TestType, 3, 1>;
  using heatpose::overlapping_sphere_projections;
  // Same centre: distance 0 < 2 r / z.
  CHECK(overlapping_sphere_projections(50.0, V(0, 0, 1000), V(0, 0, 1000)));
  // z == 0 on either side: false, whatever the rest.
  CHECK(!overlapping_sphere_projections(50.0, V(0, 0, 0), V(0, 0, 1000)));
  CHECK(!overlapping_sphere_projections(50.0, V(0, 0, 1000), V(0, 0, 0)));
  // (128, 0, 1024) vs (0, 0, 1024): projected distance 0.125; threshold r (2 / 1024) = r / 512,
  // all exact in binary: r = 64 ties (false, strict), a bit more overlaps, a bit less not.
  CHECK(!overlapping_sphere_projections(64.0, V(128, 0, 1024), V(0, 0, 1024)));
  CHECK(overlapping_sphere_projections(64.01, V(128, 0, 1024), V(0, 0, 1024)));
  CHECK(!overlapping_sphere_projections(63.99, V(128, 0, 1024), V(0, 0, 1024)));
  // Different depths: (0, 0, 500) vs (30, 0, 1000): distance 0.03, threshold r * 0.003.
  CHECK(overlapping_sphere_projections(11.0, V(0, 0, 500), V(30, 0, 1000)));
  CHECK(!overlapping_sphere_projections(9.0, V(0, 0, 500), V(30, 0, 1000)));
  // (-100, 50, 800) vs (60, -20, 900): (-0.125, 0.0625) vs (0.0667, -0.0222), distance
  // sqrt(0.19167^2 + 0.08472^2) = 0.20956; threshold r (1/800 + 1/900) = r * 0.0023611.
  CHECK(overlapping_sphere_projections(100.0, V(-100, 50, 800), V(60, -20, 900)));  // 0.2361
  CHECK(!overlapping_sphere_projections(80.0, V(-100, 50, 800), V(60, -20, 900)));  // 0.1889
  // Symmetric in its two points.
  CHECK(overlapping_sphere_projections(100.0, V(60, -20, 900), V(-100, 50, 800)));
  // NaN: false.
  CHECK(!overlapping_sphere_projections(50.0, V(std::numeric_limits<TestType>::quiet_NaN(), 0, 1000), V(0, 0, 1000)));
}

// ---- depth_to_distance ------------------------------------------------------------------

TEMPLATE_TEST_CASE("depth_to_distance: integer pixel coordinates, 0 stays 0", "[metrics][vsd]", float, double) {
  const PinholeCamera<TestType> cam{TestType(500), TestType(400), TestType(2), TestType(1)};
  // 3 x 4 image; pixel (row 1, column 2) is the principal point.
  const std::vector<float> depth = {1000, 0, 812.5f, 640, 700, 900, 1000, 0, 1234.5f, 3, 0.5f, 65535};
  std::vector<double> out;
  REQUIRE(heatpose::depth_to_distance(view_of(depth, 3, 4), cam, out));
  REQUIRE(out.size() == 12);
  for (TensorIndex r = 0; r < 3; ++r)
    for (TensorIndex c = 0; c < 4; ++c) {
      const double d = static_cast<double>(depth[static_cast<std::size_t>(r * 4 + c)]);
      const double xr = (static_cast<double>(c) - 2.0) / 500.0, yr = (static_cast<double>(r) - 1.0) / 400.0;
      const double expected = d * std::sqrt(1.0 + xr * xr + yr * yr);  // |(x' d, y' d, d)|
      INFO("row " << r << ", column " << c);
      CHECK(out[static_cast<std::size_t>(r * 4 + c)] == Approx(expected).epsilon(1e-15).margin(0));
    }
  CHECK(out[1 * 4 + 2] == 1000.0);  // at the principal point the distance is the depth, exactly
  CHECK(out[1] == 0.0);
  CHECK(out[7] == 0.0);
  // The same through a padded-row view of uint16 values.
  std::vector<std::uint16_t> padded(3 * 6, 7);
  const std::vector<std::uint16_t> mm = {1000, 0, 812, 640, 700, 900, 1000, 0, 1234, 3, 0, 65535};
  for (std::size_t r = 0; r < 3; ++r)
    for (std::size_t c = 0; c < 4; ++c) padded[r * 6 + c] = mm[r * 4 + c];
  std::vector<double> out_padded, out_dense;
  REQUIRE(
      heatpose::depth_to_distance(TensorView<const std::uint16_t, 2>(padded.data(), {3, 4}, {6, 1}), cam, out_padded));
  REQUIRE(heatpose::depth_to_distance(view_of(mm, 3, 4), cam, out_dense));
  std::vector<double> untouched;
  CHECK_FALSE(heatpose::depth_to_distance(TensorView<const float, 2>(nullptr, {3, 4}), cam, untouched));
  CHECK(out_padded == out_dense);
  CHECK(out_dense[11] == Approx(65535.0 * std::sqrt(1.0 + 0.002 * 0.002 + 0.0025 * 0.0025)).epsilon(1e-15));
}

// ---- vsd_error against the per-pixel oracle -----------------------------------------------

TEMPLATE_TEST_CASE("vsd_error matches the per-pixel definition on ray-cast spheres", "[metrics][vsd]", float, double) {
  using T = TestType;
  const PinholeCamera<T> cam = kCam.cast<T>();  // exact in float
  const Depth gt = render_one(kGt);
  const Depth test = scene_with(kGt);  // the object really is at the true pose
  const VsdOptions bop = bop_options();

  SECTION("estimate == truth: 0 for every tau") {
    const std::vector<double> e = check_vsd<T>(test, gt, gt, cam, kDiameter, bop);
    CHECK(all_equal(e, 0.0));
  }
  SECTION("lateral shift") {
    const std::vector<double> e = check_vsd<T>(test, render_one(moved(kGt, 12, 5, 0)), gt, cam, kDiameter, bop);
    CHECK(e[0] > 0.0);
    CHECK(e[9] < 1.0);
  }
  SECTION("depth shift below the smallest tau * diameter (3 mm)") {
    const std::vector<double> e = check_vsd<T>(test, render_one(moved(kGt, 0, 0, 3)), gt, cam, kDiameter, bop);
    CHECK(e[0] < 0.5);  // the slightly smaller silhouette and the rim
  }
  SECTION("depth shift across the taus (25 mm)") {
    const std::vector<double> e = check_vsd<T>(test, render_one(moved(kGt, 0, 0, 25)), gt, cam, kDiameter, bop);
    CHECK(e[0] > 0.9);
    CHECK(e[9] < 0.2);
  }
  SECTION("depth shift above the largest tau * diameter (60 mm): the est is hidden, seen through V_g only") {
    const std::vector<double> e = check_vsd<T>(test, render_one(moved(kGt, 0, 0, 60)), gt, cam, kDiameter, bop);
    CHECK(all_equal(e, 1.0));
  }
  SECTION("disjoint silhouettes: 1 for every tau") {
    const std::vector<double> e = check_vsd<T>(test, render_one(moved(kGt, 150, 0, 0)), gt, cam, kDiameter, bop);
    CHECK(all_equal(e, 1.0));
  }
  SECTION("an occluder in the test depth in front of part of the object") {
    Depth occluded = test;
    draw_wall(occluded, 40, 80, 60, 82, 520.0);
    const std::vector<double> e = check_vsd<T>(occluded, render_one(moved(kGt, 12, 5, 0)), gt, cam, kDiameter, bop);
    const std::vector<double> e_equal = check_vsd<T>(occluded, gt, gt, cam, kDiameter, bop);
    CHECK(all_equal(e_equal, 0.0));
    CHECK(e[0] > 0.0);
  }
  SECTION("missing test depth (zeros) in a region, and NaN / inf there count the same") {
    Depth holes = test;
    punch_hole(holes, 50, 70, 70, 100);
    const Depth est = render_one(moved(kGt, 12, 5, 0));
    const std::vector<double> e = check_vsd<T>(holes, est, gt, cam, kDiameter, bop);
    Depth nan_holes = test;
    punch_hole(nan_holes, 50, 60, 70, 100, std::numeric_limits<double>::quiet_NaN());
    punch_hole(nan_holes, 60, 70, 70, 100, std::numeric_limits<double>::infinity());
    CHECK(check_vsd<T>(nan_holes, est, gt, cam, kDiameter, bop) == e);
  }
  SECTION("estimate far behind the scene: union only, 1 for every tau") {
    const std::vector<double> e = check_vsd<T>(test, render_one(moved(kGt, 0, 0, 2400)), gt, cam, kDiameter, bop);
    CHECK(all_equal(e, 1.0));
    const std::vector<double> e2 = check_vsd<T>(test, render_one(moved(kGt, 300, 200, 2400)), gt, cam, kDiameter, bop);
    CHECK(all_equal(e2, 1.0));
  }
  SECTION("both renders empty: 1 for every tau") {
    const Depth nothing = render_one(moved(kGt, 5000, 0, 0));
    const std::vector<double> e = check_vsd<T>(test, nothing, nothing, cam, kDiameter, bop);
    CHECK(all_equal(e, 1.0));
  }
  SECTION("ITODD's delta = 5, and unnormalised taus in mm") {
    const Depth est = render_one(moved(kGt, 6, -4, 8));
    check_vsd<T>(test, est, gt, cam, kDiameter, bop_options(5.0));
    VsdOptions mm;
    mm.taus = {2.0, 5.0, 10.0, 20.0};
    mm.normalized_by_diameter = false;
    check_vsd<T>(test, est, gt, cam, kDiameter, mm);
  }
  SECTION("default options are BOP19's") {
    const Depth est = render_one(moved(kGt, 7, 3, 10));
    const std::vector<T> t = stored_as<T>(test), e = stored_as<T>(est), g = stored_as<T>(gt);
    const auto defaults = heatpose::vsd_error(view_of(t, kRows, kCols), view_of(e, kRows, kCols),
                                              view_of(g, kRows, kCols), cam, kDiameter);
    REQUIRE(defaults);
    CHECK(*defaults == check_vsd<T>(test, est, gt, cam, kDiameter, bop));
  }
}

TEST_CASE("vsd_error matches the oracle on random poses, walls and holes", "[metrics][vsd]") {
  std::mt19937 rng(20190101);
  std::normal_distribution<double> shift(0.0, 15.0);
  std::uniform_int_distribution<int> row(0, static_cast<int>(kRows) - 1), col(0, static_cast<int>(kCols) - 1);
  std::uniform_real_distribution<double> wall_z(480.0, 640.0);
  for (int trial = 0; trial < 25; ++trial) {
    INFO("trial " << trial);
    const Sphere truth = moved(kGt, shift(rng), shift(rng), shift(rng));
    const Sphere estimate = moved(truth, shift(rng), shift(rng), shift(rng));
    Depth test = scene_with(truth);
    const auto rect = [&](TensorIndex& r0, TensorIndex& r1, TensorIndex& c0, TensorIndex& c1) {
      const int a = row(rng), b = row(rng), c = col(rng), d = col(rng);
      r0 = std::min(a, b);
      r1 = std::max(a, b);
      c0 = std::min(c, d);
      c1 = std::max(c, d);
    };
    TensorIndex r0, r1, c0, c1;
    if (trial % 2 == 0) {
      rect(r0, r1, c0, c1);
      draw_wall(test, r0, r1, c0, c1, wall_z(rng));
    }
    if (trial % 3 == 0) {
      rect(r0, r1, c0, c1);
      punch_hole(test, r0, r1, c0, c1);
    }
    const VsdOptions options = bop_options(trial % 4 == 0 ? 5.0 : 15.0);
    check_vsd<float>(test, render_one(estimate), render_one(truth), kCam, kDiameter, options);
    check_vsd<double>(test, render_one(estimate), render_one(truth), kCam.cast<float>(), kDiameter, options);
  }
}

TEST_CASE("vsd_error: uint16 test depth and any strides give the same numbers", "[metrics][vsd]") {
  const Depth gt = render_one(kGt);
  const Depth est = render_one(moved(kGt, 9, -6, 5));
  Depth test = scene_with(kGt);
  draw_wall(test, 30, 70, 50, 75, 530.0);
  for (double& z : test.z) z = std::round(z);  // a sensor in whole mm
  const VsdOptions bop = bop_options();

  // uint16 test depth, float renders; the oracle sees the same values.
  const std::vector<std::uint16_t> t16 = stored_as<std::uint16_t>(test);
  const std::vector<float> ef = stored_as<float>(est), gf = stored_as<float>(gt);
  const auto e16 = heatpose::vsd_error(view_of(t16, kRows, kCols), view_of(ef, kRows, kCols), view_of(gf, kRows, kCols),
                                       kCam, kDiameter, bop);
  REQUIRE(e16);
  const std::vector<double> reference = check_vsd<float>(test, est, gt, kCam, kDiameter, bop);
  CHECK(*e16 == reference);
  const std::vector<double> oracle = oracle_vsd(as_double(t16), as_double(ef), as_double(gf), kRows, kCols, kCam.fx,
                                                kCam.fy, kCam.cx, kCam.cy, kDiameter, 15.0, kTaus);
  for (std::size_t k = 0; k < oracle.size(); ++k) CHECK(std::abs((*e16)[k] - oracle[k]) <= 1e-12);

  // Padded rows (stride 171), column-major (strides {1, rows}) and flipped rows (negative stride).
  const std::vector<float> tf = stored_as<float>(test);
  std::vector<float> padded(static_cast<std::size_t>(kRows * 171), -1.0f), colmajor(tf.size()), flipped(tf.size());
  for (TensorIndex r = 0; r < kRows; ++r)
    for (TensorIndex c = 0; c < kCols; ++c) {
      const float v = tf[static_cast<std::size_t>(r * kCols + c)];
      padded[static_cast<std::size_t>(r * 171 + c)] = v;
      colmajor[static_cast<std::size_t>(c * kRows + r)] = v;
      flipped[static_cast<std::size_t>((kRows - 1 - r) * kCols + c)] = v;
    }
  const TensorView<const float, 2> padded_view(padded.data(), {kRows, kCols}, {171, 1});
  const TensorView<const float, 2> colmajor_view(colmajor.data(), {kRows, kCols}, {1, kRows});
  const TensorView<const float, 2> flipped_view(flipped.data() + (kRows - 1) * kCols, {kRows, kCols}, {-kCols, 1});
  const auto a =
      heatpose::vsd_error(padded_view, view_of(ef, kRows, kCols), view_of(gf, kRows, kCols), kCam, kDiameter, bop);
  const auto b =
      heatpose::vsd_error(colmajor_view, view_of(ef, kRows, kCols), view_of(gf, kRows, kCols), kCam, kDiameter, bop);
  const auto c =
      heatpose::vsd_error(flipped_view, view_of(ef, kRows, kCols), view_of(gf, kRows, kCols), kCam, kDiameter, bop);
  REQUIRE(a);
  REQUIRE(b);
  REQUIRE(c);
  CHECK(*a == reference);
  CHECK(*b == reference);
  CHECK(*c == reference);
}

// ---- closed-form cases ------------------------------------------------------------------

namespace {

// rows x cols image with value `inside` on rows [r0, r1) x cols [c0, c1) and `outside`
// elsewhere.
Depth block(TensorIndex rows, TensorIndex cols, TensorIndex r0, TensorIndex r1, TensorIndex c0, TensorIndex c1,
            double inside, double outside = 0.0) {
  Depth d(rows, cols, outside);
  punch_hole(d, r0, r1, c0, c1, inside);
  return d;
}

template <typename Scalar>
std::vector<double> vsd_of(const Depth& test, const Depth& est, const Depth& gt, const PinholeCamera<Scalar>& cam,
                           double diameter, const VsdOptions& options) {
  const std::vector<double> e = check_vsd<double>(test, est, gt, cam, diameter, options);  // also vs the oracle
  return e;
}

}  // namespace

TEMPLATE_TEST_CASE("vsd_error closed-form cases", "[metrics][vsd]", float, double) {
  using T = TestType;
  const VsdOptions bop = bop_options();
  // 10 x 10 image, f = 1000, principal point between pixels: every pixel has x', y' != 0
  // but |x'|, |y'| <= 0.0045, so the distance is the depth times 1 + at most 2e-5.
  const PinholeCamera<T> cam{T(1000), T(1000), T(4.5), T(4.5)};
  const Depth gt = block(10, 10, 2, 6, 2, 6, 1000.0);             // 16 pixels at 1000 mm
  const Depth scene = block(10, 10, 2, 6, 2, 6, 1000.0, 2000.0);  // the object, on a wall at 2000

  SECTION("est behind the visible truth by 70 mm, same silhouette: seen only through V_g") {
    // The est is 70 s mm behind the measured surface (s in (1, 1.00002)): not visible by
    // itself (> delta), but V_e includes V_g & rendered, so V_e = V_g, U = 16, comp = 0,
    // and each pixel costs 70 s / 200 = 0.3500001 >= tau for the first 7 taus only.
    const Depth est = block(10, 10, 2, 6, 2, 6, 1070.0);
    const std::vector<double> e = vsd_of(scene, est, gt, cam, 200.0, bop);
    const std::vector<double> expected = {1, 1, 1, 1, 1, 1, 1, 0, 0, 0};
    CHECK(e == expected);
  }
  SECTION("est partly behind an occluder wall") {
    // est = columns 4..7 (16 px), overlapping the truth on columns 4..5 (8 px). The test
    // depth has a wall at 900 mm on columns 6..7: those est pixels are hidden (100 > delta)
    // and not in V_g. V_g = 16, V_e = 8 (the overlap), U = 16, comp = 8, dists 0.
    const Depth est = block(10, 10, 2, 6, 4, 8, 1000.0);
    Depth test = scene;
    punch_hole(test, 2, 6, 6, 8, 900.0);
    const std::vector<double> e = vsd_of(test, est, gt, cam, 200.0, bop);
    CHECK(all_equal(e, 0.5));
  }
  SECTION("no test depth at all: every rendered pixel is visible") {
    // V_g = 16, V_e = 16, overlap 8: U = 24, comp = 16, dists 0 -> 16 / 24.
    const Depth est = block(10, 10, 2, 6, 4, 8, 1000.0);
    const Depth none(10, 10, 0.0);
    const std::vector<double> e = vsd_of(none, est, gt, cam, 200.0, bop);
    CHECK(all_equal(e, 16.0 / 24.0));
  }
  SECTION("a wall in front of everything: empty union, 1 for every tau") {
    const Depth wall(10, 10, 500.0);
    const std::vector<double> e = vsd_of(wall, gt, gt, cam, 200.0, bop);
    CHECK(all_equal(e, 1.0));
  }
  SECTION("est == truth on the visible scene: 0") { CHECK(all_equal(vsd_of(scene, gt, gt, cam, 200.0, bop), 0.0)); }
}

TEMPLATE_TEST_CASE("vsd_error uses distances, >= tau, and dist / diameter", "[metrics][vsd]", float, double) {
  using T = TestType;
  // 1 x 2 image, f = 1, c = 0: pixel (0, 0) has x' = 0 (distance = depth), pixel (0, 1) has
  // x' = 1 (distance = sqrt(2) depth). Truth at 1000, est at 1040 on both; delta 100 makes
  // the est visible. Differences / 100: 40 / 100 = 0.4, which is exactly tau[7], so it
  // costs (>=), and 40 sqrt(2) / 100 = 0.566, which costs for every tau:
  // e = 2/2 for taus <= 0.4, 1/2 for 0.45 and 0.5. (With depth instead of distance, or >,
  // e(0.45) would be 0 or e(0.4) 1/2.)
  const PinholeCamera<T> cam{T(1), T(1), T(0), T(0)};
  const Depth gt(1, 2, 1000.0), est(1, 2, 1040.0);
  const std::vector<double> e = vsd_of(gt, est, gt, cam, 100.0, bop_options(100.0));
  const std::vector<double> expected = {1, 1, 1, 1, 1, 1, 1, 1, 0.5, 0.5};
  CHECK(e == expected);
  CHECK(40.0 / 100.0 == kTaus[7]);  // the tie is real

  // dist / diameter >= tau, not dist >= tau * diameter: one pixel at the principal point,
  // truth 1000, est 1035, so the difference is exactly 35 mm. 35 / 100 = 0.35 (the double
  // nearest) < tau[6] = 0.35000000000000003, but tau[6] * 100 rounds to 35, so the
  // multiplied form would count the pixel at tau[6]. e = 1 for taus 0.05..0.3, 0 from 0.35.
  const Depth gt1(1, 1, 1000.0), est1(1, 1, 1035.0);
  CHECK(!(35.0 / 100.0 >= kTaus[6]));
  CHECK(35.0 >= kTaus[6] * 100.0);  // the trap
  const std::vector<double> e35 = vsd_of(gt1, est1, gt1, cam, 100.0, bop_options(100.0));
  const std::vector<double> expected35 = {1, 1, 1, 1, 1, 1, 0, 0, 0, 0};
  CHECK(e35 == expected35);
}

TEMPLATE_TEST_CASE("vsd_error compares the visibility difference in float32", "[metrics][vsd]", float, double) {
  using T = TestType;
  // 1 x 1 image at the principal point: distance = depth. The model is at 1015.00001 and
  // the measurement at 1000: in double the difference is 15.00001 > delta, but float32
  // rounds 1015.00001 to 1015, so the model is visible (bop19: d_model.astype(float32) -
  // d_test.astype(float32) <= delta), U = 1 and e = 0. At 1015.001 float32 keeps
  // 1015.0009765625 > 1015: hidden, empty union, e = 1.
  const PinholeCamera<T> cam{T(1), T(1), T(0), T(0)};
  const Depth test(1, 1, 1000.0);
  const Depth near(1, 1, 1015.00001), far(1, 1, 1015.001);
  CHECK(static_cast<float>(1015.00001) == 1015.0f);
  CHECK(all_equal(vsd_of(test, near, near, cam, 100.0, bop_options()), 0.0));
  CHECK(all_equal(vsd_of(test, far, far, cam, 100.0, bop_options()), 1.0));
  // delta is converted to float32 too (numpy compares a float32 array with a Python float
  // in float32): float32(15.000061) = 15 + 2^-14, which the float32 difference of a model at
  // 1015 + 2^-14 equals, so it is visible, although 15 + 2^-14 > 15.000061 in double.
  const Depth edge(1, 1, 1015.00006103515625);
  CHECK(static_cast<float>(15.000061) == 15.00006103515625f);
  CHECK(15.00006103515625 > 15.000061);
  CHECK(all_equal(vsd_of(test, edge, edge, cam, 100.0, bop_options(15.000061)), 0.0));
  CHECK(all_equal(vsd_of(test, edge, edge, cam, 100.0, bop_options(15.00006)), 1.0));
}

// ---- bad input --------------------------------------------------------------------------

TEMPLATE_TEST_CASE("vsd_error rejects bad input with a message naming the argument", "[metrics][vsd][errors]", float,
                   double) {
  using T = TestType;
  const PinholeCamera<T> cam{T(500), T(500), T(4.5), T(3.5)};
  const std::vector<float> ok(10 * 8, 800.0f);
  const auto v = view_of(ok, 8, 10);
  const auto expect_error = [](const heatpose::Expected<std::vector<double>>& r, const std::string& part) {
    REQUIRE(!r);
    CHECK(r.error().code == heatpose::ErrorCode::InvalidArgument);
    INFO(r.error().message);
    CHECK(contains(r.error().message, "vsd_error"));
    CHECK(contains(r.error().message, part));
  };
  REQUIRE(heatpose::vsd_error(v, v, v, cam, 100.0));

  // Extents.
  const std::vector<float> other(9 * 8, 800.0f);
  expect_error(heatpose::vsd_error(v, view_of(other, 8, 9), v, cam, 100.0), "depth_est");
  expect_error(heatpose::vsd_error(v, v, view_of(other, 9, 8), cam, 100.0), "depth_gt");
  expect_error(heatpose::vsd_error(view_of(other, 8, 9), v, v, cam, 100.0), "depth_est");
  // Null and empty views.
  expect_error(heatpose::vsd_error(TensorView<const float, 2>(), v, v, cam, 100.0), "depth_test");
  expect_error(heatpose::vsd_error(v, TensorView<const double, 2>(), v, cam, 100.0), "depth_est");
  expect_error(heatpose::vsd_error(v, v, TensorView<const float, 2>(ok.data(), {0, 10}), cam, 100.0), "depth_gt");
  // Diameter.
  expect_error(heatpose::vsd_error(v, v, v, cam, 0.0), "diameter");
  expect_error(heatpose::vsd_error(v, v, v, cam, -5.0), "diameter");
  expect_error(heatpose::vsd_error(v, v, v, cam, std::nan("")), "diameter");
  expect_error(heatpose::vsd_error(v, v, v, cam, std::numeric_limits<double>::infinity()), "diameter");
  // Options.
  VsdOptions no_taus;
  no_taus.taus.clear();
  expect_error(heatpose::vsd_error(v, v, v, cam, 100.0, no_taus), "taus");
  VsdOptions bad_tau;
  bad_tau.taus[3] = 0.0;
  expect_error(heatpose::vsd_error(v, v, v, cam, 100.0, bad_tau), "taus[3]");
  bad_tau.taus[3] = std::nan("");
  expect_error(heatpose::vsd_error(v, v, v, cam, 100.0, bad_tau), "taus[3]");
  VsdOptions bad_delta;
  bad_delta.delta = -1.0;
  expect_error(heatpose::vsd_error(v, v, v, cam, 100.0, bad_delta), "delta");
  bad_delta.delta = std::nan("");
  expect_error(heatpose::vsd_error(v, v, v, cam, 100.0, bad_delta), "delta");
  // Camera.
  expect_error(heatpose::vsd_error(v, v, v, PinholeCamera<T>{T(0), T(500), T(4.5), T(3.5)}, 100.0), "camera");
  expect_error(heatpose::vsd_error(
                   v, v, v, PinholeCamera<T>{T(500), T(500), std::numeric_limits<T>::quiet_NaN(), T(3.5)}, 100.0),
               "camera");
  // Non-finite rendered depth: an error, naming the image and the pixel.
  std::vector<float> bad = ok;
  bad[3 * 10 + 7] = std::numeric_limits<float>::quiet_NaN();
  expect_error(heatpose::vsd_error(v, view_of(bad, 8, 10), v, cam, 100.0),
               "depth_est is not finite at row 3, column 7");
  bad[3 * 10 + 7] = std::numeric_limits<float>::infinity();
  expect_error(heatpose::vsd_error(v, v, view_of(bad, 8, 10), cam, 100.0), "depth_gt");
  // ... but in the measured depth it is a missing value.
  const auto missing = heatpose::vsd_error(view_of(bad, 8, 10), v, v, cam, 100.0);
  REQUIRE(missing);
  CHECK(all_equal(*missing, 0.0));
}

// ---- heatpose's rasterizer against the ray-cast sphere ----------------------------------

#include "heatpose/synth/render.hpp"
#include "heatpose/synth/shapes.hpp"

TEST_CASE("vsd_error on rasterized depth (as heatpose-bop renders) agrees with ray-cast depth", "[metrics][vsd]") {
  // heatpose-bop renders models with heatpose's z-buffer rasterizer where bop_toolkit uses
  // OpenGL; on a finely tessellated sphere both must give the VSD of the true sphere up to
  // the silhouette pixels (a few % of the area) and the facets (< 0.1 mm of depth).
  const PinholeCamera<double> cam{572.4, 573.6, 325.3, 242.0};
  const heatpose::MeshD sphere = heatpose::synth::uv_sphere<double>(50.0, 128, 64);
  heatpose::synth::RasterOptions<double> raster;
  raster.width = 160, raster.height = 120;
  const PinholeCamera<double> small{cam.fx / 4, cam.fy / 4, 80, 60};
  const double diameter = 100.0;
  struct Case {
    Eigen::Vector3d t_gt, t_est;
  };
  const Case cases[] = {{{0, 0, 700}, {0, 0, 700}},
                        {{0, 0, 700}, {12, -5, 700}},
                        {{0, 0, 700}, {0, 0, 712}},
                        {{-20, 10, 650}, {-5, 10, 690}},
                        {{0, 0, 700}, {60, 0, 700}}};
  for (const Case& c : cases) {
    // Ray-cast: the truth, the estimate, and a test depth with a wall over the left third.
    Depth gt(120, 160), est(120, 160), test(120, 160);
    draw_sphere(gt, small, {c.t_gt, 50.0});
    draw_sphere(est, small, {c.t_est, 50.0});
    draw_sphere(test, small, {c.t_gt, 50.0});
    draw_wall(test, 0, 120, 0, 55, 600.0);
    std::vector<float> test_f(test.z.begin(), test.z.end()), gt_f(gt.z.begin(), gt.z.end()),
        est_f(est.z.begin(), est.z.end());
    const TensorView<const float, 2> test_view(test_f.data(), {120, 160});
    const auto exact = heatpose::vsd_error(test_view, TensorView<const float, 2>(est_f.data(), {120, 160}),
                                           TensorView<const float, 2>(gt_f.data(), {120, 160}), small, diameter);
    REQUIRE(exact);
    // Rasterized: the same two poses of the mesh.
    const auto est_r =
        heatpose::synth::render_mesh(sphere, heatpose::PoseD(Eigen::Matrix3d::Identity(), c.t_est), small, raster);
    const auto gt_r =
        heatpose::synth::render_mesh(sphere, heatpose::PoseD(Eigen::Matrix3d::Identity(), c.t_gt), small, raster);
    REQUIRE(est_r);
    REQUIRE(gt_r);
    const auto rendered = heatpose::vsd_error(test_view, est_r->depth_view(), gt_r->depth_view(), small, diameter);
    REQUIRE(rendered);
    for (std::size_t k = 0; k < exact->size(); ++k) {
      CAPTURE(c.t_est.transpose(), k, (*exact)[k], (*rendered)[k]);
      CHECK(std::abs((*exact)[k] - (*rendered)[k]) < 0.04);
    }
  }
}
