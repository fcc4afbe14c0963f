// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/vsd.hpp
/// The Visible Surface Discrepancy (Hodan et al., "On Evaluation of 6D Object Pose
/// Estimation", ECCVW 2016), exactly as the BOP Challenge 2019+ evaluates it (bop_toolkit
/// `pose_error.vsd` with visibility mode "bop19", step cost, distances normalised by the
/// object diameter):
///
///     e_VSD(tau) = ( |{p in V_g & V_e : |D_g(p) - D_e(p)| / diameter >= tau}|
///                    + |V_g | V_e| - |V_g & V_e| ) / |V_g | V_e|
///
/// where D_x(p) = |X(p)| is the distance from the camera centre to the surface point seen
/// at pixel p (not its depth), and the visibility masks are
///
///     vis(D_t, D_m) = ( float32(D_m) - float32(D_t) <= delta  or  D_t == 0 )  and  D_m > 0
///     V_g = vis(D_test, D_gt),    V_e = vis(D_test, D_est)  or  (V_g and D_est > 0),
///
/// so a pixel without measured depth (D_test == 0) counts as visible, and the estimate is
/// visible wherever the true pose is visible and the estimate is rendered. An empty union
/// gives 1 for every tau. Every comparison is as written: `<= delta`, `>= tau`.
///
///  - numpy_arange(), bop19_vsd_taus(): the BOP19 taus 0.05, 0.10, ..., 0.50, bit for bit as
///    numpy.arange(0.05, 0.51, 0.05) makes them (0.3 is 0x1.3333333333333p-2, not 0.05 * 6).
///  - overlapping_sphere_projections(): bop_toolkit's pre-check (misc.py). BOP's
///    eval_calc_errors sets e = 1 for every tau, without rendering, when it is false for
///    radius = diameter / 2 and the two translations.
///  - depth_to_distance(): misc.depth_im_to_dist_im_fast.
///  - vsd_error(): the equation above, one value per tau. It takes depth images; rendering
///    the model at the two poses is the caller's job (BOP renders models_eval with the test
///    image's K; the correctness threshold is then e < th for th in the same 10 values).
///
/// Bit-exactness: with the same float64 inputs the results equal bop_toolkit's, provided the
/// compiler keeps IEEE float/double semantics (no -ffast-math). Contracted multiply-adds
/// (FMA) are prevented where they would change a rounding (arange's start + i * d, the sum of
/// squares of depth_to_distance).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/tensor_view.hpp"

namespace heatpose {

namespace detail {
namespace vsd {

/// x as stored to memory: stops the compiler from fusing the operation that produced x into
/// a following add (FMA contraction), which would skip one rounding.
inline double rounded(double x) noexcept {
  volatile double stored = x;
  return stored;
}

/// numpy's float64 -> float32 conversion (round to nearest even, overflow to +-inf) without
/// the undefined behaviour of static_cast<float> on out-of-range values.
inline float to_float32(double x) noexcept {
  constexpr double max_float = static_cast<double>(std::numeric_limits<float>::max());
  // Values from FLT_MAX + half an ulp (2^103) on round to infinity (the tie goes to the
  // even mantissa, which is infinity's).
  constexpr double overflow = max_float + 0x1p103;
  if (x >= overflow) return std::numeric_limits<float>::infinity();
  if (x <= -overflow) return -std::numeric_limits<float>::infinity();
  if (x > max_float) return std::numeric_limits<float>::max();
  if (x < -max_float) return -std::numeric_limits<float>::max();
  return static_cast<float>(x);  // NaN stays NaN
}

/// sqrt((x' d)^2 + (y' d)^2 + d^2), each term rounded as numpy rounds it.
inline double distance(double depth, double x_ray, double y_ray) noexcept {
  const double a = x_ray * depth;
  const double b = y_ray * depth;
  const double sum = vsd::rounded(a * a) + vsd::rounded(b * b);
  return std::sqrt(sum + vsd::rounded(depth * depth));
}

/// (i - c) / f for i = 0..n-1: the integer pixel coordinates (no +0.5) as misc.py uses them.
inline std::vector<double> ray_coordinates(TensorIndex n, double c, double f) {
  std::vector<double> out(static_cast<std::size_t>(n));
  for (TensorIndex i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = (static_cast<double>(i) - c) / f;
  return out;
}

}  // namespace vsd
}  // namespace detail

/// numpy.arange(start, stop, step) in float64: n = ceil((stop - start) / step) values,
/// v_0 = start, v_1 = start + step, and v_i = start + i * d for i >= 2 with
/// d = v_1 - v_0 (numpy's fill rule, which is why arange(0.05, 0.51, 0.05)[5] is 0.3 and
/// not 0.05 * 6 = 0.30000000000000004). Returns an empty vector where numpy returns an
/// empty array (n <= 0) and also, instead of raising, for a zero or non-finite argument or
/// more than 2^30 values.
inline std::vector<double> numpy_arange(double start, double stop, double step) {
  std::vector<double> out;
  if (!(std::isfinite(start) && std::isfinite(stop) && std::isfinite(step)) || step == 0.0) return out;
  const double length = std::ceil((stop - start) / step);
  if (!(length > 0.0 && length <= 0x1p30)) return out;
  const std::size_t n = static_cast<std::size_t>(length);
  out.resize(n);
  out[0] = start;
  if (n == 1) return out;
  out[1] = start + step;
  const double d = out[1] - out[0];
  for (std::size_t i = 2; i < n; ++i) out[i] = start + detail::vsd::rounded(static_cast<double>(i) * d);
  return out;
}

/// BOP19's VSD taus (eval_bop19_pose.py: np.arange(0.05, 0.51, 0.05)), also its VSD and
/// MSSD correctness thresholds: 0.05, 0.1, 0.15000000000000002, 0.2, 0.25, 0.3,
/// 0.35000000000000003, 0.4, 0.45, 0.5.
inline std::vector<double> bop19_vsd_taus() { return numpy_arange(0.05, 0.51, 0.05); }

/// bop_toolkit's misc.overlapping_sphere_projections: whether the (approximate) image discs
/// of two spheres of `radius` centred at the camera-frame points `t_est` and `t_gt` overlap,
/// measured on the normalised image plane:
///   || (x_e, y_e) / z_e - (x_g, y_g) / z_g ||  <  radius * (1 / z_e + 1 / z_g)   (strict).
/// False when either z is 0 (and whenever a value is NaN). Computed in double; no other
/// checks (a negative z is used as is, as bop_toolkit does).
template <typename Scalar>
bool overlapping_sphere_projections(double radius, const Eigen::Matrix<Scalar, 3, 1>& t_est,
                                    const Eigen::Matrix<Scalar, 3, 1>& t_gt) {
  const double xe = static_cast<double>(t_est.x()), ye = static_cast<double>(t_est.y());
  const double ze = static_cast<double>(t_est.z());
  const double xg = static_cast<double>(t_gt.x()), yg = static_cast<double>(t_gt.y());
  const double zg = static_cast<double>(t_gt.z());
  if (ze == 0.0 || zg == 0.0) return false;
  const double dx = xe / ze - xg / zg;
  const double dy = ye / ze - yg / zg;
  const double proj_dist = std::sqrt(dx * dx + dy * dy);
  return proj_dist < radius * (1.0 / ze + 1.0 / zg);
}

namespace detail {
namespace vsd {

/// Each pixel's normalised ray (x', y'): separable rows and columns for a pinhole camera
/// (bop_toolkit's arithmetic exactly), per pixel through the lens for a lens model (pixels
/// the model cannot undistort get the ray (0, 0), i.e. distance = |depth|; a renderer
/// leaves them empty).
struct VsdRays {
  std::vector<double> xs, ys;  ///< pinhole: per column, per row; lens: per pixel (row-major)
  bool per_pixel = false;
  TensorIndex cols = 0;
  double x(TensorIndex r, TensorIndex c) const {
    return per_pixel ? xs[static_cast<std::size_t>(r * cols + c)] : xs[static_cast<std::size_t>(c)];
  }
  double y(TensorIndex r, TensorIndex c) const {
    return per_pixel ? ys[static_cast<std::size_t>(r * cols + c)] : ys[static_cast<std::size_t>(r)];
  }
};

template <typename Camera>
VsdRays rays(const Camera& camera, TensorIndex rows, TensorIndex cols) {
  using Scalar = typename Camera::scalar_type;
  VsdRays rays;
  rays.cols = cols;
  if constexpr (Camera::is_distorted) {
    rays.per_pixel = true;
    rays.xs.assign(static_cast<std::size_t>(rows * cols), 0.0);
    rays.ys.assign(static_cast<std::size_t>(rows * cols), 0.0);
    for (TensorIndex r = 0; r < rows; ++r)
      for (TensorIndex c = 0; c < cols; ++c) {
        Eigen::Matrix<Scalar, 2, 1> xn = Eigen::Matrix<Scalar, 2, 1>::Zero();
        if (!camera.undistort_point(Eigen::Matrix<Scalar, 2, 1>(static_cast<Scalar>(c), static_cast<Scalar>(r)), xn))
          continue;
        rays.xs[static_cast<std::size_t>(r * cols + c)] = static_cast<double>(xn.x());
        rays.ys[static_cast<std::size_t>(r * cols + c)] = static_cast<double>(xn.y());
      }
  } else {
    rays.xs = vsd::ray_coordinates(cols, static_cast<double>(camera.cx), static_cast<double>(camera.fx));
    rays.ys = vsd::ray_coordinates(rows, static_cast<double>(camera.cy), static_cast<double>(camera.fy));
  }
  return rays;
}

}  // namespace vsd
}  // namespace detail

/// bop_toolkit's misc.depth_im_to_dist_im_fast: the distance image of a depth image,
///   out[r * W + c] = sqrt((x' d)^2 + (y' d)^2 + d^2),  x' = (c - cx) / fx,  y' = (r - cy) / fy,
/// d = double(depth(r, c)), in float64, with integer pixel coordinates (column c, row r, no
/// +0.5). A zero depth gives 0; NaN and infinity propagate. `out` is resized to H * W
/// (row-major). Errors (InvalidArgument, `out` untouched): a view that fails validate_view(),
/// an invalid camera.
template <typename T, typename Scalar, template <typename> class CameraT>
Status depth_to_distance(const TensorView<T, 2>& depth, const CameraT<Scalar>& camera, std::vector<double>& out) {
  if (Status s = validate_view(depth, "depth_to_distance: depth"); !s) return s;
  if (Status s = camera.validate(); !s) return Status(s.error().code, "depth_to_distance: " + s.error().message);
  const TensorIndex rows = depth.extent(0), cols = depth.extent(1);
  const detail::vsd::VsdRays rays = detail::vsd::rays(camera, rows, cols);
  out.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), 0.0);
  for (TensorIndex r = 0; r < rows; ++r)
    for (TensorIndex c = 0; c < cols; ++c)
      out[static_cast<std::size_t>(r * cols + c)] =
          detail::vsd::distance(static_cast<double>(depth(r, c)), rays.x(r, c), rays.y(r, c));
  return Status::ok();
}

/// The VSD settings. The defaults are BOP19's for every dataset except ITODD, which BOP
/// evaluates with delta = 5.
struct VsdOptions {
  /// Visibility tolerance, in the depth images' units (mm): a model pixel is visible when
  /// its distance exceeds the measured one by at most delta (compared in float32).
  double delta = 15;
  /// Misalignment tolerances; one error per tau. With normalized_by_diameter they are
  /// fractions of the diameter, otherwise depth units.
  std::vector<double> taus = bop19_vsd_taus();
  /// Divide the distance differences by the diameter before comparing with tau (BOP19).
  bool normalized_by_diameter = true;
};

/// VSD (see the file comment), one error in [0, 1] per options.taus entry, in that order.
///  - depth_test: the measured depth in model units (mm), 0 = no measurement; pass what
///    bop_toolkit computes, float32(depth png) * depth_scale in float32. NaN and infinity
///    count as missing (0).
///  - depth_est, depth_gt: the depth (camera-frame Z, not distance) of the model rendered at
///    the estimated and the true pose, 0 = background.
/// All three are [H, W] views of the same extents, any strides, any element type that
/// static_casts to double (float, double, uint16_t, ...); `camera` is the test image's K.
/// `diameter` is the object's (models_info.json); it is checked even when
/// normalized_by_diameter is false (it is then unused). Negative depths are used as is:
/// their distance is |d| * sqrt(x'^2 + y'^2 + 1), as in bop_toolkit.
/// Errors (InvalidArgument): a view that fails validate_view(), extents that differ, an
/// invalid camera, a diameter that is not finite and > 0, a delta that is not finite and
/// >= 0, no taus or a tau that is not finite and > 0, a NaN or infinite rendered depth
/// (or one whose distance overflows).
template <typename TT, typename TE, typename TG, typename Scalar, template <typename> class CameraT>
Expected<std::vector<double>> vsd_error(const TensorView<TT, 2>& depth_test, const TensorView<TE, 2>& depth_est,
                                        const TensorView<TG, 2>& depth_gt, const CameraT<Scalar>& camera,
                                        double diameter, const VsdOptions& options = {}) {
  if (Status s = validate_view(depth_test, "vsd_error: depth_test"); !s) return s.error();
  if (Status s = validate_view(depth_est, "vsd_error: depth_est"); !s) return s.error();
  if (Status s = validate_view(depth_gt, "vsd_error: depth_gt"); !s) return s.error();
  const TensorIndex rows = depth_test.extent(0), cols = depth_test.extent(1);
  const auto shape = [](TensorIndex h, TensorIndex w) { return std::to_string(h) + "x" + std::to_string(w); };
  if (depth_est.extent(0) != rows || depth_est.extent(1) != cols)
    return Error{ErrorCode::InvalidArgument,
                 "vsd_error: depth_est is " + shape(depth_est.extent(0), depth_est.extent(1)) + " but depth_test is " +
                     shape(rows, cols) + " (the three depth images must have the same extents)"};
  if (depth_gt.extent(0) != rows || depth_gt.extent(1) != cols)
    return Error{ErrorCode::InvalidArgument, "vsd_error: depth_gt is " + shape(depth_gt.extent(0), depth_gt.extent(1)) +
                                                 " but depth_test is " + shape(rows, cols) +
                                                 " (the three depth images must have the same extents)"};
  if (Status s = camera.validate(); !s)
    return Error{ErrorCode::InvalidArgument, "vsd_error: camera: " + s.error().message};
  if (!(std::isfinite(diameter) && diameter > 0.0))
    return Error{ErrorCode::InvalidArgument,
                 "vsd_error: diameter must be finite and > 0 (got " + std::to_string(diameter) + ")"};
  if (!(std::isfinite(options.delta) && options.delta >= 0.0))
    return Error{ErrorCode::InvalidArgument,
                 "vsd_error: options.delta must be finite and >= 0 (got " + std::to_string(options.delta) + ")"};
  const std::vector<double>& taus = options.taus;
  if (taus.empty()) return Error{ErrorCode::InvalidArgument, "vsd_error: options.taus is empty"};
  for (std::size_t k = 0; k < taus.size(); ++k)
    if (!(std::isfinite(taus[k]) && taus[k] > 0.0))
      return Error{ErrorCode::InvalidArgument, "vsd_error: options.taus[" + std::to_string(k) +
                                                   "] must be finite and > 0 (got " + std::to_string(taus[k]) + ")"};

  const detail::vsd::VsdRays rays = detail::vsd::rays(camera, rows, cols);
  // bop_toolkit compares a float32 difference with the Python float delta, which numpy
  // converts to float32.
  const float delta = detail::vsd::to_float32(options.delta);
  const auto rendered_error = [](const char* name, TensorIndex r, TensorIndex c) {
    return Error{ErrorCode::InvalidArgument, std::string("vsd_error: ") + name + " is not finite at row " +
                                                 std::to_string(r) + ", column " + std::to_string(c) +
                                                 " (or its distance overflows); rendered depths must be finite, "
                                                 "0 = background"};
  };

  std::vector<std::int64_t> costly(taus.size(), 0);  // intersection pixels with dist >= tau
  std::int64_t inter = 0, uni = 0;
  for (TensorIndex r = 0; r < rows; ++r) {
    for (TensorIndex c = 0; c < cols; ++c) {
      const double x_ray = rays.x(r, c), y_ray = rays.y(r, c);
      const double dist_est = detail::vsd::distance(static_cast<double>(depth_est(r, c)), x_ray, y_ray);
      if (!std::isfinite(dist_est)) return rendered_error("depth_est", r, c);
      const double dist_gt = detail::vsd::distance(static_cast<double>(depth_gt(r, c)), x_ray, y_ray);
      if (!std::isfinite(dist_gt)) return rendered_error("depth_gt", r, c);
      double dist_test = detail::vsd::distance(static_cast<double>(depth_test(r, c)), x_ray, y_ray);
      if (!std::isfinite(dist_test)) dist_test = 0.0;  // NaN / inf measurement = missing

      // The differences are rounded to float32 by storing them (no excess precision).
      const bool test_missing = dist_test == 0.0;
      const float test_f = detail::vsd::to_float32(dist_test);
      const float diff_gt = detail::vsd::to_float32(dist_gt) - test_f;
      const float diff_est = detail::vsd::to_float32(dist_est) - test_f;
      const bool visib_gt = dist_gt > 0.0 && (diff_gt <= delta || test_missing);
      const bool visib_est = (dist_est > 0.0 && (diff_est <= delta || test_missing)) || (visib_gt && dist_est > 0.0);
      if (!(visib_gt || visib_est)) continue;
      ++uni;
      if (!(visib_gt && visib_est)) continue;
      ++inter;
      double dist = std::abs(dist_gt - dist_est);
      if (options.normalized_by_diameter) dist /= diameter;
      for (std::size_t k = 0; k < taus.size(); ++k)
        if (dist >= taus[k]) ++costly[k];
    }
  }

  std::vector<double> errors(taus.size(), 1.0);
  if (uni == 0) return errors;
  const std::int64_t complement = uni - inter;
  for (std::size_t k = 0; k < taus.size(); ++k)
    errors[k] = static_cast<double>(costly[k] + complement) / static_cast<double>(uni);
  return errors;
}

/// Compiled mode: see HEATPOSE_INSTANTIATE_VSD; per test-depth type (float, or uint16 in mm).
#define HEATPOSE_INSTANTIATE_VSD_DEPTH(EXTERN, S, D)                                                       \
  EXTERN template Status depth_to_distance(const TensorView<const D, 2>&, const PinholeCamera<S>&,         \
                                           std::vector<double>&);                                          \
  EXTERN template Expected<std::vector<double>> vsd_error(                                                 \
      const TensorView<const D, 2>&, const TensorView<const float, 2>&, const TensorView<const float, 2>&, \
      const PinholeCamera<S>&, double, const VsdOptions&);
/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double (pinhole cameras: the renders' model), are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_VSD(EXTERN, S)                                                  \
  EXTERN template bool overlapping_sphere_projections(double, const Eigen::Matrix<S, 3, 1>&, \
                                                      const Eigen::Matrix<S, 3, 1>&);        \
  HEATPOSE_INSTANTIATE_VSD_DEPTH(EXTERN, S, float)                                           \
  HEATPOSE_INSTANTIATE_VSD_DEPTH(EXTERN, S, std::uint16_t)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_VSD(extern, float)
HEATPOSE_INSTANTIATE_VSD(extern, double)
#endif

}  // namespace heatpose
