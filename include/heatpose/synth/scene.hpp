// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file synth/scene.hpp
/// One synthetic frame of a keypoint-heatmap benchmark, end to end: a random object pose in
/// a LINEMOD-like range, the mesh rendered into depth/mask/shade, a jittered detection box
/// around the mask, the square crop the network would see, the keypoints projected and
/// marked self-occluded by the z-buffer, and the simulated network output [K, H, W].
///
/// The codec is duck-typed (any type with `input_width`, `input_height`, `heatmap_width`,
/// `heatmap_height`, `sigma` and `crop_to_heatmap(Vector2)`, e.g. heatpose::HeatmapCodec),
/// so the frame is encoded with exactly the convention it will be decoded with.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/crop.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/core/tensor_view.hpp"
#include "heatpose/synth/network_sim.hpp"
#include "heatpose/synth/random.hpp"
#include "heatpose/synth/render.hpp"
#include "heatpose/synth/view_sampling.hpp"

namespace heatpose {
namespace synth {

template <typename Scalar>
struct SceneOptions : ViewSamplingOptions<Scalar> {  // z_min .. max_attempts: how the view is drawn
  RasterOptions<Scalar> render;                      ///< image size, lighting
  NetworkSimOptions<Scalar> network;                 ///< what the simulated network gets wrong
  Scalar occlusion_tolerance = Scalar(2);            ///< model units, for self-occlusion tests
  double depth_noise_at_1000 = 1.5;                  ///< depth std at 1000 units (grows with z^2)
  double depth_dropout = 0.02;                       ///< fraction of depth pixels lost
};

template <typename Scalar>
struct SyntheticFrame {
  using Matrix2X = Eigen::Matrix<Scalar, 2, Eigen::Dynamic>;
  Pose<Scalar> cam_T_obj;          ///< ground truth
  RenderedView view;               ///< depth (noisy), mask, shade
  std::vector<float> clean_depth;  ///< depth before sensor noise
  Box<Scalar> box;                 ///< jittered detection, image px
  CropTransform<Scalar> crop;      ///< box -> network input
  Matrix2X keypoints_image;        ///< true projections, image px
  Matrix2X keypoints_crop;         ///< true projections, crop px
  std::vector<bool> occluded;      ///< self-occluded keypoints
  std::vector<float> heatmaps;     ///< [K, H, W], contiguous
  int num_keypoints = 0, heatmap_height = 0, heatmap_width = 0;
  std::vector<SimulatedKeypoint<Scalar>> simulated;

  TensorView<const float, 3> heatmap_view() const {
    return TensorView<const float, 3>(heatmaps.data(), {num_keypoints, heatmap_height, heatmap_width});
  }
};

/// Renders one frame of `vertices`/`faces` (object frame, model units) with `keypoints_3d`
/// (3xK, object frame), seen by `camera` (any model: a lens camera renders the raw,
/// distorted image and its keypoints). Fails when the camera is invalid or no pose within
/// `max_attempts` keeps the object inside the image.
template <typename Scalar, typename Codec, typename Rng, template <typename> class CameraT>
Expected<SyntheticFrame<Scalar>> make_frame(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& vertices,
                                            const Eigen::Matrix<int, 3, Eigen::Dynamic>& faces,
                                            const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& keypoints_3d,
                                            const CameraT<Scalar>& camera, const Codec& codec,
                                            const SceneOptions<Scalar>& options, Rng& rng) {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  if (Status status = options.validate("make_frame"); !status) return status.error();
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    SyntheticFrame<Scalar> frame;
    frame.cam_T_obj = detail::draw_view_pose(options, rng);
    auto view = render_mesh<Scalar>(vertices, faces, frame.cam_T_obj, camera, options.render);
    if (!view) return view.error();
    const auto bounds = view->mask_bounds();
    if (bounds.w <= 0) continue;
    if (bounds.x < 0 || bounds.y < 0 || bounds.x + bounds.w > options.render.width - 1 ||
        bounds.y + bounds.h > options.render.height - 1)
      continue;  // touches the border: resample, as datasets mostly show whole objects
    frame.view = std::move(*view);
    frame.clean_depth = frame.view.depth;
    add_depth_noise(frame.view.depth, options.depth_noise_at_1000, options.depth_dropout, rng);
    const Box<Scalar> true_box{static_cast<Scalar>(bounds.x), static_cast<Scalar>(bounds.y),
                               static_cast<Scalar>(bounds.w), static_cast<Scalar>(bounds.h)};
    frame.box = jitter_box(true_box, options.box_jitter, rng);
    CropOptions<Scalar> crop_options;
    crop_options.output_width = codec.input_width;
    crop_options.output_height = codec.input_height;
    crop_options.padding = options.crop_padding;
    auto crop = CropTransform<Scalar>::from_box(frame.box, crop_options);
    if (!crop) return crop.error();
    frame.crop = *crop;

    const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> p_cam = frame.cam_T_obj.apply(keypoints_3d);
    frame.keypoints_image = camera.project(p_cam);
    frame.keypoints_crop = frame.crop.image_to_crop(frame.keypoints_image);
    const std::vector<bool> visible =
        visible_points(keypoints_3d, frame.cam_T_obj, camera, frame.view, options.occlusion_tolerance);
    frame.occluded.resize(visible.size());
    for (std::size_t k = 0; k < visible.size(); ++k) frame.occluded[k] = !visible[k];

    frame.num_keypoints = static_cast<int>(keypoints_3d.cols());
    frame.heatmap_height = codec.heatmap_height;
    frame.heatmap_width = codec.heatmap_width;
    frame.heatmaps.assign(static_cast<std::size_t>(frame.num_keypoints) *
                              static_cast<std::size_t>(codec.heatmap_height) *
                              static_cast<std::size_t>(codec.heatmap_width),
                          0.f);
    Eigen::Matrix<Scalar, 2, Eigen::Dynamic> kp_heatmap(2, keypoints_3d.cols());
    for (Eigen::Index k = 0; k < keypoints_3d.cols(); ++k)
      kp_heatmap.col(k) = codec.crop_to_heatmap(Vector2(frame.keypoints_crop.col(k)));
    const Scalar crop_per_heatmap = static_cast<Scalar>(codec.input_width) / static_cast<Scalar>(codec.heatmap_width);
    frame.simulated = simulate_heatmaps(
        kp_heatmap, frame.occluded, static_cast<Scalar>(codec.sigma), crop_per_heatmap, options.network, rng,
        TensorView<float, 3>(frame.heatmaps.data(), {frame.num_keypoints, codec.heatmap_height, codec.heatmap_width}));
    return frame;
  }
  return Error{ErrorCode::Degenerate, "make_frame: no pose kept the object inside the image"};
}

}  // namespace synth
}  // namespace heatpose
