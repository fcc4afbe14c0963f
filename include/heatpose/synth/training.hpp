// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file synth/training.hpp
/// `make_training_sample`: one network input as a detector would hand it over, for training
/// and testing a heatmap network on rendered data. A random pose in front of the camera,
/// the object's image box with detection jitter, the crop of that box rendered directly at
/// the network's input size (through `CropTransform::crop_camera`, no resampling), with a
/// random light, object colour and background, and the keypoints' true crop coordinates.
/// Python training and C++ evaluation share this one generator (same seed, same frames).
///
/// Objects with a rotational symmetry about their z axis and a mirror symmetry z -> -z (a
/// can) look the same in poses that differ by those symmetries, so keypoint labels would
/// be ambiguous. With `canonical_z_symmetry` the sample's pose is replaced by the one of
/// its equivalent poses that sees the camera at azimuth 0 and from z >= 0 in the object
/// frame; the keypoints are projected with that pose. The image does not change.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/crop.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/synth/network_sim.hpp"
#include "heatpose/synth/random.hpp"
#include "heatpose/synth/render.hpp"
#include "heatpose/synth/view_sampling.hpp"

namespace heatpose {
namespace synth {

template <typename Scalar>
struct TrainingSampleOptions : ViewSamplingOptions<Scalar> {  // z_min .. max_attempts: how the view is drawn
  /// A detector's box error of 10% (frames: 5%) and up to 50 poses (frames: 20).
  TrainingSampleOptions() {
    this->box_jitter = Scalar(0.1);
    this->max_attempts = 50;
  }
  int image_width = 640;  ///< the camera image the box must stay inside
  int image_height = 480;
  Scalar ambient_min = Scalar(0.15);  ///< shade = ambient + (1 - ambient) |n . l|, ambient uniform in range
  Scalar ambient_max = Scalar(0.45);
  Scalar background_noise = Scalar(10);  ///< per-pixel noise of the background, grey levels (std)
  bool canonical_z_symmetry = false;     ///< see the file comment
};

template <typename Scalar>
struct TrainingSample {
  Pose<Scalar> cam_T_obj;                                   ///< ground truth (canonical if asked)
  Box<Scalar> box;                                          ///< jittered detection, image px
  CropTransform<Scalar> crop;                               ///< box -> network input
  int width = 0, height = 0;                                ///< network input size
  std::vector<std::uint8_t> rgb;                            ///< [height, width, 3] crop image
  std::vector<std::uint8_t> mask;                           ///< [height, width], 255 on the object
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> keypoints_crop;  ///< true projections, crop px
};

/// The generator of sample `index` of the stream `seed`: samples do not depend on how a
/// stream is split into batches, and Python and C++ draw the same ones.
inline std::mt19937_64 training_sample_rng(std::uint64_t seed, std::uint64_t index) {
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32)};
  return std::mt19937_64(sequence);
}

namespace detail {

/// cam_T_obj * S for the symmetry S (rotation about z, then optionally z -> -z) that puts
/// the camera at azimuth 0 and z >= 0 in the object frame.
template <typename Scalar>
Pose<Scalar> canonical_z_symmetric_pose(const Pose<Scalar>& cam_T_obj) {
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  Matrix3 R = cam_T_obj.R;
  Eigen::Matrix<Scalar, 3, 1> camera_obj = -(R.transpose() * cam_T_obj.t);  // camera centre, object frame
  if (camera_obj.z() < 0) {                                                 // the mirror symmetry: a half turn about x
    Matrix3 flip = Matrix3::Identity();
    flip(1, 1) = flip(2, 2) = Scalar(-1);
    R = R * flip;
    camera_obj = flip * camera_obj;
  }
  const Scalar azimuth = std::atan2(camera_obj.y(), camera_obj.x());
  Matrix3 turn = Matrix3::Identity();  // Rz(azimuth): the camera seen from the new frame is at azimuth 0
  turn(0, 0) = turn(1, 1) = std::cos(azimuth);
  turn(1, 0) = std::sin(azimuth);
  turn(0, 1) = -turn(1, 0);
  return Pose<Scalar>(R * turn, cam_T_obj.t);
}

}  // namespace detail

namespace detail {
namespace training {

/// make_training_sample's checks of its arguments and options.
template <typename Scalar>
Status check_args(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& vertices,
                  const Eigen::Matrix<int, 3, Eigen::Dynamic>& faces,
                  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& keypoints_3d, int input_width, int input_height,
                  const TrainingSampleOptions<Scalar>& options) {
  const char* fn = "make_training_sample";
  if (vertices.cols() == 0 || faces.cols() == 0)
    return Status(ErrorCode::InvalidArgument, std::string(fn) + ": empty mesh");
  if (!vertices.allFinite() || !keypoints_3d.allFinite())
    return Status(ErrorCode::InvalidArgument, std::string(fn) + ": vertices and keypoints_3d must be finite");
  if (input_width < 8 || input_height < 8 || input_width > 4096 || input_height > 4096)
    return Status(ErrorCode::InvalidArgument, std::string(fn) + ": the input size must be in [8, 4096] px");
  if (Status status = options.validate(fn); !status) return status;
  if (!(options.ambient_min >= 0 && options.ambient_max <= 1 && options.ambient_min <= options.ambient_max))
    return Status(ErrorCode::InvalidArgument, std::string(fn) +
                                                  ": ambient_min and ambient_max must satisfy 0 <= "
                                                  "ambient_min <= ambient_max <= 1");
  if (!(options.background_noise >= 0 && options.background_noise <= 128))
    return Status(ErrorCode::InvalidArgument, std::string(fn) + ": background_noise must be in [0, 128]");
  if (options.image_width < 8 || options.image_height < 8)
    return Status(ErrorCode::InvalidArgument, std::string(fn) + ": image_width and image_height must be >= 8");
  return Status::ok();
}

/// The sample's pixels from the rendered view: the object's shade times a random colour;
/// the background per channel a base colour plus a plane wave sin(a x + b y + c) (sin x cos
/// y + cos x sin y: tables per column and row), plus noise of std background_noise (two
/// 16-bit uniforms summed: nearly Gaussian, four values per 64-bit draw).
template <typename Scalar, typename View, typename Rng>
void paint(View& view, int input_width, int input_height, const TrainingSampleOptions<Scalar>& options, Rng& rng,
           TrainingSample<Scalar>& s) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double albedo[3], base[3];
  std::vector<double> col_sin[3], col_cos[3], row_sin[3], row_cos[3];
  const double wave_amplitude = 60 * unit(rng);
  for (int c = 0; c < 3; ++c) {
    albedo[c] = 0.45 + 0.55 * unit(rng);
    base[c] = 20 + 200 * unit(rng);
    const double a = (unit(rng) - 0.5) * 0.3, b = (unit(rng) - 0.5) * 0.3, phase = 6.283185307179586 * unit(rng);
    col_sin[c].resize(static_cast<std::size_t>(input_width)), col_cos[c].resize(static_cast<std::size_t>(input_width));
    row_sin[c].resize(static_cast<std::size_t>(input_height)),
        row_cos[c].resize(static_cast<std::size_t>(input_height));
    for (int x = 0; x < input_width; ++x) {
      col_sin[c][static_cast<std::size_t>(x)] = wave_amplitude * std::sin(a * x + phase);
      col_cos[c][static_cast<std::size_t>(x)] = wave_amplitude * std::cos(a * x + phase);
    }
    for (int y = 0; y < input_height; ++y) {
      row_sin[c][static_cast<std::size_t>(y)] = std::sin(b * y);
      row_cos[c][static_cast<std::size_t>(y)] = std::cos(b * y);
    }
  }
  const double noise_scale = options.background_noise * std::sqrt(6.0) / 65536.0;  // std of (u1 + u2 - 1) is 1/sqrt(6)
  std::uint64_t bits = 0;
  int bits_left = 0;
  auto noise = [&]() {
    if (bits_left < 2) bits = rng(), bits_left = 4;
    const auto u1 = static_cast<double>(bits & 0xffffu), u2 = static_cast<double>((bits >> 16) & 0xffffu);
    bits >>= 32;
    bits_left -= 2;
    return (u1 + u2 - 65535.0) * noise_scale;
  };
  s.width = input_width, s.height = input_height;
  s.rgb.resize(static_cast<std::size_t>(input_width) * static_cast<std::size_t>(input_height) * 3);
  s.mask = std::move(view.mask);
  for (int r = 0; r < input_height; ++r)
    for (int col = 0; col < input_width; ++col) {
      const auto x = static_cast<std::size_t>(col), y = static_cast<std::size_t>(r);
      const std::size_t p = y * static_cast<std::size_t>(input_width) + x;
      for (int c = 0; c < 3; ++c) {
        const double value = s.mask[p]
                                 ? albedo[c] * view.shade[p]
                                 : base[c] + col_sin[c][x] * row_cos[c][y] + col_cos[c][x] * row_sin[c][y] + noise();
        s.rgb[3 * p + static_cast<std::size_t>(c)] =
            static_cast<std::uint8_t>(std::lround(std::clamp(value, 0.0, 255.0)));
      }
    }
}

}  // namespace training
}  // namespace detail

/// One sample of `vertices` / `faces` (object frame, model units, a closed mesh) with
/// `keypoints_3d` (3xK, object frame), seen by `camera` through a crop of
/// `input_width` x `input_height` px (any camera model: through a lens camera the crop is
/// of the raw, distorted image). Fails on an invalid camera, empty mesh or size, bad
/// options, or when no pose within `max_attempts` keeps the object inside the image.
template <typename Scalar, typename Rng, template <typename> class CameraT>
Expected<TrainingSample<Scalar>> make_training_sample(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& vertices,
                                                      const Eigen::Matrix<int, 3, Eigen::Dynamic>& faces,
                                                      const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& keypoints_3d,
                                                      const CameraT<Scalar>& camera, int input_width, int input_height,
                                                      const TrainingSampleOptions<Scalar>& options, Rng& rng) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  const char* fn = "make_training_sample";
  if (Status status = detail::training::check_args(vertices, faces, keypoints_3d, input_width, input_height, options);
      !status)
    return status.error();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    TrainingSample<Scalar> s;
    s.cam_T_obj = detail::draw_view_pose(options, rng);
    const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> v_cam = s.cam_T_obj.apply(vertices);
    if ((v_cam.row(2).array() <= Scalar(1)).any()) continue;
    // The silhouette's box is the box of the projected vertices (every triangle projects
    // inside their hull); edges at +-0.5 around the pixel centres.
    const Eigen::Matrix<Scalar, 2, Eigen::Dynamic> uv = camera.project(v_cam);
    const Scalar x0 = uv.row(0).minCoeff() - Scalar(0.5), x1 = uv.row(0).maxCoeff() + Scalar(0.5);
    const Scalar y0 = uv.row(1).minCoeff() - Scalar(0.5), y1 = uv.row(1).maxCoeff() + Scalar(0.5);
    if (x0 < Scalar(-0.5) || y0 < Scalar(-0.5) || x1 > static_cast<Scalar>(options.image_width) - Scalar(0.5) ||
        y1 > static_cast<Scalar>(options.image_height) - Scalar(0.5))
      continue;
    s.box = jitter_box(Box<Scalar>{x0, y0, x1 - x0, y1 - y0}, options.box_jitter, rng);
    CropOptions<Scalar> crop_options;
    crop_options.output_width = input_width;
    crop_options.output_height = input_height;
    crop_options.padding = options.crop_padding;
    auto crop = CropTransform<Scalar>::from_box(s.box, crop_options);
    if (!crop) return crop.error();
    s.crop = *crop;

    // Light from the camera's side, a random object colour and a random background.
    RasterOptions<Scalar> raster;
    raster.width = input_width, raster.height = input_height;
    // One draw per statement, z then y then x (the order GCC gave when they were one call's
    // arguments, whose order is unspecified: Clang's differed, so did its training data).
    const double light_z = unit(rng);
    const double light_y = gauss(rng);
    const double light_x = gauss(rng);
    raster.light_direction = Vector3(static_cast<Scalar>(light_x), static_cast<Scalar>(light_y),
                                     -Scalar(1.5) - static_cast<Scalar>(light_z));
    raster.ambient = options.ambient_min + (options.ambient_max - options.ambient_min) * static_cast<Scalar>(unit(rng));
    raster.background = 0;
    auto view = render_mesh<Scalar>(vertices, faces, s.cam_T_obj, s.crop.crop_camera(camera), raster);
    if (!view) return view.error();
    detail::training::paint(*view, input_width, input_height, options, rng, s);
    if (options.canonical_z_symmetry) s.cam_T_obj = detail::canonical_z_symmetric_pose(s.cam_T_obj);
    s.keypoints_crop = s.crop.crop_camera(camera).project(s.cam_T_obj.apply(keypoints_3d));
    return s;
  }
  return Error{ErrorCode::Degenerate, std::string(fn) + ": no pose kept the object inside the image"};
}

}  // namespace synth
}  // namespace heatpose
