// heatpose Python bindings: PnP, PnP + RANSAC and the heatmap -> pose pipeline.
#include "common.hpp"

#include <array>
#include <cmath>

#include "heatpose/core/crop.hpp"
#include "heatpose/pipeline/estimate_pose.hpp"
#include "heatpose/pipeline/estimate_pose_rgbd.hpp"
#include "heatpose/pipeline/parallel.hpp"
#include "heatpose/robust/pnp_ransac.hpp"
#include "heatpose/solvers/epnp.hpp"

namespace heatpose_python {

namespace {

py::array_t<bool> mask_out(const hp::InlierMask& mask) {
  py::array_t<bool> out(mask.size());
  for (Eigen::Index i = 0; i < mask.size(); ++i) out.mutable_data()[i] = mask[i];
  return out;
}

/// solve_pnp_ransac's result.
struct PnpResult {
  bool success = false;
  py::array_t<double> R, t;
  py::array_t<bool> inliers;
  int num_inliers = 0, iterations = 0;
  double inlier_rms_px = 0;
  std::string error;
};

/// estimate_pose's result.
struct PoseResult {
  bool success = false;
  py::array_t<double> R, t;
  double quality = 0, threshold_px = 0, inlier_rms_px = 0;
  int num_used = 0, num_inliers = 0, iterations = 0;
  py::array_t<bool> used, inliers, depth_inliers, keypoint_valid;
  py::array_t<double> keypoints_xy, keypoint_scores;
  py::array_t<double> covariance, rotation_std_deg, translation_std;
  std::string rejection, error;
  py::dict timings_us;
};

py::array_t<double> to_numpy6(const Eigen::Matrix<double, 6, 6>& m) {
  py::array_t<double> out({py::ssize_t(6), py::ssize_t(6)});
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) out.mutable_data()[6 * r + c] = m(r, c);
  return out;
}

/// The fields every keypoint-to-pose result shares.
PoseResult to_python(const hp::KeypointPoseResult<double>& r) {
  PoseResult out;
  out.success = static_cast<bool>(r);
  out.R = to_numpy(r.pose.R);
  out.t = to_numpy(r.pose.t);
  out.quality = r.quality;
  out.threshold_px = r.threshold_px;
  out.inlier_rms_px = r.inlier_rms_px;
  out.num_used = r.num_used;
  out.num_inliers = r.num_inliers;
  out.iterations = r.iterations;
  out.used = mask_out(r.used);
  out.inliers = mask_out(r.inliers);
  out.depth_inliers = mask_out(r.depth_inliers);
  out.covariance = to_numpy6(r.covariance);
  out.rotation_std_deg = to_numpy(Eigen::Vector3d(r.rotation_std_deg));
  out.translation_std = to_numpy(Eigen::Vector3d(r.translation_std));
  out.rejection = hp::to_string(r.rejection);
  out.error = r ? std::string() : r.error().message;
  out.timings_us["decode"] = r.timings.decode_us;
  out.timings_us["ransac"] = r.timings.ransac_us;
  out.timings_us["depth"] = r.timings.depth_us;
  out.timings_us["total"] = r.timings.total_us;
  return out;
}

PoseResult to_python(const hp::PipelineResult<double>& r) {
  PoseResult out = to_python(static_cast<const hp::KeypointPoseResult<double>&>(r));
  const auto k = static_cast<py::ssize_t>(r.keypoints.size());
  out.keypoints_xy = py::array_t<double>({k, py::ssize_t(2)});
  out.keypoint_scores = py::array_t<double>(k);
  out.keypoint_valid = py::array_t<bool>(k);
  for (py::ssize_t i = 0; i < k; ++i) {
    const auto& kp = r.keypoints[static_cast<std::size_t>(i)];
    out.keypoints_xy.mutable_data()[2 * i] = kp.xy.x();
    out.keypoints_xy.mutable_data()[2 * i + 1] = kp.xy.y();
    out.keypoint_scores.mutable_data()[i] = kp.score;
    out.keypoint_valid.mutable_data()[i] = kp.valid;
  }
  return out;
}

hp::MinimalSolver solver_of(const std::string& name) {
  if (name == "p3p") return hp::MinimalSolver::P3P;
  if (name == "epnp") return hp::MinimalSolver::EPnP;
  raise_value_error("solve_pnp_ransac: solver must be 'p3p' or 'epnp', got '" + name + "'");
}

struct PointPair {
  Rows<double, 3> points;
  Rows<double, 2> pixels;
};
PointPair as_correspondences(const py::handle& points_3d, const py::handle& points_2d, const char* who) {
  PointPair p{as_rows<double, 3>(points_3d, "points_3d"), as_rows<double, 2>(points_2d, "points_2d")};
  if (p.points.map.cols() != p.pixels.map.cols())
    raise_value_error(std::string(who) + ": points_3d has " + std::to_string(p.points.map.cols()) +
                      " rows but points_2d has " + std::to_string(p.pixels.map.cols()));
  return p;
}

using Crop = hp::CropTransform<double>;

/// A box in `format` ("xywh": x, y, width, height; "xyxy": corners x1, y1, x2, y2;
/// "cxcywh": centre and size) -> (x, y, w, h), image px.
std::array<double, 4> box_xywh(const double* b, const std::string& format, const char* who) {
  if (format == "xywh") return {b[0], b[1], b[2], b[3]};
  if (format == "xyxy") return {b[0], b[1], b[2] - b[0], b[3] - b[1]};
  if (format == "cxcywh") return {b[0] - b[2] / 2, b[1] - b[3] / 2, b[2], b[3]};
  raise_value_error(std::string(who) + ": box_format must be 'xywh', 'xyxy' or 'cxcywh', got '" + format + "'");
}

/// A detection box of 4 numbers in `format`, as (x, y, w, h), image px.
std::array<double, 4> as_box(const py::handle& box, const std::string& format, const char* who) {
  const auto b = as_contiguous<double>(box, "box");
  if (b.size() != 4)
    raise_value_error(std::string(who) + ": box must hold 4 numbers (box_format '" + format + "'), got " +
                      std::to_string(b.size()));
  return box_xywh(b.data(), format, who);
}

/// The crop a network sees for the box (x, y, w, h) at `box`: CropTransform::from_box.
Crop crop_from_box(const std::array<double, 4>& box, int width, int height, double padding, bool box_corner_origin,
                   bool keep_aspect) {
  hp::CropOptions<double> o;
  o.output_width = width;
  o.output_height = height;
  o.padding = padding;
  o.origin = box_corner_origin ? hp::BoxOrigin::PixelCorner : hp::BoxOrigin::PixelCentre;
  o.aspect = keep_aspect ? hp::CropAspect::Keep : hp::CropAspect::Stretch;
  return unwrap(Crop::from_box(hp::Box<double>{box[0], box[1], box[2], box[3]}, o));
}

/// The crop of one detection: a CropTransform as given, or a box cropped (square) to the
/// codec's input size.
Crop crop_of(const py::handle& box, const std::string& format, const hp::HeatmapCodec<double>& codec, double padding,
             bool box_corner_origin) {
  if (py::isinstance<Crop>(box)) return box.cast<Crop>();
  return crop_from_box(as_box(box, format, "estimate_pose"), codec.input_width, codec.input_height, padding,
                       box_corner_origin, true);
}

/// The options every keypoint-to-pose call takes from Python keywords.
struct PoseKeywords {
  int image_width = 0, image_height = 0;
  double max_rotation_std_deg = 0, max_translation_std = 0;
  void apply(hp::KeypointPoseOptions<double>& o) const {
    o.gate.image_width = image_width;
    o.gate.image_height = image_height;
    o.gate.max_rotation_std_deg = max_rotation_std_deg;
    o.gate.max_translation_std = max_translation_std;
  }
};

/// (K, 2, 2) matrices, or None: a vector of K 2x2 (empty for None).
std::vector<Eigen::Matrix2d> as_matrices2(const py::object& obj, py::ssize_t k, const char* name) {
  std::vector<Eigen::Matrix2d> out;
  if (obj.is_none()) return out;
  const auto a = as_contiguous<double>(obj, name);
  if (a.ndim() != 3 || a.shape(0) != k || a.shape(1) != 2 || a.shape(2) != 2)
    raise_value_error(std::string(name) + ": expected shape (" + std::to_string(k) + ", 2, 2)");
  out.resize(static_cast<std::size_t>(k));
  for (py::ssize_t i = 0; i < k; ++i)
    out[static_cast<std::size_t>(i)] << a.data()[4 * i], a.data()[4 * i + 1], a.data()[4 * i + 2], a.data()[4 * i + 3];
  return out;
}

/// The ImageKeypoints of pose_from_keypoints' arguments: xy (K, 2) image px; information or
/// covariances (K, 2, 2) (one of them, or neither); scores (K,); valid (K,) bools.
hp::ImageKeypoints<double> as_image_keypoints(const py::handle& xy, const py::object& information,
                                              const py::object& covariances, const py::object& scores,
                                              const py::object& valid) {
  hp::ImageKeypoints<double> kp;
  const auto rows = as_rows<double, 2>(xy, "keypoints_xy");
  kp.xy = rows.map;
  const py::ssize_t k = kp.xy.cols();
  if (!information.is_none() && !covariances.is_none())
    raise_value_error("pose_from_keypoints: give information or covariances, not both");
  kp.information = as_matrices2(information, k, "information");
  if (!covariances.is_none()) {
    kp.information = as_matrices2(covariances, k, "covariances");
    for (std::size_t i = 0; i < kp.information.size(); ++i) {
      const Eigen::Matrix2d c = kp.information[i];
      const double det = c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0);
      if (!(std::isfinite(det) && det > 0 && c(0, 0) > 0))
        raise_value_error("pose_from_keypoints: covariances[" + std::to_string(i) + "] is not positive definite");
      kp.information[i] << c(1, 1) / det, -c(0, 1) / det, -c(1, 0) / det, c(0, 0) / det;
    }
  }
  if (!scores.is_none()) {
    const auto a = as_contiguous<double>(scores, "scores");
    if (a.ndim() != 1 || a.shape(0) != k) raise_value_error("scores: expected shape (" + std::to_string(k) + ",)");
    kp.scores.assign(a.data(), a.data() + k);
  }
  if (!valid.is_none()) {
    const auto a = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(valid);
    if (!a || a.ndim() != 1 || a.shape(0) != k) raise_value_error("valid: expected a (" + std::to_string(k) + ",) bool array");
    kp.valid = hp::InlierMask::Constant(k, false);
    for (py::ssize_t i = 0; i < k; ++i) kp.valid[i] = a.data()[i];
  }
  return kp;
}

/// The GIL released, one detection's RGB or RGB-D call.
template <typename F>
hp::KeypointPoseResult<double> run_pose(F&& f) {
  py::gil_scoped_release release;
  return f();
}

// ---- CropTransform: checked construction, value semantics, pickling.

Crop make_crop(double left, double top, double scale_x, double scale_y, int width, int height) {
  if (!(std::isfinite(left) && std::isfinite(top) && std::isfinite(scale_x) && std::isfinite(scale_y)))
    raise_value_error("CropTransform: left, top and the scales must be finite");
  if (!(scale_x > 0 && scale_y > 0 && width > 0 && height > 0))
    raise_value_error("CropTransform: the scales and the size must be > 0");
  return Crop(left, top, scale_x, scale_y, width, height);
}

py::object crop_state(const Crop& c) {
  return py::make_tuple(kStateVersion, c.left(), c.top(), c.scale_x(), c.scale_y(), c.width(), c.height());
}

Crop crop_from_state(const py::object& state) {
  const char* type = "CropTransform";
  const py::tuple f = state_fields(state, type, 6);
  const double left = state_value<double>(f, 0, type, "left"), top = state_value<double>(f, 1, type, "top");
  const double sx = state_value<double>(f, 2, type, "scale_x"), sy = state_value<double>(f, 3, type, "scale_y");
  const int w = state_value<int>(f, 4, type, "width"), h = state_value<int>(f, 5, type, "height");
  try {
    return make_crop(left, top, sx, sy, w, h);
  } catch (const py::value_error& e) {
    raise_bad_state(type, e.what());
  }
}

bool crop_equal(const Crop& a, const py::object& other) {
  return py::isinstance<Crop>(other) && crop_state(a).equal(crop_state(other.cast<const Crop&>()));
}
py::int_ crop_hash(const Crop& c) { return py::int_(py::hash(crop_state(c))); }
std::string crop_repr(const Crop& c) {
  return "CropTransform(left=" + py::repr(py::float_(c.left())).cast<std::string>() +
         ", top=" + py::repr(py::float_(c.top())).cast<std::string>() +
         ", scale_x=" + py::repr(py::float_(c.scale_x())).cast<std::string>() +
         ", scale_y=" + py::repr(py::float_(c.scale_y())).cast<std::string>() + ", width=" + std::to_string(c.width()) +
         ", height=" + std::to_string(c.height()) + ")";
}

// ---- The results: pickled field by field (arrays copied on load).

py::object pnp_state(const PnpResult& r) {
  return py::make_tuple(kStateVersion, r.success, r.R, r.t, r.inliers, r.num_inliers, r.iterations, r.inlier_rms_px,
                        r.error);
}

PnpResult pnp_from_state(const py::object& state) {
  const char* type = "PnpResult";
  const py::tuple f = state_fields(state, type, 8);
  PnpResult r;
  r.success = state_value<bool>(f, 0, type, "success");
  r.R = state_array<double>(f, 1, type, "R", {3, 3});
  r.t = state_array<double>(f, 2, type, "t", {3});
  r.inliers = state_array<bool>(f, 3, type, "inliers", {-1});
  r.num_inliers = state_value<int>(f, 4, type, "num_inliers");
  r.iterations = state_value<int>(f, 5, type, "iterations");
  r.inlier_rms_px = state_value<double>(f, 6, type, "inlier_rms_px");
  r.error = state_value<std::string>(f, 7, type, "error");
  return r;
}

py::object pose_state(const PoseResult& r) {
  return py::make_tuple(kStateVersion, r.success, r.R, r.t, r.quality, r.threshold_px, r.inlier_rms_px, r.num_used,
                        r.num_inliers, r.iterations, r.used, r.inliers, r.depth_inliers, r.keypoint_valid,
                        r.keypoints_xy, r.keypoint_scores, r.covariance, r.rotation_std_deg, r.translation_std,
                        r.rejection, r.error, r.timings_us);
}

PoseResult pose_from_state(const py::object& state) {
  const char* type = "PoseEstimate";
  const py::tuple f = state_fields(state, type, 21);
  PoseResult r;
  r.success = state_value<bool>(f, 0, type, "success");
  r.R = state_array<double>(f, 1, type, "R", {3, 3});
  r.t = state_array<double>(f, 2, type, "t", {3});
  r.quality = state_value<double>(f, 3, type, "quality");
  r.threshold_px = state_value<double>(f, 4, type, "threshold_px");
  r.inlier_rms_px = state_value<double>(f, 5, type, "inlier_rms_px");
  r.num_used = state_value<int>(f, 6, type, "num_used");
  r.num_inliers = state_value<int>(f, 7, type, "num_inliers");
  r.iterations = state_value<int>(f, 8, type, "iterations");
  r.used = state_array_any<bool>(f, 9, type, "used");
  r.inliers = state_array_any<bool>(f, 10, type, "inliers");
  r.depth_inliers = state_array_any<bool>(f, 11, type, "depth_inliers");
  r.keypoint_valid = state_array_any<bool>(f, 12, type, "keypoint_valid");
  r.keypoints_xy = state_array_any<double>(f, 13, type, "keypoints_xy");
  r.keypoint_scores = state_array_any<double>(f, 14, type, "keypoint_scores");
  r.covariance = state_array<double>(f, 15, type, "covariance", {6, 6});
  r.rotation_std_deg = state_array<double>(f, 16, type, "rotation_std_deg", {3});
  r.translation_std = state_array<double>(f, 17, type, "translation_std", {3});
  r.rejection = state_value<std::string>(f, 18, type, "rejection");
  r.error = state_value<std::string>(f, 19, type, "error");
  if (!py::isinstance<py::dict>(f[20])) raise_bad_state(type, "timings_us must be a dict");
  r.timings_us = py::dict(f[20]);  // a copy
  return r;
}

using Gate = hp::GateReport<double>;
constexpr int kGateFailures = static_cast<int>(hp::GateFailure::Uncertain) + 1;

py::object gate_state(const Gate& g) {
  return py::make_tuple(kStateVersion, static_cast<int>(g.rejection), g.quality, g.inlier_fraction, g.spread_ratio,
                        g.mirror_ratio, g.scale_ratio, g.image_scale);
}

Gate gate_from_state(const py::object& state) {
  const char* type = "GateReport";
  const py::tuple f = state_fields(state, type, 7);
  const int rejection = state_value<int>(f, 0, type, "rejection");
  if (rejection < 0 || rejection >= kGateFailures) raise_bad_state(type, "unknown rejection " + std::to_string(rejection));
  Gate g;
  g.rejection = static_cast<hp::GateFailure>(rejection);
  g.quality = state_value<double>(f, 1, type, "quality");
  g.inlier_fraction = state_value<double>(f, 2, type, "inlier_fraction");
  g.spread_ratio = state_value<double>(f, 3, type, "spread_ratio");
  g.mirror_ratio = state_value<double>(f, 4, type, "mirror_ratio");
  g.scale_ratio = state_value<double>(f, 5, type, "scale_ratio");
  g.image_scale = state_value<double>(f, 6, type, "image_scale");
  return g;
}

}  // namespace

void bind_pose(py::module_& m) {
  py::class_<Crop>(m, "CropTransform",
                   "The similarity between image px and crop px of one detection: crop = (image - (left, top)) * scale.\n"
                   "A value (==, hash); pickleable (copy / deepcopy too).")
      .def(py::init(&make_crop), py::arg("left"), py::arg("top"), py::arg("scale_x"),
           py::arg("scale_y"), py::arg("width"), py::arg("height"))
      .def_static(
          "from_box",
          [](const py::handle& box, int width, int height, double padding, bool box_corner_origin, bool keep_aspect,
             const std::string& box_format) {
            return crop_from_box(as_box(box, box_format, "CropTransform.from_box"), width, height, padding,
                                 box_corner_origin, keep_aspect);
          },
          py::arg("box"), py::arg("width") = 256, py::arg("height") = 256, py::arg("padding") = 1.0,
          py::arg("box_corner_origin") = false, py::arg("keep_aspect") = true, py::arg("box_format") = "xywh",
          "The crop a network sees for a detection box: scaled by padding about its centre, grown to the output's\n"
          "aspect ratio (keep_aspect), resampled to width x height. box_format: 'xywh' (x, y, width, height, the\n"
          "default), 'xyxy' (corners x1, y1, x2, y2) or 'cxcywh' (centre, size); the crop must be the network's\n"
          "input size (estimate_pose checks it against the codec).")
      .def_property_readonly("left", &Crop::left)
      .def_property_readonly("top", &Crop::top)
      .def_property_readonly("scale_x", &Crop::scale_x)
      .def_property_readonly("scale_y", &Crop::scale_y)
      .def_property_readonly("width", &Crop::width)
      .def_property_readonly("height", &Crop::height)
      .def("__eq__", &crop_equal)
      .def("__hash__", &crop_hash)
      .def("__repr__", &crop_repr)
      .def(py::pickle(&crop_state, &crop_from_state))
      .def(
          "image_to_crop",
          [](const Crop& c, const py::handle& xy) {
            const auto rows = as_rows<double, 2>(xy, "xy");
            Matrix2X<double> out = c.image_to_crop(rows.map);
            return to_rows<double, 2>(std::move(out));
          },
          py::arg("xy"), "(K, 2) image px -> crop px")
      .def(
          "crop_to_image",
          [](const Crop& c, const py::handle& xy) {
            const auto rows = as_rows<double, 2>(xy, "xy");
            Matrix2X<double> out = c.crop_to_image(rows.map);
            return to_rows<double, 2>(std::move(out));
          },
          py::arg("xy"), "(K, 2) crop px -> image px")
      .def(
          "crop_camera",
          [](const Crop& c, const py::object& camera, const py::object& camera_matrix, const py::object& dist_coeffs,
             const py::object& fisheye) {
            const CameraModel model =
                camera_model_of("CropTransform.crop_camera", camera, camera_matrix, dist_coeffs, fisheye);
            // The lens acts on normalised coordinates, the crop on pixels: only K changes.
            return CameraModel::make(model.kind, c.crop_camera(model.pinhole), model.coefficients,
                                     "CropTransform.crop_camera");
          },
          py::arg("camera") = py::none(), py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS,
          "The camera of the crop (a CameraModel): projecting with it gives crop px; the same lens, the crop's K.\n"
          HEATPOSE_PY_CAMERA_DOC);

  m.def(
      "epnp",
      [](const py::handle& points_3d, const py::handle& points_2d, const py::object& camera,
         const py::object& camera_matrix, const py::object& dist_coeffs, const py::object& fisheye) {
        const PointPair p = as_correspondences(points_3d, points_2d, "epnp");
        const AnyCamera cam = camera_of("epnp", camera, camera_matrix, dist_coeffs, fisheye);
        const hp::Pose<double> result = unwrap(without_gil([&] {
          return with_camera(cam, [&](const auto& c) { return hp::epnp(p.points.map, p.pixels.map, c); });
        }));
        return py::make_tuple(to_numpy(result.R), to_numpy(result.t));
      },
      py::arg("points_3d"), py::arg("points_2d"), py::arg("camera") = py::none(), py::kw_only(),
      HEATPOSE_PY_CAMERA_KWARGS,
      "EPnP (+ Gauss-Newton) on N >= 4 correspondences: (R, t) object -> camera.\n" HEATPOSE_PY_CAMERA_DOC
      "Raises PoseError for degenerate geometry (coincident or collinear points).");

  py::class_<PnpResult>(m, "PnpResult", "solve_pnp_ransac's result (success False: no model had enough inliers).")
      .def_readonly("success", &PnpResult::success)
      .def_readonly("R", &PnpResult::R)
      .def_readonly("t", &PnpResult::t)
      .def_readonly("inliers", &PnpResult::inliers)
      .def_readonly("num_inliers", &PnpResult::num_inliers)
      .def_readonly("iterations", &PnpResult::iterations)
      .def_readonly("inlier_rms_px", &PnpResult::inlier_rms_px)
      .def_readonly("error", &PnpResult::error)
      .def("__bool__", [](const PnpResult& r) { return r.success; })
      .def(py::pickle(&pnp_state, &pnp_from_state));

  m.def(
      "solve_pnp_ransac",
      [](const py::handle& points_3d, const py::handle& points_2d, const py::object& camera,
         const py::object& camera_matrix, const py::object& dist_coeffs, const py::object& fisheye, double threshold_px,
         const std::string& solver, int max_iterations, int min_iterations, double confidence, std::uint64_t seed,
         bool local_optimization, const py::object& weights) {
        const PointPair p = as_correspondences(points_3d, points_2d, "solve_pnp_ransac");
        const AnyCamera cam = camera_of("solve_pnp_ransac", camera, camera_matrix, dist_coeffs, fisheye);
        hp::PnpRansacOptions<double> o;
        o.threshold_px = threshold_px;
        o.solver = solver_of(solver);
        o.ransac.max_iterations = max_iterations;
        o.ransac.min_iterations = min_iterations;
        o.ransac.confidence = confidence;
        o.ransac.seed = seed;
        o.ransac.local_optimization = local_optimization;
        hp::PointTerms<double> terms;
        py::array_t<double, py::array::c_style> w;
        if (!weights.is_none()) {
          w = as_contiguous<double>(weights, "weights");
          if (w.ndim() != 1 || w.shape(0) != p.points.map.cols())
            raise_value_error("solve_pnp_ransac: weights must have one entry per point");
          terms.weights = w.data();
        }
        hp::PnpRansacResult<double> r;
        {
          py::gil_scoped_release release;
          r = with_camera(cam, [&](const auto& c) { return hp::solve_pnp_ransac(p.points.map, p.pixels.map, c, o, terms); });
        }
        if (!r && r.error().code == hp::ErrorCode::InvalidArgument) raise_error(r.error());
        PnpResult out;
        out.success = static_cast<bool>(r);
        out.R = to_numpy(r.pose.R);
        out.t = to_numpy(r.pose.t);
        out.inliers = mask_out(r.inliers);
        out.num_inliers = r.num_inliers;
        out.iterations = r.iterations;
        out.inlier_rms_px = r.inlier_rms_px;
        out.error = r ? std::string() : r.error().message;
        return out;
      },
      py::arg("points_3d"), py::arg("points_2d"), py::arg("camera") = py::none(), py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS,
      py::arg("threshold_px") = 3.0,
      py::arg("solver") = "p3p", py::arg("max_iterations") = 10000, py::arg("min_iterations") = 10,
      py::arg("confidence") = 0.9999, py::arg("seed") = 0x2545F4914F6CDD1Dull, py::arg("local_optimization") = true,
      py::arg("weights") = py::none(),
      "PnP + RANSAC (P3P or EPnP samples, local optimisation, final refinement): points_3d (N, 3), points_2d (N, 2)\n"
      "image px.\n" HEATPOSE_PY_CAMERA_DOC "threshold_px is in image px (through the lens). Bad input raises\n"
      "ValueError; no consensus gives success False with .error.");

  py::class_<PoseResult>(m, "PoseEstimate", "estimate_pose's result: .success, .R, .t (object -> camera), and why.")
      .def_readonly("success", &PoseResult::success)
      .def_readonly("R", &PoseResult::R)
      .def_readonly("t", &PoseResult::t)
      .def_readonly("covariance", &PoseResult::covariance,
                    "(6, 6) covariance of the pose (zero unless success): rows/columns (w, dt), w the rotation tangent in\n"
                    "the camera frame in rad (R_true = exp([w]x) R), dt the translation in model units")
      .def_readonly("rotation_std_deg", &PoseResult::rotation_std_deg, "(3,) std of the rotation about camera x, y, z, deg")
      .def_readonly("translation_std", &PoseResult::translation_std, "(3,) std of the translation along camera x, y, z")
      .def_readonly("quality", &PoseResult::quality)
      .def_readonly("threshold_px", &PoseResult::threshold_px)
      .def_readonly("inlier_rms_px", &PoseResult::inlier_rms_px)
      .def_readonly("num_used", &PoseResult::num_used)
      .def_readonly("num_inliers", &PoseResult::num_inliers)
      .def_readonly("iterations", &PoseResult::iterations)
      .def_readonly("used", &PoseResult::used)
      .def_readonly("inliers", &PoseResult::inliers)
      .def_readonly("depth_inliers", &PoseResult::depth_inliers)
      .def_readonly("keypoints_xy", &PoseResult::keypoints_xy, "(K, 2) decoded keypoints, image px (estimate_pose)")
      .def_readonly("keypoint_scores", &PoseResult::keypoint_scores)
      .def_readonly("keypoint_valid", &PoseResult::keypoint_valid)
      .def_readonly("rejection", &PoseResult::rejection, "why the validity gate rejected the pose ('accepted' if not)")
      .def_readonly("error", &PoseResult::error)
      .def_readonly("timings_us", &PoseResult::timings_us)
      .def("__bool__", [](const PoseResult& r) { return r.success; })
      .def(py::pickle(&pose_state, &pose_from_state));

  m.def(
      "estimate_pose",
      [](const py::handle& heatmaps, const py::handle& box, const py::object& camera, const py::handle& keypoints_3d,
         const py::object& camera_matrix, const py::object& dist_coeffs, const py::object& fisheye,
         const hp::HeatmapCodec<double>& codec, const py::object& depth, double depth_scale, const std::string& preset,
         const std::string& refinement, double padding, bool box_corner_origin, const std::string& box_format,
         int image_width, int image_height, const py::object& min_score, const py::object& negative_tolerance,
         double max_rotation_std_deg, double max_translation_std, int threads) {
        const MapArray maps = as_maps(heatmaps, "estimate_pose: heatmaps", 3, 4);
        const AnyCamera cam = camera_of("estimate_pose", camera, camera_matrix, dist_coeffs, fisheye);
        const auto model = as_rows<double, 3>(keypoints_3d, "keypoints_3d");
        hp::PipelineOptions<double> o;
        if (preset == "paper") o = hp::PipelineOptions<double>::paper();
        else if (preset != "default") raise_value_error("estimate_pose: preset must be 'default' or 'paper'");
        o.heatmap.codec = codec;
        if (refinement == "argmax") o.heatmap.decoding.refinement = hp::Refinement::Argmax;
        else if (refinement == "dark") o.heatmap.decoding.refinement = hp::Refinement::Dark;
        else if (refinement != "preset") raise_value_error("estimate_pose: refinement must be 'preset', 'dark' or 'argmax'");
        if (!min_score.is_none()) o.heatmap.decoding.min_score = min_score.cast<double>();
        if (!negative_tolerance.is_none()) o.heatmap.decoding.negative_tolerance = negative_tolerance.cast<double>();
        PoseKeywords{image_width, image_height, max_rotation_std_deg, max_translation_std}.apply(o.pose);
        hp::DepthOptions<double> depth_options;
        depth_options.depth_scale = depth_scale;
        const bool batch = maps.shape.size() == 4;
        if (!batch) {
          const hp::CropTransform<double> crop = crop_of(box, box_format, codec, padding, box_corner_origin);
          hp::PipelineResult<double> r;
          if (depth.is_none()) {
            py::gil_scoped_release release;
            r = with_view<3>(maps, [&](const auto& view) {
              return with_camera(cam, [&](const auto& c) { return hp::estimate_pose(view, crop, c, model.map, o); });
            });
          } else {
            const auto d = as_contiguous<float>(depth, "depth");
            if (d.ndim() != 2) raise_value_error("estimate_pose: depth must be an (H, W) array");
            const hp::TensorView<const float, 2> depth_view(d.data(), {d.shape(0), d.shape(1)});
            py::gil_scoped_release release;
            r = with_view<3>(maps, [&](const auto& view) {
              return with_camera(cam, [&](const auto& c) {
                return hp::estimate_pose(view, crop, c, model.map, depth_view, o, depth_options);
              });
            });
          }
          if (!r && r.error().code == hp::ErrorCode::InvalidArgument) raise_error(r.error());
          return py::cast(to_python(r));
        }
        if (!depth.is_none()) raise_value_error("estimate_pose: depth is supported for one detection ((K, H, W) maps)");
        std::vector<hp::CropTransform<double>> crops;
        if (py::isinstance<py::list>(box) || py::isinstance<py::tuple>(box)) {
          for (const py::handle item : box) crops.push_back(crop_of(item, box_format, codec, padding, box_corner_origin));
        } else {
          const auto boxes = as_contiguous<double>(box, "boxes");
          if (boxes.ndim() != 2 || boxes.shape(1) != 4)
            raise_value_error("estimate_pose: batched maps (N, K, H, W) need boxes of shape (N, 4) or N crops");
          for (py::ssize_t i = 0; i < boxes.shape(0); ++i)
            crops.push_back(crop_from_box(box_xywh(boxes.data() + 4 * i, box_format, "estimate_pose"), codec.input_width,
                                          codec.input_height, padding, box_corner_origin, true));
        }
        if (static_cast<hp::TensorIndex>(crops.size()) != maps.shape[0])
          raise_value_error("estimate_pose: " + std::to_string(crops.size()) + " boxes for " +
                            std::to_string(maps.shape[0]) + " detections");
        std::vector<hp::PipelineResult<double>> results;
        {
          py::gil_scoped_release release;
          results = with_view<4>(maps, [&](const auto& view) {
            return with_camera(cam, [&](const auto& c) {
              return hp::estimate_pose(view, crops, c, model.map, o, hp::ParallelOptions{threads});
            });
          });
        }
        py::list out;
        for (const auto& r : results) {
          if (!r && r.error().code == hp::ErrorCode::InvalidArgument) raise_error(r.error());
          out.append(to_python(r));
        }
        return py::object(out);
      },
      py::arg("heatmaps"), py::arg("box"), py::arg("camera") = py::none(), py::arg("keypoints_3d"), py::kw_only(),
      HEATPOSE_PY_CAMERA_KWARGS, py::arg("codec") = hp::HeatmapCodec<double>(), py::arg("depth") = py::none(), py::arg("depth_scale") = 1.0,
      py::arg("preset") = "default", py::arg("refinement") = "preset", py::arg("padding") = 1.0,
      py::arg("box_corner_origin") = false, py::arg("box_format") = "xywh", py::arg("image_width") = 0,
      py::arg("image_height") = 0, py::arg("min_score") = py::none(), py::arg("negative_tolerance") = py::none(),
      py::arg("max_rotation_std_deg") = 0.0, py::arg("max_translation_std") = 0.0, py::arg("threads") = 1,
      "Heatmaps of one detection (K, H, W), or of N detections (N, K, H, W) with boxes (N, 4), to the object's pose.\n"
      "box: the detection in image px (box_format 'xywh' = x, y, width, height; 'xyxy' = corners; 'cxcywh'), cropped\n"
      "(padding x, square) to the codec's input size, as the network saw it, or the CropTransform itself (a list of\n"
      "them for a batch; its size must be the codec's input size). keypoints_3d (K, 3) in the object frame.\n"
      HEATPOSE_PY_CAMERA_DOC "depth: an\n"
      "optional (H, W) map registered to the image (depth_scale converts to model units; 0 = no measurement). preset\n"
      "'paper' is the HeatNet paper's configuration. min_score / negative_tolerance: the decoder's (None: the preset's).\n"
      "max_rotation_std_deg / max_translation_std: reject poses more uncertain (0: no limit). A success carries\n"
      ".covariance (6x6). Bad input raises ValueError; a pose the data does not support gives success False.");

  m.def(
      "pose_from_keypoints",
      [](const py::handle& keypoints_xy, const py::object& camera, const py::handle& keypoints_3d,
         const py::object& camera_matrix, const py::object& dist_coeffs, const py::object& fisheye,
         const py::object& information, const py::object& covariances, const py::object& scores,
         const py::object& valid, double threshold_px, const py::object& depth, double depth_scale, double depth_sigma,
         int image_width, int image_height, double max_rotation_std_deg, double max_translation_std) {
        const hp::ImageKeypoints<double> kp = as_image_keypoints(keypoints_xy, information, covariances, scores, valid);
        const AnyCamera cam = camera_of("pose_from_keypoints", camera, camera_matrix, dist_coeffs, fisheye);
        const auto model = as_rows<double, 3>(keypoints_3d, "keypoints_3d");
        hp::KeypointPoseOptions<double> o;
        o.pnp.threshold_px = threshold_px;
        PoseKeywords{image_width, image_height, max_rotation_std_deg, max_translation_std}.apply(o);
        hp::KeypointPoseResult<double> r;
        if (depth.is_none()) {
          r = run_pose([&] {
            return with_camera(cam, [&](const auto& c) { return hp::pose_from_keypoints(kp, c, model.map, o); });
          });
        } else {
          const auto d = as_contiguous<float>(depth, "depth");
          if (d.ndim() != 2) raise_value_error("pose_from_keypoints: depth must be an (H, W) array");
          const hp::TensorView<const float, 2> depth_view(d.data(), {d.shape(0), d.shape(1)});
          hp::DepthOptions<double> depth_options;
          depth_options.depth_scale = depth_scale;
          depth_options.depth_sigma = depth_sigma;
          hp::RgbdWorkspace<double> ws;
          r = run_pose([&] {
            return with_camera(cam, [&](const auto& c) {
              return hp::pose_from_keypoints(kp, c, model.map, depth_view, o, depth_options, ws);
            });
          });
        }
        if (!r && r.error().code == hp::ErrorCode::InvalidArgument) raise_error(r.error());
        PoseResult out = to_python(r);
        out.keypoints_xy = to_rows<double, 2>(Matrix2X<double>(kp.xy));
        out.keypoint_scores = py::array_t<double>(kp.size());
        out.keypoint_valid = py::array_t<bool>(kp.size());
        for (Eigen::Index i = 0; i < kp.size(); ++i) {
          out.keypoint_scores.mutable_data()[i] = kp.score(i);
          out.keypoint_valid.mutable_data()[i] = kp.is_valid(i);
        }
        return out;
      },
      py::arg("keypoints_xy"), py::arg("camera") = py::none(), py::arg("keypoints_3d"), py::kw_only(),
      HEATPOSE_PY_CAMERA_KWARGS, py::arg("information") = py::none(), py::arg("covariances") = py::none(), py::arg("scores") = py::none(),
      py::arg("valid") = py::none(), py::arg("threshold_px") = 3.0, py::arg("depth") = py::none(),
      py::arg("depth_scale") = 1.0, py::arg("depth_sigma") = 3.0, py::arg("image_width") = 0,
      py::arg("image_height") = 0, py::arg("max_rotation_std_deg") = 0.0, py::arg("max_translation_std") = 0.0,
      "The pose from K image keypoints (K, 2) in image px from any source (another decoder) and the K 3D\n"
      "keypoints: the same weighted RANSAC, refinement, covariance and validity gate as estimate_pose.\n"
      HEATPOSE_PY_CAMERA_DOC "information or covariances: (K, 2, 2) per keypoint, image px (neither: the noise is estimated\n"
      "from the residuals); scores (K,) confidences; valid (K,) False = missing; threshold_px: RANSAC's inlier\n"
      "threshold, image px. depth: an optional (H, W) map for the RGB-D path. Returns a PoseEstimate.");

  py::class_<hp::GateReport<double>>(m, "GateReport", "gate_pose's verdict: .accepted, .rejection and the numbers.")
      .def_property_readonly("accepted", [](const hp::GateReport<double>& g) { return static_cast<bool>(g); })
      .def_property_readonly("rejection", [](const hp::GateReport<double>& g) { return std::string(hp::to_string(g.rejection)); })
      .def_readonly("quality", &hp::GateReport<double>::quality)
      .def_readonly("inlier_fraction", &hp::GateReport<double>::inlier_fraction)
      .def_readonly("spread_ratio", &hp::GateReport<double>::spread_ratio)
      .def_readonly("mirror_ratio", &hp::GateReport<double>::mirror_ratio)
      .def_readonly("scale_ratio", &hp::GateReport<double>::scale_ratio)
      .def_readonly("image_scale", &hp::GateReport<double>::image_scale)
      .def("__bool__", [](const hp::GateReport<double>& g) { return static_cast<bool>(g); })
      .def(py::pickle(&gate_state, &gate_from_state));

  m.def(
      "gate_pose",
      [](const py::handle& R, const py::handle& t, const py::handle& keypoints_3d, const py::handle& inliers,
         const py::object& camera, const py::object& camera_matrix, const py::object& dist_coeffs,
         const py::object& fisheye, const py::object& num_used, const py::object& keypoints_xy,
         const py::object& information, const py::object& covariance, int image_width, int image_height,
         double max_rotation_std_deg, double max_translation_std) {
        const hp::Pose<double> pose = as_pose(R, t, "gate_pose");
        const auto model = as_rows<double, 3>(keypoints_3d, "keypoints_3d");
        const AnyCamera cam = camera_of("gate_pose", camera, camera_matrix, dist_coeffs, fisheye);
        const auto k = model.map.cols();
        const auto flags = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(inliers);
        if (!flags || flags.ndim() != 1 || flags.shape(0) != k)
          raise_value_error("gate_pose: inliers must be a (" + std::to_string(k) + ",) bool array");
        hp::InlierMask mask = hp::InlierMask::Constant(k, false);
        for (Eigen::Index i = 0; i < k; ++i) mask[i] = flags.data()[i];
        const int used = num_used.is_none() ? static_cast<int>(k) : num_used.cast<int>();
        if (used < 0 || used > k) raise_value_error("gate_pose: num_used must be in [0, K]");
        hp::PoseGateOptions<double> o;
        hp::KeypointPoseOptions<double> wrapper;
        PoseKeywords{image_width, image_height, max_rotation_std_deg, max_translation_std}.apply(wrapper);
        o = wrapper.gate;
        check(o.validate("gate_pose"));
        Eigen::Matrix<double, 6, 6> cov;
        const bool have_cov = !covariance.is_none();
        if (have_cov) {
          const auto c = as_contiguous<double>(covariance, "covariance");
          if (c.ndim() != 2 || c.shape(0) != 6 || c.shape(1) != 6) raise_value_error("gate_pose: covariance must be 6x6");
          for (int r = 0; r < 6; ++r)
            for (int col = 0; col < 6; ++col) cov(r, col) = c.data()[6 * r + col];
        }
        hp::ImageKeypoints<double> kp;
        const bool have_kp = !keypoints_xy.is_none();
        if (have_kp) {
          kp = as_image_keypoints(keypoints_xy, information, py::none(), py::none(), py::none());
          if (kp.size() != k) raise_value_error("gate_pose: keypoints_xy must have one row per 3D keypoint");
          check(kp.validate("gate_pose"));
        }
        return with_camera(cam, [&](const auto& c) {
          return hp::gate_pose(pose, model.map, mask, used, c, o, have_cov ? &cov : nullptr, have_kp ? &kp : nullptr);
        });
      },
      py::arg("R"), py::arg("t"), py::arg("keypoints_3d"), py::arg("inliers"), py::arg("camera") = py::none(),
      py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS, py::arg("num_used") = py::none(), py::arg("keypoints_xy") = py::none(), py::arg("information") = py::none(),
      py::arg("covariance") = py::none(), py::arg("image_width") = 0, py::arg("image_height") = 0,
      py::arg("max_rotation_std_deg") = 0.0, py::arg("max_translation_std") = 0.0,
      "The pose-validity gate on any pose (R, t) and its keypoints: inliers (K,) flags, num_used (default K);\n"
      "keypoints_xy (K, 2) image px (and information (K, 2, 2)) enable the mirror and scale checks; covariance\n"
      "(6, 6) the uncertainty limits.\n" HEATPOSE_PY_CAMERA_DOC "Returns a GateReport.");
}

}  // namespace heatpose_python
