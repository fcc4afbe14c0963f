// libFuzzer target for estimate_pose (RGB and RGB-D): fuzzed options, camera, crop, 3D
// keypoints, heatmaps and depth. Half the inputs start from a true scene (keypoints
// projected through a fuzzed pose, rendered as targets, then corrupted) so that the success
// path is explored as well as the errors. Any input must give an error with a message, or a
// success that keeps the documented promises: a finite rotation, the object in front of the
// camera, quality in (0, 1], and the gate's thresholds met. Never a crash, a hang or a
// sanitizer report.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "fuzz_input.hpp"
#include "heatpose/heatmap/render.hpp"
#include "heatpose/pipeline/estimate_pose.hpp"
#include "heatpose/pipeline/estimate_pose_rgbd.hpp"

namespace {

void require(bool condition) {
  if (!condition) std::abort();
}

template <typename Scalar>
void run(heatpose_fuzz::FuzzInput& in) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  const bool true_scene = in.flag();
  const int k = static_cast<int>(in.integer(1, 16));
  heatpose::HeatmapCodec<Scalar> codec;
  codec.input_width = codec.input_height = 64;
  codec.heatmap_width = codec.heatmap_height = 16;
  codec.sigma = Scalar(1.5);
  if (in.byte() == 0) codec.sigma = static_cast<Scalar>(in.option(0.5, 3));

  // Crops at the codec's input size (another size is an error, tested in tests/hostile).
  heatpose::CropOptions<Scalar> crop_options;
  crop_options.output_width = codec.input_width;
  crop_options.output_height = codec.input_height;

  heatpose::PinholeCamera<Scalar> camera;
  camera.fx = camera.fy = static_cast<Scalar>(in.byte() < 240 ? in.in_range(200, 900) : in.option(0, 1e4));
  camera.cx = static_cast<Scalar>(in.in_range(100, 400));
  camera.cy = static_cast<Scalar>(in.in_range(100, 300));

  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> keypoints(3, k);
  for (int j = 0; j < k; ++j)
    for (int r = 0; r < 3; ++r) keypoints(r, j) = static_cast<Scalar>(in.in_range(-80, 80));
  if (in.byte() == 0)
    keypoints(static_cast<int>(in.integer(0, 2)), static_cast<int>(in.integer(0, k - 1))) =
        static_cast<Scalar>(in.option(-80, 80));

  std::vector<float> maps(static_cast<std::size_t>(k * 16 * 16), 0.f);
  const heatpose::TensorView<float, 3> out(maps.data(), {k, 16, 16});
  heatpose::Box<Scalar> box{static_cast<Scalar>(in.in_range(0, 500)), static_cast<Scalar>(in.in_range(0, 400)),
                            static_cast<Scalar>(in.in_range(1, 300)), static_cast<Scalar>(in.in_range(1, 300))};
  if (true_scene) {
    const Vector3 axis_angle(static_cast<Scalar>(in.in_range(-3, 3)), static_cast<Scalar>(in.in_range(-3, 3)),
                             static_cast<Scalar>(in.in_range(-3, 3)));
    const Vector3 t(static_cast<Scalar>(in.in_range(-100, 100)), static_cast<Scalar>(in.in_range(-100, 100)),
                    static_cast<Scalar>(in.in_range(300, 1500)));
    const auto cam_T_obj = heatpose::Pose<Scalar>::from_axis_angle(axis_angle, t);
    Eigen::Matrix<Scalar, 2, Eigen::Dynamic> image(2, k);
    for (int j = 0; j < k; ++j) {
      const Vector3 p = cam_T_obj.R * keypoints.col(j) + cam_T_obj.t;
      image.col(j) = camera.project(p);
    }
    if (image.allFinite()) {
      const Eigen::Matrix<Scalar, 2, 1> lo = image.rowwise().minCoeff(), hi = image.rowwise().maxCoeff();
      box = {lo.x(), lo.y(), std::max(hi.x() - lo.x(), Scalar(1)), std::max(hi.y() - lo.y(), Scalar(1))};
    }
    const auto crop = heatpose::CropTransform<Scalar>::from_box(box, crop_options);
    if (crop) {
      Eigen::Matrix<Scalar, 2, Eigen::Dynamic> in_crop(2, k);
      for (int j = 0; j < k; ++j) in_crop.col(j) = crop->image_to_crop(image.col(j));
      for (int moved = static_cast<int>(in.integer(0, k)); moved > 0; --moved)  // outliers
        in_crop.col(static_cast<int>(in.integer(0, k - 1))) << static_cast<Scalar>(in.in_range(-10, 74)),
            static_cast<Scalar>(in.in_range(-10, 74));
      if (!heatpose::render_heatmaps(codec, in_crop, out, heatpose::HeatmapTargetOptions{}, nullptr)) return;
    }
  } else {
    for (auto& v : maps) v = static_cast<float>(in.byte()) / 255.f;
  }
  for (int corrupt = static_cast<int>(in.integer(0, 4)); corrupt > 0; --corrupt)
    maps[static_cast<std::size_t>(in.integer(0, static_cast<long long>(maps.size()) - 1))] =
        static_cast<float>(in.option(-1, 2));
  if (in.byte() == 0) box.x = static_cast<Scalar>(in.option(0, 1e4));
  if (in.byte() == 0) box.w = static_cast<Scalar>(in.option(0, 1e3));
  const auto crop = heatpose::CropTransform<Scalar>::from_box(box, crop_options);
  if (!crop) return;

  heatpose::PipelineOptions<Scalar> o;
  if (in.flag()) o = heatpose::PipelineOptions<Scalar>::paper();
  o.codec = codec;
  o.codec.decoding.refinement = static_cast<heatpose::Refinement>(in.integer(0, 4));
  o.codec.decoding.reject_border_peaks = in.flag();
  if (in.flag()) o.codec.decoding.min_score = static_cast<Scalar>(in.option(0, 0.9));
  o.pose.drop_duplicate_pixels = in.flag();
  o.pose.use_scores = in.flag();
  o.pose.use_covariance = in.flag();
  if (in.flag()) o.border_variance_scale = static_cast<Scalar>(in.option(1, 10));
  if (in.flag()) o.threshold_heatmap_px = static_cast<Scalar>(in.option(0, 5));
  if (in.flag()) o.pose.pnp.threshold_px = static_cast<Scalar>(in.option(0.5, 20));
  if (in.flag()) o.pose.pnp.ransac.confidence = static_cast<Scalar>(in.option(0.5, 1));
  // Bounded so that each case stays fast; the bound itself is validated elsewhere.
  o.pose.pnp.ransac.max_iterations = static_cast<int>(in.integer(-2, 300));
  o.pose.pnp.ransac.min_iterations = static_cast<int>(in.integer(-2, 50));
  o.pose.pnp.ransac.local_optimization = in.flag();
  o.pose.pnp.ransac.sampling = static_cast<heatpose::Sampling>(in.integer(0, 2));
  o.pose.pnp.solver = in.flag() ? heatpose::MinimalSolver::EPnP : heatpose::MinimalSolver::P3P;
  o.pose.pnp.epnp_sample_size = static_cast<int>(in.integer(3, 6));
  o.pose.min_keypoints = static_cast<int>(in.integer(-1, 12));
  o.pose.gate.min_inliers = static_cast<int>(in.integer(2, 12));
  if (in.flag()) o.pose.gate.min_inlier_fraction = static_cast<Scalar>(in.option(0, 1));
  if (in.flag()) o.pose.gate.min_spread_fraction = static_cast<Scalar>(in.option(0, 1));
  const heatpose::TensorView<const float, 3> view(maps.data(), {k, 16, 16});

  heatpose::PipelineResult<Scalar> result;
  if (in.flag()) {
    // RGB-D: a depth map of the image, flat at a fuzzed distance with holes and spikes.
    heatpose::DepthOptions<Scalar> depth_options;
    if (in.flag()) depth_options.depth_scale = static_cast<Scalar>(in.option(0.5, 2));
    depth_options.depth_window = static_cast<int>(in.integer(-1, 17));
    if (in.flag()) depth_options.rigid.threshold = static_cast<Scalar>(in.option(1, 50));
    if (in.flag()) depth_options.depth_sigma = static_cast<Scalar>(in.option(0.5, 10));
    const int dw = static_cast<int>(in.integer(1, 64)), dh = static_cast<int>(in.integer(1, 64));
    std::vector<std::uint16_t> depth(static_cast<std::size_t>(dw * dh));
    const auto z = static_cast<std::uint16_t>(in.integer(0, 2000));
    for (auto& v : depth) v = in.byte() < 20 ? static_cast<std::uint16_t>(in.u16()) : z;
    result =
        heatpose::estimate_pose(view, *crop, camera, keypoints,
                                heatpose::TensorView<const std::uint16_t, 2>(depth.data(), {dh, dw}), o, depth_options);
  } else {
    result = heatpose::estimate_pose(view, *crop, camera, keypoints, o);
  }
  if (!result) {
    require(!result.error().message.empty());
    return;
  }
  require(result.pose.R.allFinite() && result.pose.t.allFinite());
  const Eigen::Matrix<Scalar, 3, 3> gram = result.pose.R.transpose() * result.pose.R;
  require((gram - Eigen::Matrix<Scalar, 3, 3>::Identity()).cwiseAbs().maxCoeff() < Scalar(1e-3));
  require(result.pose.R.determinant() > 0);
  require(result.rejection == heatpose::GateFailure::None);
  require(result.quality > 0 && result.quality <= 1);
  // A success carries a finite, symmetric, positive semi-definite covariance.
  require(result.covariance.allFinite());
  require((result.covariance - result.covariance.transpose()).cwiseAbs().maxCoeff() <=
          Scalar(1e-5) * (Scalar(1) + result.covariance.cwiseAbs().maxCoeff()));
  for (int a = 0; a < 6; ++a) require(result.covariance(a, a) >= 0);
  require(result.num_inliers >= o.pose.gate.min_inliers);
  require(static_cast<Scalar>(result.num_inliers) >=
          o.pose.gate.min_inlier_fraction * static_cast<Scalar>(result.num_used) - Scalar(1e-6));
  const Vector3 centroid = keypoints.rowwise().mean();
  require((result.pose.R * centroid + result.pose.t).z() > 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  heatpose_fuzz::FuzzInput in(data, size);
  if (in.flag())
    run<double>(in);
  else
    run<float>(in);
  return 0;
}
