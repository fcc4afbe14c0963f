// heatpose Python bindings: PnP, PnP + RANSAC and the heatmap -> pose pipeline.
#include "common.hpp"

#include <array>

#include "heatpose/core/crop.hpp"
#include "heatpose/pipeline/estimate_pose.hpp"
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
  std::string rejection, error;
  py::dict timings_us;
};

PoseResult to_python(const hp::PipelineResult<double>& r) {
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
  out.rejection = hp::to_string(r.rejection);
  out.error = r ? std::string() : r.error().message;
  out.timings_us["decode"] = r.timings.decode_us;
  out.timings_us["ransac"] = r.timings.ransac_us;
  out.timings_us["depth"] = r.timings.depth_us;
  out.timings_us["total"] = r.timings.total_us;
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

/// A detection box (x, y, w, h), image px.
std::array<double, 4> as_box(const py::handle& box, const char* who) {
  const auto b = as_contiguous<double>(box, "box");
  if (b.size() != 4) raise_value_error(std::string(who) + ": box must be (x, y, w, h) in image px");
  return {b.data()[0], b.data()[1], b.data()[2], b.data()[3]};
}

/// The crop a network sees for the box (x, y, w, h) at `box`: CropTransform::from_box.
Crop crop_from_box(const double* box, int width, int height, double padding, bool box_corner_origin,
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
Crop crop_of(const py::handle& box, const hp::HeatmapCodec<double>& codec, double padding, bool box_corner_origin) {
  if (py::isinstance<Crop>(box)) return box.cast<Crop>();
  return crop_from_box(as_box(box, "estimate_pose").data(), codec.input_width, codec.input_height, padding,
                       box_corner_origin, true);
}

}  // namespace

void bind_pose(py::module_& m) {
  py::class_<Crop>(m, "CropTransform",
                   "The similarity between image px and crop px of one detection: crop = (image - (left, top)) * scale.")
      .def(py::init<double, double, double, double, int, int>(), py::arg("left"), py::arg("top"), py::arg("scale_x"),
           py::arg("scale_y"), py::arg("width"), py::arg("height"))
      .def_static(
          "from_box",
          [](const py::handle& box, int width, int height, double padding, bool box_corner_origin, bool keep_aspect) {
            return crop_from_box(as_box(box, "CropTransform.from_box").data(), width, height, padding,
                                 box_corner_origin, keep_aspect);
          },
          py::arg("box"), py::arg("width") = 256, py::arg("height") = 256, py::arg("padding") = 1.0,
          py::arg("box_corner_origin") = false, py::arg("keep_aspect") = true,
          "The crop a network sees for a detection box (x, y, w, h): scaled by padding about its centre, grown to\n"
          "the output's aspect ratio (keep_aspect), resampled to width x height.")
      .def_property_readonly("left", &Crop::left)
      .def_property_readonly("top", &Crop::top)
      .def_property_readonly("scale_x", &Crop::scale_x)
      .def_property_readonly("scale_y", &Crop::scale_y)
      .def_property_readonly("width", &Crop::width)
      .def_property_readonly("height", &Crop::height)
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
          py::arg("xy"), "(K, 2) crop px -> image px");

  m.def(
      "epnp",
      [](const py::handle& points_3d, const py::handle& points_2d, const py::handle& camera) {
        const PointPair p = as_correspondences(points_3d, points_2d, "epnp");
        const hp::PinholeCamera<double> cam = as_camera(camera);
        const hp::Pose<double> result = unwrap(without_gil([&] { return hp::epnp(p.points.map, p.pixels.map, cam); }));
        return py::make_tuple(to_numpy(result.R), to_numpy(result.t));
      },
      py::arg("points_3d"), py::arg("points_2d"), py::arg("camera"),
      "EPnP (+ Gauss-Newton) on N >= 4 correspondences: (R, t) object -> camera. camera: (fx, fy, cx, cy) or 3x3 K.\n"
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
      .def("__bool__", [](const PnpResult& r) { return r.success; });

  m.def(
      "solve_pnp_ransac",
      [](const py::handle& points_3d, const py::handle& points_2d, const py::handle& camera, double threshold_px,
         const std::string& solver, int max_iterations, int min_iterations, double confidence, std::uint64_t seed,
         bool local_optimization, const py::object& weights) {
        const PointPair p = as_correspondences(points_3d, points_2d, "solve_pnp_ransac");
        const hp::PinholeCamera<double> cam = as_camera(camera);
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
          r = hp::solve_pnp_ransac(p.points.map, p.pixels.map, cam, o, terms);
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
      py::arg("points_3d"), py::arg("points_2d"), py::arg("camera"), py::kw_only(), py::arg("threshold_px") = 3.0,
      py::arg("solver") = "p3p", py::arg("max_iterations") = 10000, py::arg("min_iterations") = 10,
      py::arg("confidence") = 0.9999, py::arg("seed") = 0x2545F4914F6CDD1Dull, py::arg("local_optimization") = true,
      py::arg("weights") = py::none(),
      "PnP + RANSAC (P3P or EPnP samples, local optimisation, final refinement): points_3d (N, 3), points_2d (N, 2)\n"
      "image px. Bad input raises ValueError; no consensus gives success False with .error.");

  py::class_<PoseResult>(m, "PoseEstimate", "estimate_pose's result: .success, .R, .t (object -> camera), and why.")
      .def_readonly("success", &PoseResult::success)
      .def_readonly("R", &PoseResult::R)
      .def_readonly("t", &PoseResult::t)
      .def_readonly("quality", &PoseResult::quality)
      .def_readonly("threshold_px", &PoseResult::threshold_px)
      .def_readonly("inlier_rms_px", &PoseResult::inlier_rms_px)
      .def_readonly("num_used", &PoseResult::num_used)
      .def_readonly("num_inliers", &PoseResult::num_inliers)
      .def_readonly("iterations", &PoseResult::iterations)
      .def_readonly("used", &PoseResult::used)
      .def_readonly("inliers", &PoseResult::inliers)
      .def_readonly("depth_inliers", &PoseResult::depth_inliers)
      .def_readonly("keypoints_xy", &PoseResult::keypoints_xy, "(K, 2) decoded keypoints, image px")
      .def_readonly("keypoint_scores", &PoseResult::keypoint_scores)
      .def_readonly("keypoint_valid", &PoseResult::keypoint_valid)
      .def_readonly("rejection", &PoseResult::rejection, "why the validity gate rejected the pose ('accepted' if not)")
      .def_readonly("error", &PoseResult::error)
      .def_readonly("timings_us", &PoseResult::timings_us)
      .def("__bool__", [](const PoseResult& r) { return r.success; });

  m.def(
      "estimate_pose",
      [](const py::handle& heatmaps, const py::handle& box, const py::handle& camera, const py::handle& keypoints_3d,
         const hp::HeatmapCodec<double>& codec, const py::object& depth, double depth_scale, const std::string& preset,
         const std::string& refinement, double padding, bool box_corner_origin, int image_width, int image_height,
         int threads) {
        const MapArray maps = as_maps(heatmaps, "estimate_pose: heatmaps", 3, 4);
        const hp::PinholeCamera<double> cam = as_camera(camera);
        const auto model = as_rows<double, 3>(keypoints_3d, "keypoints_3d");
        hp::PipelineOptions<double> o;
        if (preset == "paper") o = hp::PipelineOptions<double>::paper();
        else if (preset != "default") raise_value_error("estimate_pose: preset must be 'default' or 'paper'");
        o.heatmap.codec = codec;
        if (refinement == "argmax") o.heatmap.decoding.refinement = hp::Refinement::Argmax;
        else if (refinement == "dark") o.heatmap.decoding.refinement = hp::Refinement::Dark;
        else if (refinement != "preset") raise_value_error("estimate_pose: refinement must be 'preset', 'dark' or 'argmax'");
        o.depth_scale = depth_scale;
        o.gate.image_width = image_width;
        o.gate.image_height = image_height;
        const bool batch = maps.shape.size() == 4;
        if (!batch) {
          const hp::CropTransform<double> crop = crop_of(box, codec, padding, box_corner_origin);
          hp::PipelineResult<double> r;
          if (depth.is_none()) {
            py::gil_scoped_release release;
            r = with_view<3>(maps, [&](const auto& view) { return hp::estimate_pose(view, crop, cam, model.map, o); });
          } else {
            const auto d = as_contiguous<float>(depth, "depth");
            if (d.ndim() != 2) raise_value_error("estimate_pose: depth must be an (H, W) array");
            const hp::TensorView<const float, 2> depth_view(d.data(), {d.shape(0), d.shape(1)});
            py::gil_scoped_release release;
            r = with_view<3>(maps, [&](const auto& view) {
              return hp::estimate_pose(view, crop, cam, model.map, depth_view, o);
            });
          }
          if (!r && r.error().code == hp::ErrorCode::InvalidArgument) raise_error(r.error());
          return py::cast(to_python(r));
        }
        if (!depth.is_none()) raise_value_error("estimate_pose: depth is supported for one detection ((K, H, W) maps)");
        std::vector<hp::CropTransform<double>> crops;
        if (py::isinstance<py::list>(box) || py::isinstance<py::tuple>(box)) {
          for (const py::handle item : box) crops.push_back(crop_of(item, codec, padding, box_corner_origin));
        } else {
          const auto boxes = as_contiguous<double>(box, "boxes");
          if (boxes.ndim() != 2 || boxes.shape(1) != 4)
            raise_value_error("estimate_pose: batched maps (N, K, H, W) need boxes of shape (N, 4) or N crops");
          for (py::ssize_t i = 0; i < boxes.shape(0); ++i)
            crops.push_back(crop_from_box(boxes.data() + 4 * i, codec.input_width, codec.input_height, padding,
                                          box_corner_origin, true));
        }
        if (static_cast<hp::TensorIndex>(crops.size()) != maps.shape[0])
          raise_value_error("estimate_pose: " + std::to_string(crops.size()) + " boxes for " +
                            std::to_string(maps.shape[0]) + " detections");
        std::vector<hp::PipelineResult<double>> results;
        {
          py::gil_scoped_release release;
          results = with_view<4>(maps, [&](const auto& view) {
            return hp::estimate_pose(view, crops, cam, model.map, o, hp::ParallelOptions{threads});
          });
        }
        py::list out;
        for (const auto& r : results) {
          if (!r && r.error().code == hp::ErrorCode::InvalidArgument) raise_error(r.error());
          out.append(to_python(r));
        }
        return py::object(out);
      },
      py::arg("heatmaps"), py::arg("box"), py::arg("camera"), py::arg("keypoints_3d"), py::kw_only(),
      py::arg("codec") = hp::HeatmapCodec<double>(), py::arg("depth") = py::none(), py::arg("depth_scale") = 1.0,
      py::arg("preset") = "default", py::arg("refinement") = "preset", py::arg("padding") = 1.0,
      py::arg("box_corner_origin") = false, py::arg("image_width") = 0, py::arg("image_height") = 0,
      py::arg("threads") = 1,
      "Heatmaps of one detection (K, H, W), or of N detections (N, K, H, W) with boxes (N, 4), to the object's pose.\n"
      "box: the detection (x, y, w, h) in image px, cropped (padding x, square) to the codec's input size, as the\n"
      "network saw it, or the CropTransform itself (a list of them for a batch). keypoints_3d (K, 3) in the object frame. depth: an optional (H, W) map registered to the\n"
      "image (depth_scale converts to model units; 0 = no measurement). preset 'paper' is the HeatNet paper's\n"
      "configuration. Bad input raises ValueError; a pose the data does not support gives success False.");
}

}  // namespace heatpose_python
