// heatpose Python bindings: rendered training samples (heatpose/synth/training.hpp), the
// generator C++ evaluation uses too.
#include "common.hpp"
#include "options.hpp"

#include <cmath>

#include "heatpose/synth/shapes.hpp"
#include "heatpose/synth/training.hpp"

namespace heatpose_python {

using Options = hp::synth::TrainingSampleOptions<double>;

void bind_synth(py::module_& m) {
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
  m.def(
      "make_training_batch",
      [](const PyMesh& mesh, const ArrayLike& keypoints_3d, const CameraArg& camera, int input_width, int input_height,
         std::int64_t first_index, std::int64_t count, std::uint64_t seed, const OptionalArray& camera_matrix,
         const OptionalArray& dist_coeffs, const OptionalArray& fisheye, const OptionalOf<Options>& options_arg,
         const py::kwargs& fields) {
        const auto options = options_of<Options>(options_arg, fields, "make_training_batch");
        const Matrix3X<double> keypoints = as_rows<double, 3>(keypoints_3d, "keypoints_3d").map;
        const AnyCamera cam = camera_of("make_training_batch", camera, camera_matrix, dist_coeffs, fisheye);
        if (count < 1 || count > 100000) raise_value_error("make_training_batch: count must be in [1, 100000]");
        if (first_index < 0) raise_value_error("make_training_batch: first_index must be >= 0");
        const auto n = static_cast<py::ssize_t>(count), k = static_cast<py::ssize_t>(keypoints.cols());
        const auto h = static_cast<py::ssize_t>(input_height), w = static_cast<py::ssize_t>(input_width);
        if (input_width < 8 || input_height < 8 || input_width > 4096 || input_height > 4096)
          raise_value_error("make_training_batch: input_width and input_height must be in [8, 4096]");
        py::array_t<std::uint8_t> images({n, h, w, py::ssize_t(3)});
        py::array_t<double> R({n, py::ssize_t(3), py::ssize_t(3)}), t({n, py::ssize_t(3)}), boxes({n, py::ssize_t(4)}),
            kp({n, k, py::ssize_t(2)});
        std::uint8_t* image_data = images.mutable_data();
        double *r_data = R.mutable_data(), *t_data = t.mutable_data(), *box_data = boxes.mutable_data(),
               *kp_data = kp.mutable_data();
        const hp::Status status = without_gil([&]() -> hp::Status {
          const std::size_t image_size = static_cast<std::size_t>(h * w * 3);
          for (std::int64_t i = 0; i < count; ++i) {
            auto rng = hp::synth::training_sample_rng(seed, static_cast<std::uint64_t>(first_index + i));
            auto s = with_camera(cam, [&](const auto& c) {
              return hp::synth::make_training_sample(mesh.mesh.vertices, mesh.mesh.faces, keypoints, c, input_width,
                                                     input_height, options, rng);
            });
            if (!s) return s.error();
            const auto j = static_cast<std::size_t>(i);
            std::copy(s->rgb.begin(), s->rgb.end(), image_data + j * image_size);
            for (int r = 0; r < 3; ++r) {
              for (int c = 0; c < 3; ++c) r_data[j * 9 + static_cast<std::size_t>(3 * r + c)] = s->cam_T_obj.R(r, c);
              t_data[j * 3 + static_cast<std::size_t>(r)] = s->cam_T_obj.t(r);
            }
            const double b[4] = {s->box.x, s->box.y, s->box.w, s->box.h};
            std::copy(b, b + 4, box_data + j * 4);
            for (Eigen::Index q = 0; q < keypoints.cols(); ++q) {
              kp_data[(j * static_cast<std::size_t>(k) + static_cast<std::size_t>(q)) * 2] = s->keypoints_crop(0, q);
              kp_data[(j * static_cast<std::size_t>(k) + static_cast<std::size_t>(q)) * 2 + 1] =
                  s->keypoints_crop(1, q);
            }
          }
          return hp::Status();
        });
        check(status);
        py::dict out;
        out["images"] = images, out["R"] = R, out["t"] = t, out["boxes"] = boxes, out["keypoints_crop"] = kp;
        return out;
      },
      py::arg("mesh"), py::arg("keypoints_3d"), py::arg("camera") = py::none(), py::arg("input_width") = 128,
      py::arg("input_height") = 128, py::arg("first_index") = 0, py::arg("count") = 1, py::arg("seed") = 0,
      py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS, py::arg("options") = py::none(),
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

}  // namespace heatpose_python
