// heatpose Python bindings: rendered training samples (heatpose/synth/training.hpp), the
// generator C++ evaluation uses too.
#include "common.hpp"
#include "options.hpp"

#include <cmath>

#include "heatpose/synth/shapes.hpp"
#include "heatpose/synth/training.hpp"

namespace heatpose_python {

namespace {

using Options = hp::synth::TrainingSampleOptions<double>;

/// make_training_batch's arrays: images (N, H, W, 3), R (N, 3, 3), t (N, 3), boxes (N, 4),
/// keypoints_crop (N, K, 2).
struct TrainingBatch {
  py::array_t<std::uint8_t> images;
  py::array_t<double> R, t, boxes, keypoints_crop;
};

TrainingBatch batch_arrays(py::ssize_t n, py::ssize_t k, py::ssize_t h, py::ssize_t w) {
  return {py::array_t<std::uint8_t>({n, h, w, py::ssize_t(3)}),
          py::array_t<double>({n, py::ssize_t(3), py::ssize_t(3)}), py::array_t<double>({n, py::ssize_t(3)}),
          py::array_t<double>({n, py::ssize_t(4)}), py::array_t<double>({n, k, py::ssize_t(2)})};
}

/// Where a TrainingBatch's samples go, taken with the GIL (the samples are written without).
struct BatchData {
  std::uint8_t* images;
  double *R, *t, *boxes, *keypoints_crop;
  std::size_t image_size, k;
};

BatchData batch_data(TrainingBatch& b) {
  return {b.images.mutable_data(),
          b.R.mutable_data(),
          b.t.mutable_data(),
          b.boxes.mutable_data(),
          b.keypoints_crop.mutable_data(),
          static_cast<std::size_t>(b.images.shape(1) * b.images.shape(2) * 3),
          static_cast<std::size_t>(b.keypoints_crop.shape(1))};
}

/// Sample s into row j of the batch: its pixels, pose, box and crop keypoints.
void store_sample(const hp::synth::TrainingSample<double>& s, std::size_t j, const BatchData& d) {
  std::copy(s.rgb.begin(), s.rgb.end(), d.images + j * d.image_size);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) d.R[j * 9 + static_cast<std::size_t>(3 * r + c)] = s.cam_T_obj.R(r, c);
    d.t[j * 3 + static_cast<std::size_t>(r)] = s.cam_T_obj.t(r);
  }
  const double b[4] = {s.box.x, s.box.y, s.box.w, s.box.h};
  std::copy(b, b + 4, d.boxes + j * 4);
  for (Eigen::Index q = 0; q < static_cast<Eigen::Index>(d.k); ++q) {
    d.keypoints_crop[(j * d.k + static_cast<std::size_t>(q)) * 2] = s.keypoints_crop(0, q);
    d.keypoints_crop[(j * d.k + static_cast<std::size_t>(q)) * 2 + 1] = s.keypoints_crop(1, q);
  }
}

/// What make_training_batch renders: samples first_index .. first_index + count - 1 of the
/// stream `seed`, of the mesh and its keypoints seen by the camera.
struct BatchRequest {
  const PyMesh& mesh;
  const Matrix3X<double>& keypoints;
  const AnyCamera& camera;
  int input_width, input_height;
  std::int64_t first_index, count;
  std::uint64_t seed;
  const Options& options;
};

/// Renders the request's samples into `d`, one after the other (runs without the GIL).
hp::Status render_samples(const BatchRequest& q, const BatchData& d) {
  for (std::int64_t i = 0; i < q.count; ++i) {
    auto rng = hp::synth::training_sample_rng(q.seed, static_cast<std::uint64_t>(q.first_index + i));
    auto s = with_camera(q.camera, [&](const auto& c) {
      return hp::synth::make_training_sample(q.mesh.mesh.vertices, q.mesh.mesh.faces, q.keypoints, c, q.input_width,
                                             q.input_height, q.options, rng);
    });
    if (!s) return s.error();
    store_sample(*s, static_cast<std::size_t>(i), d);
  }
  return hp::Status();
}

py::dict make_training_batch(const PyMesh& mesh, const ArrayLike& keypoints_3d, const CameraArg& camera,
                             int input_width, int input_height, std::int64_t first_index, std::int64_t count,
                             std::uint64_t seed, const OptionalArray& camera_matrix, const OptionalArray& dist_coeffs,
                             const OptionalArray& fisheye, const OptionalOf<Options>& options_arg,
                             const py::kwargs& fields) {
  const auto options = options_of<Options>(options_arg, fields, "make_training_batch");
  const Matrix3X<double> keypoints = as_rows<double, 3>(keypoints_3d, "keypoints_3d").map;
  const AnyCamera cam = camera_of("make_training_batch", camera, camera_matrix, dist_coeffs, fisheye);
  if (count < 1 || count > 100000) raise_value_error("make_training_batch: count must be in [1, 100000]");
  if (first_index < 0) raise_value_error("make_training_batch: first_index must be >= 0");
  if (input_width < 8 || input_height < 8 || input_width > 4096 || input_height > 4096)
    raise_value_error("make_training_batch: input_width and input_height must be in [8, 4096]");
  TrainingBatch batch = batch_arrays(static_cast<py::ssize_t>(count), static_cast<py::ssize_t>(keypoints.cols()),
                                     static_cast<py::ssize_t>(input_height), static_cast<py::ssize_t>(input_width));
  const BatchData data = batch_data(batch);
  const BatchRequest request{mesh, keypoints, cam, input_width, input_height, first_index, count, seed, options};
  check(without_gil([&] { return render_samples(request, data); }));
  py::dict out;
  out["images"] = batch.images, out["R"] = batch.R, out["t"] = batch.t, out["boxes"] = batch.boxes;
  out["keypoints_crop"] = batch.keypoints_crop;
  return out;
}

void bind_training_sample_options(py::module_& m) {
  OptionsClass<Options>(m, "TrainingSampleOptions",
                        "How make_training_batch draws a sample (C++ synth::TrainingSampleOptions).")
      .field("z_min", &Options::z_min, "object distance range, model units (mm)")
      .field("z_max", &Options::z_max, "object distance range, model units (mm)")
      .field("lateral", &Options::lateral, "|x|, |y| of the object origin <= lateral * z")
      .field("box_jitter", &Options::box_jitter, "detection error, fraction of the box size")
      .field("crop_padding", &Options::crop_padding, "crop = jittered box * padding, square")
      .field("image_width", &Options::image_width, "the camera image the box must stay inside")
      .field("image_height", &Options::image_height, "the camera image the box must stay inside")
      .field("ambient_min", &Options::ambient_min, "shade = ambient + (1 - ambient) |n . l|, ambient uniform in range")
      .field("ambient_max", &Options::ambient_max, "upper end of the ambient range")
      .field("background_noise", &Options::background_noise, "per-pixel noise of the background, grey levels (std)")
      .field("canonical_z_symmetry", &Options::canonical_z_symmetry, "canonical pose for a z-symmetric object")
      .field("max_attempts", &Options::max_attempts, "resample poses whose box leaves the image at most this often")
      .finish([](const Options&) { return hp::Status(); });
}

/// The meshes of the demos: demo_object, cylinder.
void bind_shapes(py::module_& m) {
  m.def(
      "demo_object", [] { return PyMesh{hp::synth::demo_object<double>()}; },
      "The demo's toy drill (asymmetric, LINEMOD size, mm), as C++ synth::demo_object().");
  m.def(
      "cylinder",
      [](double radius, double height, int segments, int stacks) {
        if (!(radius > 0 && height > 0 && std::isfinite(radius) && std::isfinite(height)))
          raise_value_error("cylinder: radius and height must be finite and > 0");
        if (segments < 3 || segments > 100000 || stacks < 1 || stacks > 100000)
          raise_value_error("cylinder: segments must be in [3, 100000] and stacks in [1, 100000]");
        return PyMesh{hp::synth::cylinder<double>(radius, height, segments, stacks)};
      },
      py::arg("radius"), py::arg("height"), py::arg("segments") = 32, py::arg("stacks") = 1,
      "A closed cylinder along z, centred at the origin (the demo's can: cylinder(50, 120, 48, 6)).");
}

void bind_make_training_batch(py::module_& m) {
  m.def("make_training_batch", &make_training_batch, py::arg("mesh"), py::arg("keypoints_3d"),
        py::arg("camera") = py::none(), py::arg("input_width") = 128, py::arg("input_height") = 128,
        py::arg("first_index") = 0, py::arg("count") = 1, py::arg("seed") = 0, py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS,
        py::arg("options") = py::none(),
        "Samples first_index .. first_index + count - 1 of the stream `seed` (each sample depends only on\n"
        "(seed, index), as synth::training_sample_rng in C++): a random pose, the object's box with\n"
        "detection jitter, its crop rendered at input_width x input_height with random light, colour and\n"
        "background. Returns a dict: images (N, H, W, 3) uint8, R (N, 3, 3), t (N, 3) (canonical for a\n"
        "z-symmetric object with canonical_z_symmetry), boxes (N, 4) image px (x, y, w, h), keypoints_crop\n"
        "(N, K, 2) crop px. options: synth.TrainingSampleOptions; keyword arguments set its fields\n"
        "(canonical_z_symmetry=True, box_jitter=0.1, z_min=600, z_max=1100, crop_padding=1.15, ...). camera: (fx, fy, "
        "cx, cy), a 3x3 K, a CameraModel, or camera_matrix= with\n"
        "dist_coeffs= / fisheye= (the crops are then of the raw, distorted image).");
}

}  // namespace

void bind_synth(py::module_& m) {
  bind_training_sample_options(m);
  bind_shapes(m);
  bind_make_training_batch(m);
}

}  // namespace heatpose_python
