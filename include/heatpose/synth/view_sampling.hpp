// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file synth/view_sampling.hpp
/// `ViewSamplingOptions`: how a synthetic view of an object is drawn, shared by the frames of
/// make_frame (scene.hpp) and the training crops of make_training_sample (training.hpp): the
/// object's distance and lateral offset, the detection box's jitter, the crop's padding, and
/// how many poses to try before giving up. `detail::draw_view_pose` draws one pose.
#pragma once

#include <cmath>
#include <random>
#include <string>

#include <Eigen/Core>

#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/synth/random.hpp"

namespace heatpose {
namespace synth {

template <typename Scalar>
struct ViewSamplingOptions {
  Scalar z_min = Scalar(600);  ///< object distance range, model units (mm)
  Scalar z_max = Scalar(1100);
  Scalar lateral = Scalar(0.15);       ///< |x|, |y| of the object origin <= lateral * z
  Scalar box_jitter = Scalar(0.05);    ///< detection error, fraction of the box size
  Scalar crop_padding = Scalar(1.15);  ///< crop = jittered box * padding, square
  int max_attempts = 20;               ///< resample poses that leave the image

  /// InvalidArgument "<who>: <field> ..." unless 0 < z_min <= z_max < inf, lateral and
  /// box_jitter in [0, 1), crop_padding in [1, 10), max_attempts >= 1.
  Status validate(const char* who) const {
    const std::string name = who;
    if (!(z_min > 0 && z_max >= z_min && std::isfinite(z_max)))
      return Status(ErrorCode::InvalidArgument, name + ": z_min and z_max must satisfy 0 < z_min <= z_max < inf");
    if (!(lateral >= 0 && lateral < 1)) return Status(ErrorCode::InvalidArgument, name + ": lateral must be in [0, 1)");
    if (!(box_jitter >= 0 && box_jitter < 1))
      return Status(ErrorCode::InvalidArgument, name + ": box_jitter must be in [0, 1)");
    if (!(crop_padding >= 1 && crop_padding < 10))
      return Status(ErrorCode::InvalidArgument, name + ": crop_padding must be in [1, 10)");
    if (max_attempts < 1) return Status(ErrorCode::InvalidArgument, name + ": max_attempts must be >= 1");
    return Status::ok();
  }
};

namespace detail {

/// One pose of a view: z uniform in [z_min, z_max], x and y uniform in +-lateral z, a uniform
/// rotation (in this order of draws).
template <typename Scalar, typename Rng>
Pose<Scalar> draw_view_pose(const ViewSamplingOptions<Scalar>& options, Rng& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Scalar z = options.z_min + (options.z_max - options.z_min) * static_cast<Scalar>(unit(rng));
  const Scalar x = (Scalar(2) * static_cast<Scalar>(unit(rng)) - 1) * options.lateral * z;
  const Scalar y = (Scalar(2) * static_cast<Scalar>(unit(rng)) - 1) * options.lateral * z;
  return Pose<Scalar>(random_rotation<Scalar>(rng), Eigen::Matrix<Scalar, 3, 1>(x, y, z));
}

}  // namespace detail
}  // namespace synth
}  // namespace heatpose
