// heatpose Python bindings: PnP, PnP + RANSAC, the validity gate and the heatmap -> pose
// pipeline (the options and result classes are in bind_pose_types.cpp). Every call takes
// the C++ options object of its C++ counterpart (`options=`; None: the defaults); the flat
// ones also take its fields as keywords. A result whose failure is bad input raises
// ValueError; a pose the data does not support is a result with success False.
#include "common.hpp"
#include "options.hpp"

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

using Pipeline = hp::PipelineOptions<double>;
using KeypointOptions = hp::KeypointPoseOptions<double>;
using DepthOptions = hp::DepthOptions<double>;

/// r, unless it failed on bad input (then ValueError with its message).
template <typename R>
R checked(R&& r) {
  if (!r && r.error().code == hp::ErrorCode::InvalidArgument) raise_error(r.error());
  return std::forward<R>(r);
}

/// (K,) flags (bools, or anything numpy converts) as a mask; ValueError naming `name`.
hp::InlierMask as_mask(const py::handle& flags, Eigen::Index k, const std::string& name) {
  const auto a = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(flags);
  if (!a || a.ndim() != 1 || a.shape(0) != k) {
    PyErr_Clear();
    raise_value_error(name + ": expected a (" + std::to_string(k) + ",) bool array");
  }
  hp::InlierMask mask(k);
  for (Eigen::Index i = 0; i < k; ++i) mask[i] = a.data()[i];
  return mask;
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

using CropOptions = hp::CropOptions<double>;

/// The crop a network sees for the box (x, y, w, h): CropTransform::from_box.
Crop crop_from_box(const std::array<double, 4>& box, const CropOptions& o) {
  return unwrap(Crop::from_box(hp::Box<double>{box[0], box[1], box[2], box[3]}, o));
}

/// The crop options of estimate_pose: `crop` as given, or (None) a square crop of the
/// codec's input size with padding 1.
CropOptions crop_options_of(const py::object& crop, const hp::HeatmapCodec<double>& codec) {
  if (!crop.is_none()) return options_of<CropOptions>(crop, py::dict(), "estimate_pose: crop");
  CropOptions o;
  o.output_width = codec.input_width;
  o.output_height = codec.input_height;
  return o;
}

/// The crop of one detection: a CropTransform as given, or a box in `format` cropped with `o`.
Crop crop_of(const py::handle& box, const std::string& format, const CropOptions& o) {
  if (py::isinstance<Crop>(box)) return box.cast<Crop>();
  return crop_from_box(as_box(box, format, "estimate_pose"), o);
}

/// The N crops of a batch: a list / tuple of boxes or CropTransforms, or an (N, 4) array.
std::vector<Crop> crops_of(const py::handle& boxes, const std::string& format, const CropOptions& o,
                           hp::TensorIndex n) {
  std::vector<Crop> crops;
  if (py::isinstance<py::list>(boxes) || py::isinstance<py::tuple>(boxes)) {
    for (const py::handle item : boxes) crops.push_back(crop_of(item, format, o));
  } else {
    const auto b = as_contiguous<double>(boxes, "boxes");
    if (b.ndim() != 2 || b.shape(1) != 4)
      raise_value_error("estimate_pose: batched maps (N, K, H, W) need boxes of shape (N, 4) or N crops");
    for (py::ssize_t i = 0; i < b.shape(0); ++i)
      crops.push_back(crop_from_box(box_xywh(b.data() + 4 * i, format, "estimate_pose"), o));
  }
  if (static_cast<hp::TensorIndex>(crops.size()) != n)
    raise_value_error("estimate_pose: " + std::to_string(crops.size()) + " boxes for " + std::to_string(n) +
                      " detections");
  return crops;
}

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
  if (!valid.is_none()) kp.valid = as_mask(valid, k, "valid");
  return kp;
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

// ---- The calls.

py::tuple epnp(const ArrayLike& points_3d, const ArrayLike& points_2d, const CameraArg& camera,
               const OptionalArray& camera_matrix, const OptionalArray& dist_coeffs, const OptionalArray& fisheye) {
  const PointPair p = as_correspondences(points_3d, points_2d, "epnp");
  const AnyCamera cam = camera_of("epnp", camera, camera_matrix, dist_coeffs, fisheye);
  const hp::Pose<double> pose = unwrap(without_gil(
      [&] { return with_camera(cam, [&](const auto& c) { return hp::epnp(p.points.map, p.pixels.map, c); }); }));
  return py::make_tuple(to_numpy(pose.R), to_numpy(pose.t));
}

hp::PnpRansacResult<double> solve_pnp_ransac(const ArrayLike& points_3d, const ArrayLike& points_2d,
                                             const CameraArg& camera, const OptionalArray& camera_matrix,
                                             const OptionalArray& dist_coeffs, const OptionalArray& fisheye,
                                             const OptionalOf<hp::PnpRansacOptions<double>>& options,
                                             const OptionalArray& weights, const py::kwargs& fields) {
  const auto o = options_of<hp::PnpRansacOptions<double>>(options, fields, "solve_pnp_ransac");
  const PointPair p = as_correspondences(points_3d, points_2d, "solve_pnp_ransac");
  const AnyCamera cam = camera_of("solve_pnp_ransac", camera, camera_matrix, dist_coeffs, fisheye);
  hp::PointTerms<double> terms;
  py::array_t<double, py::array::c_style> w;
  if (!weights.is_none()) {
    w = as_contiguous<double>(weights, "weights");
    if (w.ndim() != 1 || w.shape(0) != p.points.map.cols())
      raise_value_error("solve_pnp_ransac: weights must have one entry per point");
    terms.weights = w.data();
  }
  return checked(without_gil([&] {
    return with_camera(cam,
                       [&](const auto& c) { return hp::solve_pnp_ransac(p.points.map, p.pixels.map, c, o, terms); });
  }));
}

/// The pipeline options of estimate_pose: `options` (None: the defaults) with `codec` (if
/// given: its grid and its decoding) as its codec. Both given with different codecs is a
/// ValueError (the one passed as codec= would silently replace, e.g., paper()'s argmax).
Pipeline pipeline_options_of(const py::object& options, const py::object& codec) {
  Pipeline o = options_of<Pipeline>(options, py::dict(), "estimate_pose");
  if (!codec.is_none()) {
    using CodecD = hp::HeatmapCodec<double>;
    if (!py::isinstance<CodecD>(codec)) raise_type_error("estimate_pose: codec must be a heatpose.HeatmapCodec");
    if (!options.is_none() && !py::cast(o.codec).equal(py::cast(CodecD{})) && !py::cast(o.codec).equal(codec))
      raise_value_error(
          "estimate_pose: codec= and options.codec differ; pass the codec once (options=PipelineOptions(codec=c) or "
          "PipelineOptions.paper(c))");
    o.codec = codec.cast<CodecD>();
  }
  return o;
}

/// A read-only depth map (H, W) as float32, viewed in place when it is C-contiguous float32.
struct DepthMap {
  py::array_t<float, py::array::c_style> keep;
  hp::TensorView<const float, 2> view;
};
DepthMap depth_of(const py::object& depth, const char* who) {
  DepthMap d{as_contiguous<float>(depth, "depth"), {}};
  if (d.keep.ndim() != 2) raise_value_error(std::string(who) + ": depth must be an (H, W) array");
  d.view = hp::TensorView<const float, 2>(d.keep.data(), {d.keep.shape(0), d.keep.shape(1)});
  return d;
}

hp::PipelineResult<double> estimate_one(const MapArray& maps, const Crop& crop, const AnyCamera& cam,
                                        const Eigen::Map<const Matrix3X<double>>& model, const Pipeline& o,
                                        const py::object& depth, const py::object& depth_options) {
  if (depth.is_none())
    return checked(without_gil([&] {
      return with_view<3>(maps, [&](const auto& v) {
        return with_camera(cam, [&](const auto& c) { return hp::estimate_pose(v, crop, c, model, o); });
      });
    }));
  const DepthMap d = depth_of(depth, "estimate_pose");
  const auto depth_o = options_of<DepthOptions>(depth_options, py::dict(), "estimate_pose: depth_options");
  return checked(without_gil([&] {
    return with_view<3>(maps, [&](const auto& v) {
      return with_camera(cam, [&](const auto& c) { return hp::estimate_pose(v, crop, c, model, d.view, o, depth_o); });
    });
  }));
}

py::list estimate_batch(const MapArray& maps, const std::vector<Crop>& crops, const AnyCamera& cam,
                        const Eigen::Map<const Matrix3X<double>>& model, const Pipeline& o, int threads) {
  auto results = without_gil([&] {
    return with_view<4>(maps, [&](const auto& v) {
      return with_camera(
          cam, [&](const auto& c) { return hp::estimate_pose(v, crops, c, model, o, hp::ParallelOptions{threads}); });
    });
  });
  py::list out;
  for (auto& r : results) out.append(checked(std::move(r)));  // moved, not copied, into Python
  return out;
}

PoseOrPoses estimate_pose(const ArrayLike& heatmaps, const BoxArg& box, const CameraArg& camera,
                          const ArrayLike& keypoints_3d, const OptionalArray& camera_matrix,
                          const OptionalArray& dist_coeffs, const OptionalArray& fisheye,
                          const OptionalOf<hp::HeatmapCodec<double>>& codec, const OptionalOf<Pipeline>& options,
                          const OptionalOf<CropOptions>& crop, const std::string& box_format,
                          const OptionalArray& depth, const OptionalOf<DepthOptions>& depth_options, int threads) {
  const Pipeline o = pipeline_options_of(options, codec);
  const CropOptions crop_o = crop_options_of(crop, o.codec);
  const MapArray maps = as_maps(heatmaps, "estimate_pose: heatmaps", 3, 4);
  const AnyCamera cam = camera_of("estimate_pose", camera, camera_matrix, dist_coeffs, fisheye);
  const auto model = as_rows<double, 3>(keypoints_3d, "keypoints_3d");
  if (maps.shape.size() == 3)
    return PoseOrPoses(
        py::cast(estimate_one(maps, crop_of(box, box_format, crop_o), cam, model.map, o, depth, depth_options)));
  if (!depth.is_none()) raise_value_error("estimate_pose: depth is supported for one detection ((K, H, W) maps)");
  return PoseOrPoses(
      estimate_batch(maps, crops_of(box, box_format, crop_o, maps.shape[0]), cam, model.map, o, threads));
}

hp::KeypointPoseResult<double> pose_from_keypoints(const ArrayLike& keypoints_xy, const CameraArg& camera,
                                                   const ArrayLike& keypoints_3d, const OptionalArray& camera_matrix,
                                                   const OptionalArray& dist_coeffs, const OptionalArray& fisheye,
                                                   const OptionalArray& information, const OptionalArray& covariances,
                                                   const OptionalArray& scores, const OptionalArray& valid,
                                                   const OptionalOf<KeypointOptions>& options,
                                                   const OptionalArray& depth,
                                                   const OptionalOf<DepthOptions>& depth_options) {
  const auto o = options_of<KeypointOptions>(options, py::dict(), "pose_from_keypoints");
  const hp::ImageKeypoints<double> kp = as_image_keypoints(keypoints_xy, information, covariances, scores, valid);
  const AnyCamera cam = camera_of("pose_from_keypoints", camera, camera_matrix, dist_coeffs, fisheye);
  const auto model = as_rows<double, 3>(keypoints_3d, "keypoints_3d");
  if (depth.is_none())
    return checked(without_gil(
        [&] { return with_camera(cam, [&](const auto& c) { return hp::pose_from_keypoints(kp, c, model.map, o); }); }));
  const DepthMap d = depth_of(depth, "pose_from_keypoints");
  const auto depth_o = options_of<DepthOptions>(depth_options, py::dict(), "pose_from_keypoints: depth_options");
  return checked(without_gil([&] {
    hp::RgbdWorkspace<double> ws;
    return with_camera(
        cam, [&](const auto& c) { return hp::pose_from_keypoints(kp, c, model.map, d.view, o, depth_o, ws); });
  }));
}

/// gate_pose's optional inputs: the 6x6 covariance and the image keypoints.
struct GateInputs {
  bool have_cov = false, have_kp = false;
  Eigen::Matrix<double, 6, 6> cov;
  hp::ImageKeypoints<double> kp;
};
GateInputs gate_inputs(const py::object& covariance, const py::object& keypoints_xy, const py::object& information,
                       Eigen::Index k) {
  GateInputs in;
  if ((in.have_cov = !covariance.is_none())) {
    const auto c = as_contiguous<double>(covariance, "covariance");
    if (c.ndim() != 2 || c.shape(0) != 6 || c.shape(1) != 6) raise_value_error("gate_pose: covariance must be 6x6");
    in.cov = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(c.data());
  }
  if ((in.have_kp = !keypoints_xy.is_none())) {
    in.kp = as_image_keypoints(keypoints_xy, information, py::none(), py::none(), py::none());
    if (in.kp.size() != k) raise_value_error("gate_pose: keypoints_xy must have one row per 3D keypoint");
    check(in.kp.validate("gate_pose"));
  }
  return in;
}

hp::GateReport<double> gate_pose(const ArrayLike& R, const ArrayLike& t, const ArrayLike& keypoints_3d,
                                 const ArrayLike& inliers, const CameraArg& camera, const OptionalArray& camera_matrix,
                                 const OptionalArray& dist_coeffs, const OptionalArray& fisheye,
                                 const OptionalOf<int>& num_used, const OptionalArray& keypoints_xy,
                                 const OptionalArray& information, const OptionalArray& covariance,
                                 const OptionalOf<hp::PoseGateOptions<double>>& options, const py::kwargs& fields) {
  const auto o = options_of<hp::PoseGateOptions<double>>(options, fields, "gate_pose");
  check(o.validate("gate_pose"));
  const hp::Pose<double> pose = as_pose(R, t, "gate_pose");
  const auto model = as_rows<double, 3>(keypoints_3d, "keypoints_3d");
  const AnyCamera cam = camera_of("gate_pose", camera, camera_matrix, dist_coeffs, fisheye);
  const auto k = model.map.cols();
  const hp::InlierMask mask = as_mask(inliers, k, "gate_pose: inliers");
  const int used = num_used.is_none() ? static_cast<int>(k) : num_used.cast<int>();
  if (used < 0 || used > k) raise_value_error("gate_pose: num_used must be in [0, K]");
  const GateInputs in = gate_inputs(covariance, keypoints_xy, information, k);
  return with_camera(cam, [&](const auto& c) {
    return hp::gate_pose(pose, model.map, mask, used, c, o, in.have_cov ? &in.cov : nullptr,
                         in.have_kp ? &in.kp : nullptr);
  });
}

Crop from_box(const ArrayLike& box, const OptionalOf<CropOptions>& options, const std::string& box_format,
              const py::kwargs& fields) {
  return crop_from_box(as_box(box, box_format, "CropTransform.from_box"),
                       options_of<CropOptions>(options, fields, "CropTransform.from_box"));
}

py::array_t<double> image_to_crop(const Crop& c, const ArrayLike& xy) {
  const auto rows = as_rows<double, 2>(xy, "xy");
  return to_rows<double, 2>(Matrix2X<double>(c.image_to_crop(rows.map)));
}
py::array_t<double> crop_to_image(const Crop& c, const ArrayLike& xy) {
  const auto rows = as_rows<double, 2>(xy, "xy");
  return to_rows<double, 2>(Matrix2X<double>(c.crop_to_image(rows.map)));
}
CameraModel crop_camera(const Crop& c, const CameraArg& camera, const OptionalArray& camera_matrix,
                        const OptionalArray& dist_coeffs, const OptionalArray& fisheye) {
  const CameraModel model = camera_model_of("CropTransform.crop_camera", camera, camera_matrix, dist_coeffs, fisheye);
  // The lens acts on normalised coordinates, the crop on pixels: only K changes.
  return CameraModel::make(model.kind, c.crop_camera(model.pinhole), model.coefficients, "CropTransform.crop_camera");
}

// ---- Registration: one function per class or call.

void bind_crop_transform(py::module_& m) {
  py::class_<Crop>(
      m, "CropTransform",
      "The similarity between image px and crop px of one detection: crop = (image - (left, top)) * scale.\n"
      "A value (==, hash); pickleable (copy / deepcopy too).")
      .def(py::init(&make_crop), py::arg("left"), py::arg("top"), py::arg("scale_x"), py::arg("scale_y"),
           py::arg("width"), py::arg("height"))
      .def_static(
          "from_box", &from_box, py::arg("box"), py::arg("options") = py::none(), py::kw_only(),
          py::arg("box_format") = "xywh",
          "The crop a network sees for a detection box (CropOptions: padding about its centre, grown to the\n"
          "output's aspect, resampled to output_width x output_height; keyword arguments set its fields).\n"
          "box_format: 'xywh' (x, y, width, height), 'xyxy' (corners x1, y1, x2, y2) or 'cxcywh' (centre, size).")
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
      .def("image_to_crop", &image_to_crop, py::arg("xy"), "(K, 2) image px -> crop px")
      .def("crop_to_image", &crop_to_image, py::arg("xy"), "(K, 2) crop px -> image px")
      .def("crop_camera", &crop_camera, py::arg("camera") = py::none(), py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS,
           "The camera of the crop (a CameraModel): projecting with it gives crop px; the same lens, the crop's "
           "K.\n" HEATPOSE_PY_CAMERA_DOC);
}

void bind_epnp(py::module_& m) {
  m.def("epnp", &epnp, py::arg("points_3d"), py::arg("points_2d"), py::arg("camera") = py::none(), py::kw_only(),
        HEATPOSE_PY_CAMERA_KWARGS,
        "EPnP (+ Gauss-Newton) on N >= 4 correspondences: (R, t) object -> camera.\n" HEATPOSE_PY_CAMERA_DOC
        "Raises PoseError for degenerate geometry (coincident or collinear points).");
}

void bind_solve_pnp_ransac(py::module_& m) {
  m.def("solve_pnp_ransac", &solve_pnp_ransac, py::arg("points_3d"), py::arg("points_2d"),
        py::arg("camera") = py::none(), py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS, py::arg("options") = py::none(),
        py::arg("weights") = py::none(),
        "PnP + RANSAC (P3P or EPnP samples, local optimisation, final refinement): points_3d (N, 3), points_2d (N, 2)\n"
        "image px. options: PnpRansacOptions (threshold in image px, through the lens); keyword arguments set its\n"
        "fields (threshold_px=2.0, solver='epnp'). weights (N,): per-point weights.\n" HEATPOSE_PY_CAMERA_DOC
        "Bad input raises ValueError; no consensus gives success False with .error.");
}

void bind_estimate_pose(py::module_& m) {
  m.def(
      "estimate_pose", &estimate_pose, py::arg("heatmaps"), py::arg("box"), py::arg("camera") = py::none(),
      py::arg("keypoints_3d"), py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS, py::arg("codec") = py::none(),
      py::arg("options") = py::none(), py::arg("crop") = py::none(), py::arg("box_format") = "xywh",
      py::arg("depth") = py::none(), py::arg("depth_options") = py::none(), py::arg("threads") = 1,
      "Heatmaps of one detection (K, H, W), or of N detections (N, K, H, W) with boxes (N, 4), to the object's pose.\n"
      "box: the detection in image px (box_format 'xywh' = x, y, width, height; 'xyxy' = corners; 'cxcywh'), cropped\n"
      "with `crop` (CropOptions; None: square, padding 1, the codec's input size) as the network saw it, or the\n"
      "CropTransform itself (a list of them for a batch). keypoints_3d (K, 3) in the object "
      "frame.\n" HEATPOSE_PY_CAMERA_DOC
      "options: PipelineOptions (None: the defaults; PipelineOptions.paper(): the paper's);\n"
      "codec, when given, replaces options.codec (its grid and its decoding). depth: an optional (H, W) map\n"
      "registered to the image, with "
      "depth_options (DepthOptions: depth_scale converts to model units; 0 = no measurement). threads: for a batch.\n"
      "Returns a PipelineResult (a list of them for a batch). Bad input raises ValueError; a pose the data does not\n"
      "support gives success False.");
}

void bind_pose_from_keypoints(py::module_& m) {
  m.def("pose_from_keypoints", &pose_from_keypoints, py::arg("keypoints_xy"), py::arg("camera") = py::none(),
        py::arg("keypoints_3d"), py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS, py::arg("information") = py::none(),
        py::arg("covariances") = py::none(), py::arg("scores") = py::none(), py::arg("valid") = py::none(),
        py::arg("options") = py::none(), py::arg("depth") = py::none(), py::arg("depth_options") = py::none(),
        "The pose from K image keypoints (K, 2) in image px from any source (another decoder) and the K 3D\n"
        "keypoints: the same weighted RANSAC, refinement, covariance and validity gate as "
        "estimate_pose.\n" HEATPOSE_PY_CAMERA_DOC
        "information or covariances: (K, 2, 2) per keypoint, image px (neither: the noise is\n"
        "estimated from the residuals); scores (K,) confidences; valid (K,) False = missing. options:\n"
        "KeypointPoseOptions (pnp.threshold_px: RANSAC's threshold, image px; gate). depth: an optional (H, W) map\n"
        "for the RGB-D path, with depth_options (DepthOptions). Returns a KeypointPoseResult.");
}

void bind_gate_pose(py::module_& m) {
  m.def("gate_pose", &gate_pose, py::arg("R"), py::arg("t"), py::arg("keypoints_3d"), py::arg("inliers"),
        py::arg("camera") = py::none(), py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS, py::arg("num_used") = py::none(),
        py::arg("keypoints_xy") = py::none(), py::arg("information") = py::none(), py::arg("covariance") = py::none(),
        py::arg("options") = py::none(),
        "The pose-validity gate on any pose (R, t) and its keypoints: inliers (K,) flags, num_used (default K);\n"
        "keypoints_xy (K, 2) image px (and information (K, 2, 2)) enable the mirror and scale checks; covariance\n"
        "(6, 6) the uncertainty limits. options: PoseGateOptions; keyword arguments set its fields "
        "(image_width=640).\n" HEATPOSE_PY_CAMERA_DOC "Returns a GateReport.");
}

}  // namespace

void bind_pose(py::module_& m) {
  bind_pose_types(m);
  bind_crop_transform(m);
  bind_epnp(m);
  bind_solve_pnp_ransac(m);
  bind_estimate_pose(m);
  bind_pose_from_keypoints(m);
  bind_gate_pose(m);
}

}  // namespace heatpose_python
