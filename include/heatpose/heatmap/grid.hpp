// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file heatmap/grid.hpp
/// `HeatmapGrid<Scalar>`: the codec's geometry, the one affine map between crop pixels (the
/// network input) and heatmap pixels (its output) with the target Gaussian's width, shared by
/// the target renderer (render.hpp) and the decoder (decode.hpp), so that a clean target
/// decodes back exactly where it was drawn. `HeatmapCodec` (codec.hpp) is this grid plus how
/// targets are drawn and how maps are read; every function here and in render.hpp /
/// decode.hpp takes either.
///
/// Pixel-centre convention on both grids (README, "Conventions"): integer coordinates are pixel
/// centres, a map of width W spans [-0.5, W - 0.5]. Per axis, with w = input size and
/// W = heatmap size:
///
///  - `Alignment::PixelArea` (default): heatmap pixel i covers crop pixels [s i, s (i + 1)),
///    s = w / W (the stride, 4 for 256 -> 64):
///        x_crop = s (x_hm + 0.5) - 0.5          x_hm = (x_crop + 0.5) / s - 0.5
///  - `Alignment::Corner` (UDP, Huang et al., CVPR 2020): the first and last pixel centres
///    of both grids coincide, s = (w - 1) / (W - 1):
///        x_crop = s x_hm                        x_hm = x_crop / s
///
/// `sigma` (the Gaussian's standard deviation) and `truncation` are in heatmap pixels and
/// sigmas respectively. The authors' reference code decodes with x_crop = 4 (x_hm + 0.5)
/// while drawing at x_hm = x_crop / 4, a 2 crop px bias; one codec object for both sides
/// makes that mismatch impossible.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/expected.hpp"

namespace heatpose {

/// How heatmap pixels sit on crop pixels (see the file comment for the formulas).
enum class Alignment {
  PixelArea,  ///< x_crop = s (x_hm + 0.5) - 0.5, s = input / heatmap (default)
  Corner,     ///< UDP: x_crop = s x_hm, s = (input - 1) / (heatmap - 1)
};

template <typename Scalar>
struct HeatmapGrid {
  static_assert(std::is_floating_point<Scalar>::value, "HeatmapGrid<Scalar>: Scalar must be float or double");
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Matrix2 = Eigen::Matrix<Scalar, 2, 2>;

  int input_width = 256;    ///< crop (network input) width, px
  int input_height = 256;   ///< crop height, px
  int heatmap_width = 64;   ///< heatmap width, px
  int heatmap_height = 64;  ///< heatmap height, px
  Scalar sigma = 2;         ///< Gaussian standard deviation, heatmap px (the training sigma)
  Alignment alignment = Alignment::PixelArea;
  Scalar truncation = 3;  ///< targets are drawn in the square |dx|, |dy| <= truncation * sigma

  /// Success when the sizes are >= 3 (a 3x3 stencil must fit) and, for Corner alignment,
  /// the input is >= 2 px; sigma and truncation finite and > 0.
  Status validate() const;

  /// validate(), then maps of `height` x `width` must be this grid's heatmap: InvalidArgument
  /// "<who>: <what> are HxW but the codec expects hxw" otherwise.
  Status check_maps(std::ptrdiff_t height, std::ptrdiff_t width, const char* who, const char* what) const;

  /// Crop px per heatmap px along x and y (the stride s of the formulas).
  Vector2 scale() const {
    if (alignment == Alignment::Corner)
      return Vector2(static_cast<Scalar>(input_width - 1) / static_cast<Scalar>(heatmap_width - 1),
                     static_cast<Scalar>(input_height - 1) / static_cast<Scalar>(heatmap_height - 1));
    return Vector2(static_cast<Scalar>(input_width) / static_cast<Scalar>(heatmap_width),
                   static_cast<Scalar>(input_height) / static_cast<Scalar>(heatmap_height));
  }

  /// Crop px -> heatmap px.
  Vector2 crop_to_heatmap(const Vector2& xy_crop) const {
    const Vector2 s = scale();
    if (alignment == Alignment::Corner) return Vector2(xy_crop.x() / s.x(), xy_crop.y() / s.y());
    return Vector2((xy_crop.x() + Scalar(0.5)) / s.x() - Scalar(0.5),
                   (xy_crop.y() + Scalar(0.5)) / s.y() - Scalar(0.5));
  }

  /// Heatmap px -> crop px.
  Vector2 heatmap_to_crop(const Vector2& xy_hm) const {
    const Vector2 s = scale();
    if (alignment == Alignment::Corner) return Vector2(xy_hm.x() * s.x(), xy_hm.y() * s.y());
    return Vector2(s.x() * (xy_hm.x() + Scalar(0.5)) - Scalar(0.5), s.y() * (xy_hm.y() + Scalar(0.5)) - Scalar(0.5));
  }

  /// A covariance of a heatmap-px position in crop px^2: S C S, S = diag(scale()).
  Matrix2 heatmap_to_crop_covariance(const Matrix2& cov_hm) const {
    const Vector2 s = scale();
    Matrix2 out;  // S C S for diagonal S, kept exactly symmetric
    out(0, 0) = s.x() * s.x() * cov_hm(0, 0);
    out(1, 1) = s.y() * s.y() * cov_hm(1, 1);
    out(0, 1) = out(1, 0) = s.x() * s.y() * Scalar(0.5) * (cov_hm(0, 1) + cov_hm(1, 0));
    return out;
  }
};

template <typename Scalar>
auto HeatmapGrid<Scalar>::check_maps(std::ptrdiff_t height, std::ptrdiff_t width, const char* who,
                                     const char* what) const -> Status {
  if (Status status = validate(); !status) return status;
  if (height != heatmap_height || width != heatmap_width)
    return Status(ErrorCode::InvalidArgument, std::string(who) + ": " + what + " are " + std::to_string(height) + "x" +
                                                  std::to_string(width) + " but the codec expects " +
                                                  std::to_string(heatmap_height) + "x" + std::to_string(heatmap_width));
  return Status::ok();
}

template <typename Scalar>
auto HeatmapGrid<Scalar>::validate() const -> Status {
  if (input_width < 1 || input_height < 1)
    return Status(ErrorCode::InvalidArgument, "HeatmapCodec: input size must be positive, got " +
                                                  std::to_string(input_width) + "x" + std::to_string(input_height));
  if (heatmap_width < 3 || heatmap_height < 3)
    return Status(ErrorCode::InvalidArgument, "HeatmapCodec: heatmap must be at least 3x3, got " +
                                                  std::to_string(heatmap_width) + "x" + std::to_string(heatmap_height));
  if (alignment == Alignment::Corner && (input_width < 2 || input_height < 2))
    return Status(ErrorCode::InvalidArgument, "HeatmapCodec: corner alignment needs an input of at least 2x2");
  if (!(std::isfinite(sigma) && sigma > 0))
    return Status(ErrorCode::InvalidArgument, "HeatmapCodec: sigma must be finite and > 0");
  if (!(std::isfinite(truncation) && truncation > 0))
    return Status(ErrorCode::InvalidArgument, "HeatmapCodec: truncation must be finite and > 0");
  return Status::ok();
}

using HeatmapGridF = HeatmapGrid<float>;
using HeatmapGridD = HeatmapGrid<double>;

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_GRID(EXTERN, S)               \
  EXTERN template Status HeatmapGrid<S>::validate() const; \
  EXTERN template Status HeatmapGrid<S>::check_maps(std::ptrdiff_t, std::ptrdiff_t, const char*, const char*) const;
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_GRID(extern, float)
HEATPOSE_INSTANTIATE_GRID(extern, double)
#endif

}  // namespace heatpose
