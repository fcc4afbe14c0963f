// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/crop.hpp
/// `CropTransform<Scalar>`: the exact map between image pixels and the pixels of the crop a
/// network sees (the detected box, padded, resized to e.g. 256x256).
///
/// Pixel-centre convention everywhere (integer coordinates are pixel centres). The crop
/// covers the image region [left, left + W / sx] x [top, top + H / sy] (continuous
/// coordinates, pixel edges at half-integers), and its W x H pixels span [-0.5, W - 0.5]:
///
///     x_crop = (x_img - left) * sx - 0.5        x_img = (x_crop + 0.5) / sx + left
///     y_crop = (y_img - top)  * sy - 0.5        y_img = (y_crop + 0.5) / sy + top
///
/// A pinhole camera seen through the crop is again a pinhole camera (crop_camera()), so PnP
/// can run in either frame and give the same pose.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"

namespace heatpose {

/// An axis-aligned box: top-left corner (x, y) and size (w, h), in image pixels. Detectors
/// that give corners (x1, y1, x2, y2) or a centre and size: from_corners / from_centre (a
/// corner box read as (x, y, w, h) gives a crop larger than the network's and a wrong pose).
template <typename Scalar>
struct Box {
  Scalar x = 0;
  Scalar y = 0;
  Scalar w = 0;
  Scalar h = 0;
  static Box from_corners(Scalar x1, Scalar y1, Scalar x2, Scalar y2) { return Box{x1, y1, x2 - x1, y2 - y1}; }
  static Box from_centre(Scalar cx, Scalar cy, Scalar width, Scalar height) {
    return Box{cx - width / 2, cy - height / 2, width, height};
  }
  Scalar center_x() const { return x + w / 2; }
  Scalar center_y() const { return y + h / 2; }
};

/// How the crop region is shaped from the box.
enum class CropAspect {
  /// Grow the shorter side of the box (about its centre) so the region has the output's
  /// aspect ratio: a square crop for a square network input, as the method does. No
  /// distortion: sx == sy.
  Keep,
  /// Use the (padded) box as it is: the image is stretched to the output size, sx != sy.
  Stretch,
};

/// Where the detector puts pixel coordinates.
enum class BoxOrigin {
  /// (x, y) of the box in heatpose's convention: pixel centres at integers, so the image
  /// spans [-0.5, W - 0.5].
  PixelCentre,
  /// Pixel corners at integers, the image spans [0, W] (many detectors, and
  /// torchvision's roi_align with aligned=True): the box is shifted by -0.5 on reading.
  PixelCorner,
};

template <typename Scalar>
struct CropOptions {
  int output_width = 256;   ///< network input width in pixels
  int output_height = 256;  ///< network input height in pixels
  Scalar padding = 1;       ///< the region is the box scaled by this factor about its centre
  CropAspect aspect = CropAspect::Keep;
  BoxOrigin origin = BoxOrigin::PixelCentre;
};

template <typename Scalar>
class CropTransform {
 public:
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Matrix2 = Eigen::Matrix<Scalar, 2, 2>;
  using Matrix2X = Eigen::Matrix<Scalar, 2, Eigen::Dynamic>;

  /// The identity: crop == image (width x height).
  CropTransform() = default;

  /// Direct construction from the region's top-left edge (image px, continuous), the scale
  /// (crop px per image px) and the output size. Preconditions: finite, scales > 0, sizes > 0.
  CropTransform(Scalar left, Scalar top, Scalar scale_x, Scalar scale_y, int width, int height)
      : left_(left), top_(top), sx_(scale_x), sy_(scale_y), width_(width), height_(height) {
    HEATPOSE_ASSERT(scale_x > 0 && scale_y > 0 && width > 0 && height > 0,
                    "CropTransform: scales and sizes must be positive");
  }

  /// The crop a detection box gives. Fails for a non-finite box, a box of zero or negative
  /// size, a non-positive padding or output size, or a box so large or small that the crop's
  /// scale or edges are not finite and positive.
  static Expected<CropTransform> from_box(const Box<Scalar>& box, const CropOptions<Scalar>& options = {});

  Scalar left() const { return left_; }   ///< region's left edge, image px (continuous)
  Scalar top() const { return top_; }     ///< region's top edge, image px (continuous)
  Scalar scale_x() const { return sx_; }  ///< crop px per image px along x
  Scalar scale_y() const { return sy_; }  ///< crop px per image px along y
  int width() const { return width_; }    ///< crop width in px
  int height() const { return height_; }  ///< crop height in px
  /// The region of the image the crop covers, in image px (pixel-centre convention).
  Box<Scalar> region() const {
    return Box<Scalar>{left_, top_, static_cast<Scalar>(width_) / sx_, static_cast<Scalar>(height_) / sy_};
  }

  Vector2 image_to_crop(const Vector2& p_img) const {
    return Vector2((p_img.x() - left_) * sx_ - Scalar(0.5), (p_img.y() - top_) * sy_ - Scalar(0.5));
  }
  Vector2 crop_to_image(const Vector2& p_crop) const {
    return Vector2((p_crop.x() + Scalar(0.5)) / sx_ + left_, (p_crop.y() + Scalar(0.5)) / sy_ + top_);
  }

  /// 2xN versions.
  template <typename Derived>
  Matrix2X image_to_crop(const Eigen::MatrixBase<Derived>& p_img) const {
    HEATPOSE_ASSERT(p_img.rows() == 2, "CropTransform::image_to_crop: points must be 2xN");
    return map_columns(p_img, [this](const Vector2& p) { return image_to_crop(p); });
  }
  template <typename Derived>
  Matrix2X crop_to_image(const Eigen::MatrixBase<Derived>& p_crop) const {
    HEATPOSE_ASSERT(p_crop.rows() == 2, "CropTransform::crop_to_image: points must be 2xN");
    return map_columns(p_crop, [this](const Vector2& p) { return crop_to_image(p); });
  }

  /// A 2x2 covariance of a crop-px position, expressed in image px: J C J^T, J = diag(1/sx, 1/sy).
  Matrix2 crop_to_image_covariance(const Matrix2& cov_crop) const {
    const Scalar jx = Scalar(1) / sx_, jy = Scalar(1) / sy_;
    Matrix2 out;  // J C J for diagonal J, kept exactly symmetric
    out(0, 0) = jx * jx * cov_crop(0, 0);
    out(1, 1) = jy * jy * cov_crop(1, 1);
    out(0, 1) = out(1, 0) = jx * jy * Scalar(0.5) * (cov_crop(0, 1) + cov_crop(1, 0));
    return out;
  }

  /// The intrinsics of the crop: projecting with it gives crop px directly.
  ///     fx' = fx sx,  cx' = (cx - left) sx - 0.5   (and the same in y)
  PinholeCamera<Scalar> crop_camera(const PinholeCamera<Scalar>& camera) const {
    return PinholeCamera<Scalar>{camera.fx * sx_, camera.fy * sy_, (camera.cx - left_) * sx_ - Scalar(0.5),
                                 (camera.cy - top_) * sy_ - Scalar(0.5)};
  }
  /// A lens model's crop (OpenCvCamera, FisheyeCamera): the same lens, the crop's
  /// intrinsics (distortion acts on normalised coordinates, the crop on pixels).
  template <template <typename> class CameraT, typename = detail::EnableIfDistorted<CameraT<Scalar>>>
  CameraT<Scalar> crop_camera(const CameraT<Scalar>& camera) const {
    return camera.with_pinhole(crop_camera(camera.pinhole()));
  }

 private:
  /// f applied to each column of the 2xN `points`, cast to Scalar.
  template <typename Derived, typename F>
  static Matrix2X map_columns(const Eigen::MatrixBase<Derived>& points, const F& f) {
    Matrix2X out(2, points.cols());
    for (Eigen::Index i = 0; i < points.cols(); ++i) out.col(i) = f(Vector2(points.col(i).template cast<Scalar>()));
    return out;
  }

  Scalar left_ = Scalar(-0.5);
  Scalar top_ = Scalar(-0.5);
  Scalar sx_ = 1;
  Scalar sy_ = 1;
  int width_ = 1;
  int height_ = 1;
};

template <typename Scalar>
auto CropTransform<Scalar>::from_box(const Box<Scalar>& box, const CropOptions<Scalar>& options)
    -> Expected<CropTransform> {
  if (!(std::isfinite(box.x) && std::isfinite(box.y) && std::isfinite(box.w) && std::isfinite(box.h)))
    return Error{ErrorCode::InvalidArgument, "CropTransform::from_box: non-finite box"};
  if (!(box.w > 0 && box.h > 0))
    return Error{ErrorCode::InvalidArgument, "CropTransform::from_box: box has zero or negative size"};
  if (!(std::isfinite(options.padding) && options.padding > 0))
    return Error{ErrorCode::InvalidArgument, "CropTransform::from_box: padding must be positive"};
  if (options.output_width <= 0 || options.output_height <= 0)
    return Error{ErrorCode::InvalidArgument, "CropTransform::from_box: output size must be positive"};
  const Scalar shift = options.origin == BoxOrigin::PixelCorner ? Scalar(-0.5) : Scalar(0);
  const Scalar cx = box.center_x() + shift;
  const Scalar cy = box.center_y() + shift;
  const Scalar out_w = static_cast<Scalar>(options.output_width);
  const Scalar out_h = static_cast<Scalar>(options.output_height);
  Scalar region_w = box.w;
  Scalar region_h = box.h;
  if (options.aspect == CropAspect::Keep) {
    region_w = std::max(box.w, box.h * out_w / out_h);
    region_h = region_w * out_h / out_w;
  }
  region_w *= options.padding;
  region_h *= options.padding;
  const Scalar left = cx - region_w / 2, top = cy - region_h / 2, sx = out_w / region_w, sy = out_h / region_h;
  if (!(std::isfinite(left) && std::isfinite(top) && std::isfinite(sx) && std::isfinite(sy) && sx > 0 && sy > 0))
    return Error{ErrorCode::InvalidArgument,
                 "CropTransform::from_box: the box is too large or too small for a finite crop scale"};
  return CropTransform(left, top, sx, sy, options.output_width, options.output_height);
}

using CropTransformF = CropTransform<float>;
using CropTransformD = CropTransform<double>;

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_CROP(EXTERN, S) \
  EXTERN template Expected<CropTransform<S>> CropTransform<S>::from_box(const Box<S>&, const CropOptions<S>&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_CROP(extern, float)
HEATPOSE_INSTANTIATE_CROP(extern, double)
#endif

}  // namespace heatpose
