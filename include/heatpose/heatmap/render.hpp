// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file heatmap/render.hpp
/// `render_heatmaps`: Gaussian training targets, one map per keypoint, written into the
/// caller's tensor (HeatNet paper, eq. 1; the usual heatmap-regression target):
///
///     H_k(x, y) = exp(-((x - x_k)^2 + (y - y_k)^2) / (2 sigma^2))
///
/// in heatmap px, where (x_k, y_k) = codec.crop_to_heatmap(keypoint k in crop px) is the
/// exact sub-pixel position. Values are written only in the square window
/// |x - x_k| <= truncation * sigma, |y - y_k| <= truncation * sigma; the rest of the map is 0.
/// The Gaussian is separable, so the window costs one exp per row and per column.
///
/// CenterNet-style targets (`HeatmapTargetOptions::peak_on_pixel`): the Gaussian is centred on the
/// nearest pixel instead, so one pixel is exactly 1 (focal-loss positives are pixels equal
/// to 1), and the sub-pixel remainder is returned as `offset_hm` (CenterNet's offset target).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/tensor_view.hpp"
#include "heatpose/heatmap/grid.hpp"

namespace heatpose {

/// The style of the training targets (how a keypoint becomes a map; the geometry is the codec's).
struct HeatmapTargetOptions {
  /// Centre each Gaussian on the nearest pixel (value exactly 1 there), CenterNet style.
  bool peak_on_pixel = false;
};

/// What render_heatmaps did for one keypoint.
template <typename Scalar>
struct RenderedKeypoint {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  /// 1 when the keypoint lies on the map ([-0.5, W - 0.5] x [-0.5, H - 0.5] in heatmap px);
  /// otherwise the largest value written (its tail reaches the map), 0 when the window
  /// misses the map or the keypoint is not finite (the map is then all zero).
  Scalar visibility = 0;
  /// Where the Gaussian is centred, heatmap px (the rounded position with peak_on_pixel).
  Vector2 center_hm = Vector2::Zero();
  /// Sub-pixel position minus center_hm (zero unless peak_on_pixel), heatmap px.
  Vector2 offset_hm = Vector2::Zero();
};
using RenderedKeypointF = RenderedKeypoint<float>;
using RenderedKeypointD = RenderedKeypoint<double>;

namespace detail {
namespace heatmap {

/// Writes zeros over one [H, W] map with any strides.
inline void zero_map(float* map, TensorIndex height, TensorIndex width, TensorIndex stride_y, TensorIndex stride_x) {
  for (TensorIndex y = 0; y < height; ++y) {
    float* row = map + y * stride_y;
    if (stride_x == 1) {
      std::fill_n(row, width, 0.0f);
    } else {
      for (TensorIndex x = 0; x < width; ++x) row[x * stride_x] = 0.0f;
    }
  }
}

/// The constants of heatmap::gaussian_row for one sigma, computed once per render call.
struct GaussianRowConstants {
  double inv_two_var = 0;  // 1 / (2 sigma^2)
  double q = 0;            // exp(-1 / sigma^2): how the step ratio shrinks per pixel
  explicit GaussianRowConstants(double sigma)
      : inv_two_var(1.0 / (2.0 * sigma * sigma)), q(std::exp(-2.0 * inv_two_var)) {}
};

/// g[i] = exp(-(first + i - c)^2 / (2 sigma^2)) for i in [0, count), with 2 exps instead of
/// `count`: exact at the pixel nearest c, then outwards by the ratio recurrence
/// g(x + 1) / g(x) = exp(-(2 (x - c) + 1) / (2 sigma^2)), whose ratio shrinks by q per step;
/// the first backward ratio is q over the first forward one. In double: 20 steps lose
/// < 1e-14 relative. Returns the largest value, g at the nearest pixel (both ratios <= 1).
inline float gaussian_row(double c, const GaussianRowConstants& k, TensorIndex first, TensorIndex count, float* g) {
  const TensorIndex nearest = std::clamp<TensorIndex>(static_cast<TensorIndex>(std::lround(c)) - first, 0, count - 1);
  const double d0 = static_cast<double>(first + nearest) - c;
  const double g0 = std::exp(-d0 * d0 * k.inv_two_var);
  g[nearest] = static_cast<float>(g0);
  const double forward = std::exp(-(2.0 * d0 + 1.0) * k.inv_two_var);  // g(x + 1) / g(x)
  double value = g0, ratio = forward;
  for (TensorIndex i = nearest + 1; i < count; ++i) {
    value *= ratio;
    ratio *= k.q;
    g[i] = static_cast<float>(value);
  }
  value = g0;
  ratio = k.q / forward;  // g(x - 1) / g(x) = exp(-(1 - 2 (x - c)) / (2 sigma^2))
  for (TensorIndex i = nearest - 1; i >= 0; --i) {
    value *= ratio;
    ratio *= k.q;
    g[i] = static_cast<float>(value);
  }
  return g[nearest];
}

/// Renders one Gaussian centred at (cx, cy) heatmap px into a zeroed [H, W] map; returns the
/// largest value written (0 if none). `gx`, `gy` are scratch of at least W and H entries.
template <typename Scalar>
Scalar render_one(float* map, TensorIndex height, TensorIndex width, TensorIndex stride_y, TensorIndex stride_x,
                  Scalar cx, Scalar cy, const GaussianRowConstants& constants, Scalar radius, float* gx, float* gy) {
  const Scalar x_lo = std::max(Scalar(0), std::ceil(cx - radius));
  const Scalar x_hi = std::min(static_cast<Scalar>(width - 1), std::floor(cx + radius));
  const Scalar y_lo = std::max(Scalar(0), std::ceil(cy - radius));
  const Scalar y_hi = std::min(static_cast<Scalar>(height - 1), std::floor(cy + radius));
  if (!(x_lo <= x_hi && y_lo <= y_hi)) return Scalar(0);
  const TensorIndex x0 = static_cast<TensorIndex>(x_lo), x1 = static_cast<TensorIndex>(x_hi);
  const TensorIndex y0 = static_cast<TensorIndex>(y_lo), y1 = static_cast<TensorIndex>(y_hi);
  const float max_x = heatmap::gaussian_row(static_cast<double>(cx), constants, x0, x1 - x0 + 1, gx);
  const float max_y = heatmap::gaussian_row(static_cast<double>(cy), constants, y0, y1 - y0 + 1, gy);
  for (TensorIndex y = y0; y <= y1; ++y) {
    float* row = map + y * stride_y;
    const float wy = gy[y - y0];
    if (stride_x == 1) {
      for (TensorIndex x = x0; x <= x1; ++x) row[x] = wy * gx[x - x0];
    } else {
      for (TensorIndex x = x0; x <= x1; ++x) row[x * stride_x] = wy * gx[x - x0];
    }
  }
  return static_cast<Scalar>(max_x * max_y);
}

/// Renders keypoint columns [first, first + K) into the [K, H, W] view.
template <typename Scalar, typename Derived>
void render_maps(const HeatmapGrid<Scalar>& codec, const Eigen::MatrixBase<Derived>& keypoints_crop, Eigen::Index first,
                 const TensorView<float, 3>& out, const HeatmapTargetOptions& options,
                 RenderedKeypoint<Scalar>* results) {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  const TensorIndex num_maps = out.extent(0), height = out.extent(1), width = out.extent(2);
  const Scalar radius = codec.truncation * codec.sigma;
  const GaussianRowConstants constants(static_cast<double>(codec.sigma));
  // Scratch for the separable factors: the window is at most min(2r + 1, size) wide.
  std::vector<float> scratch;  // only when a window exceeds the stack buffer
  constexpr TensorIndex kStack = 256;
  float stack_gx[kStack], stack_gy[kStack];
  float* gx = stack_gx;
  float* gy = stack_gy;
  const TensorIndex need = std::max(width, height);
  if (need > kStack) {
    scratch.resize(static_cast<std::size_t>(2 * need));
    gx = scratch.data();
    gy = scratch.data() + need;
  }
  // One fill for a contiguous tensor (the common case), else map by map, row by row.
  const bool contiguous = out.is_contiguous();
  if (contiguous) std::fill_n(out.data(), num_maps * height * width, 0.0f);
  for (TensorIndex k = 0; k < num_maps; ++k) {
    float* map = out.data() + k * out.stride(0);
    if (!contiguous) heatmap::zero_map(map, height, width, out.stride(1), out.stride(2));
    const Eigen::Index column = first + static_cast<Eigen::Index>(k);
    const Vector2 xy_crop(static_cast<Scalar>(keypoints_crop(0, column)),
                          static_cast<Scalar>(keypoints_crop(1, column)));
    RenderedKeypoint<Scalar> result;
    if (std::isfinite(xy_crop.x()) && std::isfinite(xy_crop.y())) {
      const Vector2 xy_hm = codec.crop_to_heatmap(xy_crop);
      Vector2 center = xy_hm;
      if (options.peak_on_pixel) center = Vector2(std::round(xy_hm.x()), std::round(xy_hm.y()));
      result.center_hm = center;
      result.offset_hm = xy_hm - center;
      const Scalar peak = heatmap::render_one<Scalar>(map, height, width, out.stride(1), out.stride(2), center.x(),
                                                      center.y(), constants, radius, gx, gy);
      const Scalar half = Scalar(0.5);
      const bool on_map = xy_hm.x() >= -half && xy_hm.x() <= static_cast<Scalar>(width) - half && xy_hm.y() >= -half &&
                          xy_hm.y() <= static_cast<Scalar>(height) - half;
      result.visibility = on_map ? Scalar(1) : peak;
    } else {
      result.center_hm = result.offset_hm = Vector2::Constant(std::numeric_limits<Scalar>::quiet_NaN());
    }
    if (results != nullptr) results[k] = result;
  }
}

}  // namespace heatmap
}  // namespace detail

/// Renders one target per column of `keypoints_crop` (crop px) into `out`: [K, H, W] with
/// 2xK keypoints, or the batch [N, K, H, W] with 2 x (N K) keypoints (image n's keypoint k in
/// column n K + k). Any strides; the view must not alias itself; every element is written.
/// `results` (may be null) receives one entry per map, in the same order. Fails, writing
/// nothing, when the codec is invalid, the view is empty or null, H x W differs from the
/// codec's heatmap, or the keypoint count differs from the number of maps. A non-finite
/// keypoint gives an all-zero map, visibility 0. No heap allocation for maps up to 256 px wide.
template <typename Scalar, typename Derived, int Rank>
Status render_heatmaps(const HeatmapGrid<Scalar>& codec, const Eigen::MatrixBase<Derived>& keypoints_crop,
                       const TensorView<float, Rank>& out, const HeatmapTargetOptions& options,
                       typename detail::NonDeduced<RenderedKeypoint<Scalar>*>::type results) {
  static_assert(Rank == 3 || Rank == 4, "render_heatmaps: heatmaps are [K, H, W] or [N, K, H, W]");
  Status status = validate_view(out, "render_heatmaps: output");
  if (!status) return status;
  status = codec.check_maps(out.extent(Rank - 2), out.extent(Rank - 1), "render_heatmaps", "output maps");
  if (!status) return status;
  const TensorIndex images = Rank == 4 ? out.extent(0) : 1, per_image = out.extent(Rank - 3);
  if (keypoints_crop.rows() != 2 || static_cast<TensorIndex>(keypoints_crop.cols()) != images * per_image)
    return Status(ErrorCode::InvalidArgument, "render_heatmaps: keypoints are " +
                                                  std::to_string(keypoints_crop.rows()) + "x" +
                                                  std::to_string(keypoints_crop.cols()) + ", expected 2x" +
                                                  std::to_string(images * per_image) + " (one column per map)");
  for (TensorIndex n = 0; n < images; ++n) {
    RenderedKeypoint<Scalar>* image_results = results != nullptr ? results + n * per_image : nullptr;
    if constexpr (Rank == 4) {
      detail::heatmap::render_maps(codec, keypoints_crop, static_cast<Eigen::Index>(n * per_image), out[n], options,
                                   image_results);
    } else {
      detail::heatmap::render_maps(codec, keypoints_crop, 0, out, options, image_results);
    }
  }
  return Status::ok();
}

/// As above, returning one result per map.
template <typename Scalar, typename Derived, int Rank>
Expected<std::vector<RenderedKeypoint<Scalar>>> render_heatmaps(const HeatmapGrid<Scalar>& codec,
                                                                const Eigen::MatrixBase<Derived>& keypoints_crop,
                                                                const TensorView<float, Rank>& out,
                                                                const HeatmapTargetOptions& options = {}) {
  TensorIndex count = 1;
  for (int d = 0; d + 2 < Rank; ++d) count *= std::max<TensorIndex>(0, out.extent(d));
  std::vector<RenderedKeypoint<Scalar>> results(static_cast<std::size_t>(count));
  Status status = render_heatmaps(codec, keypoints_crop, out, options, results.data());
  if (!status) return status.error();
  return results;
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double and 2xN keypoints in a matrix of S, are
/// compiled once into heatpose_compiled (src/), and user translation units only declare them.
/// EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_RENDER_RANK(EXTERN, S, R)                                      \
  EXTERN template Status render_heatmaps<S, Eigen::Matrix<S, 2, Eigen::Dynamic>, R>(        \
      const HeatmapGrid<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 2, Eigen::Dynamic>>&, \
      const TensorView<float, R>&, const HeatmapTargetOptions&, RenderedKeypoint<S>*);      \
  EXTERN template Expected<std::vector<RenderedKeypoint<S>>>                                \
  render_heatmaps<S, Eigen::Matrix<S, 2, Eigen::Dynamic>, R>(                               \
      const HeatmapGrid<S>&, const Eigen::MatrixBase<Eigen::Matrix<S, 2, Eigen::Dynamic>>&, \
      const TensorView<float, R>&, const HeatmapTargetOptions&);
#define HEATPOSE_INSTANTIATE_RENDER(EXTERN, S)   \
  HEATPOSE_INSTANTIATE_RENDER_RANK(EXTERN, S, 3) \
  HEATPOSE_INSTANTIATE_RENDER_RANK(EXTERN, S, 4)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_RENDER(extern, float)
HEATPOSE_INSTANTIATE_RENDER(extern, double)
#endif

}  // namespace heatpose
