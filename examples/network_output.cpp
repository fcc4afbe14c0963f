// Plugging a real network into heatpose: the output buffer of ONNX Runtime, LibTorch,
// TensorRT or any DLPack producer is wrapped as a TensorView (pointer + shape + strides, no
// copy) and handed to estimate_pose. This program compiles without those libraries: the
// wrapping is the point. The calls that produce each buffer are shown in comments; here the
// buffers are filled from a synthetic frame so the program runs and checks itself: every
// layout must give the same pose.
#include <heatpose/heatpose.hpp>
#include <heatpose/synth.hpp>

#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "common/args.hpp"

using namespace heatpose;

namespace {

/// ONNX Runtime gives a pointer and a shape (std::vector<int64_t>, row-major):
///   std::vector<Ort::Value> out = session.Run(Ort::RunOptions{}, in_names, &input, 1, out_names, 1);
///   const float* data = out[0].GetTensorData<float>();
///   std::vector<int64_t> shape = out[0].GetTensorTypeAndShapeInfo().GetShape();   // {N, K, H, W}
/// Works for any shape container with size() and operator[] (also c10::IntArrayRef).
template <typename T, typename Shape>
Expected<TensorView<const T, 4>> view_row_major(const T* data, const Shape& shape) {
  if (shape.size() != 4) return Error{ErrorCode::InvalidArgument, "expected a rank-4 [N, K, H, W] output"};
  const TensorView<const T, 4> view(data, {static_cast<TensorIndex>(shape[0]), static_cast<TensorIndex>(shape[1]),
                                           static_cast<TensorIndex>(shape[2]), static_cast<TensorIndex>(shape[3])});
  if (Status s = validate_view(view, "network output"); !s) return s.error();
  return view;
}

/// LibTorch gives sizes and strides in elements (any memory format, e.g. channels_last):
///   torch::Tensor out = module.forward({input}).toTensor().cpu();
///   auto view = view_strided(out.data_ptr<float>(), out.sizes(), out.strides());
/// (at::Half data: reinterpret_cast<const heatpose::Float16*>(out.data_ptr<at::Half>())).
template <typename T, typename Shape>
Expected<TensorView<const T, 4>> view_strided(const T* data, const Shape& sizes, const Shape& strides) {
  if (sizes.size() != 4 || strides.size() != 4)
    return Error{ErrorCode::InvalidArgument, "expected rank-4 sizes and strides"};
  std::array<TensorIndex, 4> e{}, s{};
  for (std::size_t d = 0; d < 4; ++d) {
    e[d] = static_cast<TensorIndex>(sizes[d]);
    s[d] = static_cast<TensorIndex>(strides[d]);
  }
  const TensorView<const T, 4> view(data, e, s);
  if (Status st = validate_view(view, "network output"); !st) return st.error();
  return view;
}

// A DLPack-shaped tensor (dlpack.h declares DLTensor with these fields); heatpose's adapter
// is templated on the struct, so dlpack.h itself is not needed here.
struct DLDevice {
  int device_type;
  int device_id;
};
struct DLDataType {
  std::uint8_t code, bits;
  std::uint16_t lanes;
};
struct DLTensor {
  void* data;
  DLDevice device;
  int ndim;
  DLDataType dtype;
  std::int64_t* shape;
  std::int64_t* strides;
  std::uint64_t byte_offset;
};

void print(const char* what, const PipelineResult<double>& est, const PoseD& truth) {
  if (!est) {
    std::printf("%-34s failed: %s\n", what, est.error().message.c_str());
    return;
  }
  std::printf("%-34s t = (%8.2f %8.2f %8.2f) mm   rotation error %.3f deg   %d/%d inliers\n", what, est.pose.t.x(),
              est.pose.t.y(), est.pose.t.z(), rotation_error_deg(est.pose, truth), est.num_inliers, est.num_used);
}

}  // namespace

int main(int argc, char** argv) {
  heatpose_examples::Args args("network_output",
                               "Wraps ONNX Runtime, LibTorch, TensorRT and DLPack style output buffers as TensorViews\n"
                               "and checks that every layout gives the same pose. No options.");
  if (const int exit_code = args.parse(argc, argv); exit_code >= 0) return exit_code;
  // A synthetic frame stands in for the camera image + network.
  const Mesh<double> mesh = synth::demo_object<double>();
  const auto surface = sample_surface(mesh, 20000, SurfaceSampleOptions{42});
  if (!surface) return std::fprintf(stderr, "network_output: %s\n", surface.error().message.c_str()), 1;
  const auto picks = farthest_point_sampling(surface->points, 50);
  if (!picks) return std::fprintf(stderr, "network_output: %s\n", picks.error().message.c_str()), 1;
  Eigen::Matrix3Xd keypoints(3, 50);
  for (int k = 0; k < 50; ++k) keypoints.col(k) = surface->points.col((*picks)[static_cast<std::size_t>(k)]);
  const auto camera = linemod_camera<double>();
  PipelineOptions<double> options;
  std::mt19937_64 rng(11);
  const auto frame = synth::make_frame(mesh.vertices, mesh.faces, keypoints, camera, options.codec,
                                       synth::SceneOptions<double>(), rng);
  if (!frame) return std::fprintf(stderr, "network_output: %s\n", frame.error().message.c_str()), 1;
  const int K = 50, H = 64, W = 64;

  // 1. ONNX Runtime: contiguous float [1, K, H, W].
  std::vector<float> ort(frame->heatmaps);
  const std::vector<std::int64_t> ort_shape = {1, K, H, W};
  const auto ort_view = view_row_major(ort.data(), ort_shape);
  if (!ort_view) return std::fprintf(stderr, "network_output: %s\n", ort_view.error().message.c_str()), 1;
  const auto a = estimate_pose((*ort_view)[0], frame->crop, camera, keypoints, options);

  // 2. LibTorch, channels_last: memory is NHWC, sizes stay (N, K, H, W).
  std::vector<float> nhwc(static_cast<std::size_t>(K * H * W));
  for (int k = 0; k < K; ++k)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        nhwc[static_cast<std::size_t>((y * W + x) * K + k)] =
            frame->heatmaps[static_cast<std::size_t>((k * H + y) * W + x)];
  const std::vector<std::int64_t> sizes = {1, K, H, W}, strides = {H * W * K, 1, W * K, K};
  const auto torch_view = view_strided(nhwc.data(), sizes, strides);
  if (!torch_view) return std::fprintf(stderr, "network_output: %s\n", torch_view.error().message.c_str()), 1;
  const auto b = estimate_pose((*torch_view)[0], frame->crop, camera, keypoints, options);

  // 3. TensorRT engine with an fp16 NHWC output binding, copied to host with cudaMemcpy:
  //    the same strides over 16-bit words (nhwc_view builds them).
  std::vector<std::uint16_t> half_words(nhwc.size());
  for (std::size_t i = 0; i < nhwc.size(); ++i) half_words[i] = to_float16(nhwc[i]).bits;
  const auto trt_view = nhwc_view(reinterpret_cast<const Float16*>(half_words.data()), 1, H, W, K);
  const auto c = estimate_pose(trt_view[0], frame->crop, camera, keypoints, options);

  // 4. DLPack (torch.utils.dlpack.to_dlpack, jax.dlpack, cupy on host memory, TVM, ...).
  std::int64_t shape[3] = {K, H, W};
  DLTensor dl{ort.data(), {1 /*kDLCPU*/, 0}, 3, {2 /*kDLFloat*/, 32, 1}, shape, nullptr, 0};
  const auto dl_view = view_from_dlpack<float, 3>(dl);
  if (!dl_view) return std::fprintf(stderr, "network_output: %s\n", dl_view.error().message.c_str()), 1;
  const auto d = estimate_pose(*dl_view, frame->crop, camera, keypoints, options);

  std::printf("truth                              t = (%8.2f %8.2f %8.2f) mm\n", frame->cam_T_obj.t.x(),
              frame->cam_T_obj.t.y(), frame->cam_T_obj.t.z());
  print("ONNX Runtime, float NCHW", a, frame->cam_T_obj);
  print("LibTorch, float channels_last", b, frame->cam_T_obj);
  print("TensorRT, fp16 NHWC", c, frame->cam_T_obj);
  print("DLPack, float [K, H, W]", d, frame->cam_T_obj);
  // A wrong shape is an error, not a crash.
  const std::vector<std::int64_t> bad = {K, H, W};
  std::printf("rank-3 shape given as rank 4: %s\n", view_row_major(ort.data(), bad).error().message.c_str());
  const bool same = a && b && c && d && (a.pose.t - b.pose.t).norm() == 0 && (a.pose.t - d.pose.t).norm() == 0 &&
                    rotation_error_deg(a.pose, c.pose) < 0.2;
  std::printf("%s\n", same ? "all layouts agree (fp16 within its precision)" : "layouts DISAGREE");
  return same ? 0 : 1;
}
