// heatpose Python bindings: the options of the pose calls (RANSAC, refinement, PnP, gate,
// keypoint pose, depth, pipeline, crop) and their results, bound as the C++ structs
// themselves. Result arrays are read-only views of the C++ members (a write raises); the
// decoded keypoints of a PipelineResult are the one copy (`.keypoints`, new arrays).
#include "options.hpp"

#include "heatpose/core/crop.hpp"
#include "heatpose/pipeline/estimate_pose.hpp"
#include "heatpose/pipeline/estimate_pose_rgbd.hpp"
#include "heatpose/robust/pnp_ransac.hpp"
#include "heatpose/robust/rigid_ransac.hpp"

namespace heatpose_python {

namespace {

using Ransac = hp::RansacOptions<double>;
using Refine = hp::RefineOptions<double>;
using PnpOptions = hp::PnpRansacOptions<double>;
using RigidOptions = hp::RigidRansacOptions<double>;
using GateOptions = hp::PoseGateOptions<double>;
using KeypointOptions = hp::KeypointPoseOptions<double>;
using DepthOptions = hp::DepthOptions<double>;
using Pipeline = hp::PipelineOptions<double>;
using CropOptions = hp::CropOptions<double>;
using PnpResult = hp::PnpRansacResult<double>;
using KeypointResult = hp::KeypointPoseResult<double>;
using PipelineResult = hp::PipelineResult<double>;
using Gate = hp::GateReport<double>;

const std::array<Choice<hp::MinimalSolver>, 2> kSolvers = {
    {{hp::MinimalSolver::P3P, "p3p"}, {hp::MinimalSolver::EPnP, "epnp"}}};
const std::array<Choice<hp::Sampling>, 3> kSamplings = {
    {{hp::Sampling::Auto, "auto"}, {hp::Sampling::Uniform, "uniform"}, {hp::Sampling::Prosac, "prosac"}}};
const std::array<Choice<hp::LossType>, 4> kLosses = {{{hp::LossType::Trivial, "trivial"},
                                                      {hp::LossType::Huber, "huber"},
                                                      {hp::LossType::Cauchy, "cauchy"},
                                                      {hp::LossType::Truncated, "truncated"}}};
const std::array<Choice<hp::CropAspect>, 2> kAspects = {
    {{hp::CropAspect::Keep, "keep"}, {hp::CropAspect::Stretch, "stretch"}}};
const std::array<Choice<hp::BoxOrigin>, 2> kOrigins = {
    {{hp::BoxOrigin::PixelCentre, "pixel_centre"}, {hp::BoxOrigin::PixelCorner, "pixel_corner"}}};

void bind_ransac_options(py::module_& m) {
  OptionsClass<Ransac>(m, "RansacOptions",
                       "The RANSAC engine's options, shared by every estimator (C++ RansacOptions).")
      .field("confidence", &Ransac::confidence, "probability of having drawn one all-inlier sample, in (0, 1)")
      .field("min_iterations", &Ransac::min_iterations, "samples drawn at least")
      .field("max_iterations", &Ransac::max_iterations, "samples drawn at most")
      .field("seed", &Ransac::seed, "the sampler's seed (same seed, same answer)")
      .choice("sampling", &Ransac::sampling, kSamplings, "'auto' (PROSAC with scores), 'uniform' or 'prosac'")
      .field("local_optimization", &Ransac::local_optimization, "refit and rescore each new best model")
      .field("local_optimization_steps", &Ransac::local_optimization_steps,
             "refit-and-rescore rounds per local optimisation")
      .field("final_refinement", &Ransac::final_refinement, "refit the best model on its inliers")
      .field("final_steps", &Ransac::final_steps, "refit rounds of the final refinement")
      .field("final_threshold_scale", &Ransac::final_threshold_scale, "the final refinement's threshold factor")
      .field("min_inliers", &Ransac::min_inliers, "fewer inliers than this is no consensus (0: the minimal sample)")
      .field("prosac_uniform_after", &Ransac::prosac_uniform_after, "PROSAC falls back to uniform sampling after this")
      .finish([](const Ransac& o) { return o.validate("RansacOptions"); });
  OptionsClass<Refine>(m, "RefineOptions", "Levenberg-Marquardt pose refinement (C++ RefineOptions).")
      .field("max_iterations", &Refine::max_iterations, "LM iterations at most")
      .choice("loss", &Refine::loss, kLosses, "robust loss of the reprojection residuals")
      .field("loss_scale", &Refine::loss_scale, "c of the reprojection loss, px (after the information matrix)")
      .choice("depth_loss", &Refine::depth_loss, kLosses, "robust loss of the depth residuals (RGB-D)")
      .field("depth_loss_scale", &Refine::depth_loss_scale, "c of the depth loss, model units")
      .field("step_tolerance", &Refine::step_tolerance, "stop when the step is below this")
      .field("cost_tolerance", &Refine::cost_tolerance, "stop when the relative cost decrease is below this")
      .finish([](const Refine& o) { return o.validate("RefineOptions"); });
  OptionsClass<PnpOptions>(m, "PnpRansacOptions",
                           "Robust PnP: the engine, the final refinement, the minimal solver and the inlier threshold\n"
                           "in image px (C++ PnpRansacOptions).")
      .field("ransac", &PnpOptions::ransac, "RansacOptions")
      .field("refine", &PnpOptions::refine, "RefineOptions of the final refinement")
      .choice("solver", &PnpOptions::solver, kSolvers,
              "'p3p' (Ding et al.'s P3P, 3 points) or 'epnp' (epnp_sample_size points)")
      .field("epnp_sample_size", &PnpOptions::epnp_sample_size, "4 or 5, for solver 'epnp'")
      .field("threshold_px", &PnpOptions::threshold_px, "inlier threshold, image px (through the lens)")
      .field("local_optimization_iterations", &PnpOptions::local_optimization_iterations,
             "LM iterations per local optimisation round")
      .finish([](const PnpOptions& o) { return o.validate("PnpRansacOptions"); });
  OptionsClass<RigidOptions>(m, "RigidRansacOptions", "Robust 3D-3D alignment (C++ RigidRansacOptions).")
      .field("ransac", &RigidOptions::ransac, "RansacOptions")
      .field("threshold", &RigidOptions::threshold, "inlier threshold, model units")
      .finish([](const RigidOptions& o) { return o.validate("RigidRansacOptions"); });
}

/// PoseGateOptions and KeypointPoseOptions: keypoints -> pose.
void bind_keypoint_pose_options(py::module_& m) {
  OptionsClass<GateOptions>(m, "PoseGateOptions", "The pose-validity gate every success passes (C++ PoseGateOptions).")
      .field("min_inliers", &GateOptions::min_inliers, "reprojection inliers at least")
      .field("min_inlier_fraction", &GateOptions::min_inlier_fraction, "inliers / usable keypoints at least")
      .field("min_spread_fraction", &GateOptions::min_spread_fraction,
             "inlier spread / spread of all keypoints at least")
      .field("view_margin", &GateOptions::view_margin, "the centre may project this fraction outside the image")
      .field("image_width", &GateOptions::image_width, "image width, px (0: no view check)")
      .field("image_height", &GateOptions::image_height, "image height, px (0: no view check)")
      .field("max_rotation_std_deg", &GateOptions::max_rotation_std_deg,
             "reject a larger rotation std about any camera axis, deg (default 30; 0: no limit)")
      .field("max_relative_depth_std", &GateOptions::max_relative_depth_std,
             "reject a larger depth std / depth (default 0.25; 0: no limit)")
      .field("max_translation_std", &GateOptions::max_translation_std, "reject a larger translation std (0: no limit)")
      .field("check_mirror", &GateOptions::check_mirror, "reject when the mirror image explains the keypoints better")
      .field("check_scale", &GateOptions::check_scale, "reject when a rescaled image explains them far better")
      .field("competitor_f", &GateOptions::competitor_f, "how much better a competitor must explain them")
      .field("max_scale_error", &GateOptions::max_scale_error, "the scale check's largest accepted factor")
      .finish([](const GateOptions& o) { return o.validate("PoseGateOptions"); });
  OptionsClass<KeypointOptions>(m, "KeypointPoseOptions",
                                "Keypoints -> pose: selection, RANSAC PnP, refinement, gate (C++ KeypointPoseOptions).")
      .field("drop_duplicate_pixels", &KeypointOptions::drop_duplicate_pixels,
             "drop a keypoint rounding to the pixel of a better-scored one (the paper's preprocessing)")
      .field("use_scores", &KeypointOptions::use_scores, "scores order PROSAC and weight the refinement")
      .field("use_covariance", &KeypointOptions::use_covariance,
             "information matrices weight refinement and covariance")
      .field("min_keypoints", &KeypointOptions::min_keypoints, "fewer usable keypoints is a failure (>= 4)")
      .field("pnp", &KeypointOptions::pnp, "PnpRansacOptions (threshold in image px)")
      .field("gate", &KeypointOptions::gate, "PoseGateOptions")
      .finish([](const KeypointOptions& o) { return o.validate("KeypointPoseOptions"); });
}

void bind_depth_options(py::module_& m) {
  OptionsClass<DepthOptions>(m, "DepthOptions", "The RGB-D stage (C++ DepthOptions).")
      .field("depth_scale", &DepthOptions::depth_scale, "depth-map units -> model units")
      .field("depth_window", &DepthOptions::depth_window, "median over the (2r+1)^2 valid pixels, r in [0, 16]")
      .field("depth_sigma", &DepthOptions::depth_sigma, "std of a range measurement, model units")
      .field("rigid", &DepthOptions::rigid, "RigidRansacOptions of the 3D-3D RANSAC")
      .field("joint_refine", &DepthOptions::joint_refine, "RefineOptions of the joint 2D + depth refinement")
      .finish([](const DepthOptions& o) { return o.validate("DepthOptions"); });
}

/// PipelineOptions.paper(codec): the paper's configuration (None: for the default codec).
Pipeline paper_options(const OptionalOf<hp::HeatmapCodec<double>>& codec) {
  if (codec.is_none()) return Pipeline::paper();
  if (!py::isinstance<hp::HeatmapCodec<double>>(codec))
    raise_type_error("PipelineOptions.paper: codec must be a heatpose.HeatmapCodec");
  return Pipeline::paper(codec.cast<hp::HeatmapCodec<double>>());
}

void bind_pipeline_options(py::module_& m) {
  OptionsClass<Pipeline>(m, "PipelineOptions",
                         "Heatmaps -> pose (C++ PipelineOptions): codec (HeatmapCodec: the grid and the decoding),\n"
                         "pose (KeypointPoseOptions: pnp, gate). PipelineOptions.paper(): the HeatNet paper's setup.")
      .field("codec", &Pipeline::codec,
             "HeatmapCodec: its grid must match the training targets; its decoding reads maps")
      .field("min_keypoint_score", &Pipeline::min_keypoint_score,
             "a keypoint whose peak is not above this (nor codec.decoding.min_score) is not used")
      .field("border_variance_scale", &Pipeline::border_variance_scale, "covariance factor of border peaks (>= 1)")
      .field("threshold_heatmap_px", &Pipeline::threshold_heatmap_px,
             "> 0: RANSAC threshold in heatmap px (per detection to image px); 0: pose.pnp.threshold_px")
      .field("pose", &Pipeline::pose, "KeypointPoseOptions")
      .finish([](const Pipeline& o) { return o.validate(); })
      .def_static(
          "paper", &paper_options, py::arg("codec") = py::none(),
          "The paper's configuration for a network with this codec (None: the default codec; its grid is kept,\n"
          "its decoding becomes argmax): unweighted EPnP RANSAC as cv2.solvePnPRansac (4 px, 100 iterations,\n"
          "confidence 0.99), duplicate pixels dropped.");
}

hp::Status validate_crop_options(const CropOptions& o) {
  if (!(o.output_width > 0 && o.output_height > 0))
    return hp::Status(hp::ErrorCode::InvalidArgument, "CropOptions: output_width and output_height must be > 0");
  if (!(std::isfinite(o.padding) && o.padding > 0))
    return hp::Status(hp::ErrorCode::InvalidArgument, "CropOptions: padding must be finite and > 0");
  return hp::Status();
}

void bind_crop_options(py::module_& m) {
  OptionsClass<CropOptions>(m, "CropOptions", "How a detection box becomes the network's crop (C++ CropOptions).")
      .field("output_width", &CropOptions::output_width, "network input width, px")
      .field("output_height", &CropOptions::output_height, "network input height, px")
      .field("padding", &CropOptions::padding, "the region is the box scaled by this about its centre")
      .choice("aspect", &CropOptions::aspect, kAspects, "'keep' (grow to the output's aspect) or 'stretch'")
      .choice("origin", &CropOptions::origin, kOrigins,
              "'pixel_centre' (heatpose's convention) or 'pixel_corner' (box shifted by -0.5 on reading)")
      .finish(&validate_crop_options);
}

// ---- Results.

/// A property of a result: the read-only view of the Eigen member get(result).
template <typename T, typename Get>
auto view(Get get) {
  return [get](const py::object& self) { return matrix_view(get(self.cast<const T&>()), self); };
}

std::string error_code(const hp::Status& s) { return s ? std::string() : std::string(hp::to_string(s.error().code)); }
std::string error_message(const hp::Status& s) { return s ? std::string() : s.error().message; }

py::object status_state(const hp::Status& s) {
  return py::make_tuple(s ? -1 : static_cast<int>(s.error().code), error_message(s));
}
hp::Status status_from_state(const py::handle& state, const char* type) {
  const auto t = py::reinterpret_borrow<py::object>(state);
  if (!py::isinstance<py::tuple>(t) || py::len(t) != 2) raise_bad_state(type, "status must be (code, message)");
  const int code = t[py::int_(0)].cast<int>();
  if (code < -1 || code > static_cast<int>(hp::ErrorCode::Unsupported)) raise_bad_state(type, "unknown error code");
  if (code < 0) return hp::Status();
  return hp::Status(static_cast<hp::ErrorCode>(code), t[py::int_(1)].cast<std::string>());
}

/// Field i of a state as the Eigen matrix / array `m` (its fixed size, or any length for a
/// dynamic vector), row-major on the wire.
template <typename Derived>
void state_into(const py::tuple& f, std::size_t i, const char* type, const char* field,
                Eigen::PlainObjectBase<Derived>& m) {
  using S = typename Derived::Scalar;
  if constexpr (Derived::IsVectorAtCompileTime) {
    const bool dynamic = Derived::SizeAtCompileTime == Eigen::Dynamic;
    const auto a = state_array<S>(f, i, type, field, {dynamic ? py::ssize_t(-1) : py::ssize_t(m.size())});
    m.derived().resize(a.shape(0));
    for (Eigen::Index k = 0; k < m.size(); ++k) m(k) = a.data()[k];
  } else {
    const auto a = state_array<S>(f, i, type, field, {m.rows(), m.cols()});
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) m(r, c) = a.data()[r * m.cols() + c];
  }
}

/// A copy of `m` (read-only), for a pickled state.
template <typename Derived>
py::array state_copy(const Eigen::PlainObjectBase<Derived>& m) {
  return matrix_view(m, py::handle());  // no owner: a copy
}

using Timings = hp::PipelineTimings;

py::object timings_state(const Timings& t) {
  return py::make_tuple(kStateVersion, t.decode_us, t.ransac_us, t.depth_us, t.total_us);
}

Timings timings_from_state(const py::object& state) {
  const char* type = "PipelineTimings";
  const py::tuple f = state_fields(state, type, 4);
  return Timings{state_value<double>(f, 0, type, "decode_us"), state_value<double>(f, 1, type, "ransac_us"),
                 state_value<double>(f, 2, type, "depth_us"), state_value<double>(f, 3, type, "total_us")};
}

py::object keypoint_result_state(const KeypointResult& r) {
  const auto& t = r.timings;
  return py::make_tuple(kStateVersion, state_copy(r.pose.R), state_copy(r.pose.t), state_copy(r.covariance),
                        state_copy(r.rotation_std_deg), state_copy(r.translation_std), state_copy(r.used),
                        state_copy(r.inliers), state_copy(r.depth_inliers),
                        py::make_tuple(r.num_used, r.num_inliers, r.iterations),
                        py::make_tuple(r.inlier_rms_px, r.threshold_px, r.quality), static_cast<int>(r.rejection),
                        py::make_tuple(t.decode_us, t.ransac_us, t.depth_us, t.total_us), status_state(r.status));
}

void keypoint_result_from_state(const py::object& state, const char* type, KeypointResult& r) {
  const py::tuple f = state_fields(state, type, 13);
  state_into(f, 0, type, "R", r.pose.R);
  state_into(f, 1, type, "t", r.pose.t);
  state_into(f, 2, type, "covariance", r.covariance);
  state_into(f, 3, type, "rotation_std_deg", r.rotation_std_deg);
  state_into(f, 4, type, "translation_std", r.translation_std);
  state_into(f, 5, type, "used", r.used);
  state_into(f, 6, type, "inliers", r.inliers);
  state_into(f, 7, type, "depth_inliers", r.depth_inliers);
  std::tie(r.num_used, r.num_inliers, r.iterations) = state_value<std::tuple<int, int, int>>(f, 8, type, "counts");
  std::tie(r.inlier_rms_px, r.threshold_px, r.quality) =
      state_value<std::tuple<double, double, double>>(f, 9, type, "numbers");
  const int rejection = state_value<int>(f, 10, type, "rejection");
  if (rejection < 0 || rejection > static_cast<int>(hp::GateFailure::Uncertain))
    raise_bad_state(type, "unknown rejection");
  r.rejection = static_cast<hp::GateFailure>(rejection);
  auto& t = r.timings;
  std::tie(t.decode_us, t.ransac_us, t.depth_us, t.total_us) =
      state_value<std::tuple<double, double, double, double>>(f, 11, type, "timings");
  r.status = status_from_state(f[12], type);
}

KeypointResult keypoint_result_of_state(const py::object& state) {
  KeypointResult r;
  keypoint_result_from_state(state, "KeypointPoseResult", r);
  return r;
}

using KeypointState =
    std::tuple<double, double, double, bool, double, double, double, double, int, double, double, int, int, bool, int>;

py::object pipeline_result_state(const PipelineResult& r) {
  py::list keypoints;
  for (const auto& k : r.keypoints)
    keypoints.append(
        py::cast(KeypointState{k.xy.x(), k.xy.y(), k.score, k.valid, k.covariance(0, 0), k.covariance(0, 1),
                               k.covariance(1, 0), k.covariance(1, 1), static_cast<int>(k.reason), k.xy_hm.x(),
                               k.xy_hm.y(), k.peak_hm.x(), k.peak_hm.y(), k.on_border, k.plateau_pixels}));
  return py::make_tuple(kStateVersion, keypoint_result_state(r), keypoints);
}

PipelineResult pipeline_result_from_state(const py::object& state) {
  const char* type = "PipelineResult";
  const py::tuple f = state_fields(state, type, 2);
  PipelineResult r;
  keypoint_result_from_state(f[0], type, r);
  for (const auto item : state_value<py::list>(f, 1, type, "keypoints")) {
    hp::DecodedKeypoint<double> k;
    KeypointState s;
    try {
      s = item.cast<KeypointState>();
    } catch (const py::cast_error&) {
      raise_bad_state(type, "a keypoint has the wrong fields");
    }
    int reason = 0;
    std::tie(k.xy.x(), k.xy.y(), k.score, k.valid, k.covariance(0, 0), k.covariance(0, 1), k.covariance(1, 0),
             k.covariance(1, 1), reason, k.xy_hm.x(), k.xy_hm.y(), k.peak_hm.x(), k.peak_hm.y(), k.on_border,
             k.plateau_pixels) = s;
    if (reason < 0 || reason > static_cast<int>(hp::DecodeFailure::NotConcave)) raise_bad_state(type, "unknown reason");
    k.reason = static_cast<hp::DecodeFailure>(reason);
    r.keypoints.push_back(k);
  }
  return r;
}

py::object pnp_result_state(const PnpResult& r) {
  return py::make_tuple(kStateVersion, state_copy(r.pose.R), state_copy(r.pose.t), state_copy(r.inliers),
                        py::make_tuple(r.num_inliers, r.iterations, r.local_optimizations), r.inlier_rms_px,
                        status_state(r.status));
}

PnpResult pnp_result_from_state(const py::object& state) {
  const char* type = "PnpRansacResult";
  const py::tuple f = state_fields(state, type, 6);
  PnpResult r;
  state_into(f, 0, type, "R", r.pose.R);
  state_into(f, 1, type, "t", r.pose.t);
  state_into(f, 2, type, "inliers", r.inliers);
  std::tie(r.num_inliers, r.iterations, r.local_optimizations) =
      state_value<std::tuple<int, int, int>>(f, 3, type, "counts");
  r.inlier_rms_px = state_value<double>(f, 4, type, "inlier_rms_px");
  r.status = status_from_state(f[5], type);
  return r;
}

py::object gate_state(const Gate& g) {
  return py::make_tuple(kStateVersion, static_cast<int>(g.rejection), g.quality, g.inlier_fraction, g.spread_ratio,
                        g.mirror_ratio, g.scale_ratio, g.image_scale);
}

Gate gate_from_state(const py::object& state) {
  const char* type = "GateReport";
  const py::tuple f = state_fields(state, type, 7);
  const int rejection = state_value<int>(f, 0, type, "rejection");
  if (rejection < 0 || rejection > static_cast<int>(hp::GateFailure::Uncertain))
    raise_bad_state(type, "unknown rejection " + std::to_string(rejection));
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

template <typename T>
std::string result_repr(const char* type, const T& r) {
  std::string out = std::string(type) + "(success=" + (r ? "True" : "False");
  if (!r) return out + ", error=" + py::repr(py::str(error_message(r.status))).template cast<std::string>() + ")";
  return out +
         ", t=" + py::repr(py::str(matrix_view(r.pose.t, py::handle()).attr("tolist")())).template cast<std::string>() +
         ", num_inliers=" + std::to_string(r.num_inliers) + ")";
}

void bind_timings(py::module_& m) {
  py::class_<Timings>(m, "PipelineTimings", "Wall time of each stage of one call, microseconds.")
      .def_readonly("decode_us", &Timings::decode_us)
      .def_readonly("ransac_us", &Timings::ransac_us, "RANSAC incl. its final refinement, the covariance and the gate")
      .def_readonly("depth_us", &Timings::depth_us, "RGB-D: lifting, 3D-3D RANSAC, joint refinement")
      .def_readonly("total_us", &Timings::total_us)
      .def(py::pickle(&timings_state, &timings_from_state));
}

void bind_pnp_result(py::module_& m) {
  py::class_<PnpResult>(m, "PnpRansacResult",
                        "solve_pnp_ransac's result (C++ PnpRansacResult); success False: no model had enough inliers.")
      .def_property_readonly("success", [](const PnpResult& r) { return static_cast<bool>(r); })
      .def_property_readonly("R", view<PnpResult>([](const PnpResult& r) -> const auto& { return r.pose.R; }),
                             "rotation object -> camera (3x3, a read-only view)")
      .def_property_readonly("t", view<PnpResult>([](const PnpResult& r) -> const auto& { return r.pose.t; }))
      .def_property_readonly("inliers", view<PnpResult>([](const PnpResult& r) -> const auto& { return r.inliers; }))
      .def_readonly("num_inliers", &PnpResult::num_inliers)
      .def_readonly("iterations", &PnpResult::iterations, "minimal samples drawn")
      .def_readonly("local_optimizations", &PnpResult::local_optimizations)
      .def_readonly("inlier_rms_px", &PnpResult::inlier_rms_px)
      .def_property_readonly(
          "error", [](const PnpResult& r) { return error_message(r.status); }, "'' on success")
      .def_property_readonly(
          "error_code", [](const PnpResult& r) { return error_code(r.status); }, "'' on success")
      .def("__bool__", [](const PnpResult& r) { return static_cast<bool>(r); })
      .def("__repr__", [](const PnpResult& r) { return result_repr("PnpRansacResult", r); })
      .def(py::pickle(&pnp_result_state, &pnp_result_from_state));
}

void bind_keypoint_result(py::module_& m) {
  py::class_<KeypointResult>(
      m, "KeypointPoseResult",
      "The pose of one detection and how well the data support it (C++ KeypointPoseResult):\n"
      ".success, .R, .t (object -> camera), the covariance, and why not. Arrays are read-only views.")
      .def_property_readonly("success", [](const KeypointResult& r) { return static_cast<bool>(r); })
      .def_property_readonly("R", view<KeypointResult>([](const KeypointResult& r) -> const auto& { return r.pose.R; }),
                             "rotation object -> camera, 3x3 (identity on failure)")
      .def_property_readonly("t", view<KeypointResult>([](const KeypointResult& r) -> const auto& { return r.pose.t; }))
      .def_property_readonly("covariance",
                             view<KeypointResult>([](const KeypointResult& r) -> const auto& { return r.covariance; }),
                             "6x6 of (w, dt): w the rotation tangent in the camera frame (rad), dt the translation")
      .def_property_readonly("rotation_std_deg", view<KeypointResult>([](const KeypointResult& r) -> const auto& {
                               return r.rotation_std_deg;
                             }))
      .def_property_readonly("translation_std", view<KeypointResult>([](const KeypointResult& r) -> const auto& {
                               return r.translation_std;
                             }))
      .def_property_readonly("used",
                             view<KeypointResult>([](const KeypointResult& r) -> const auto& { return r.used; }),
                             "per keypoint: passed to PnP")
      .def_property_readonly("inliers",
                             view<KeypointResult>([](const KeypointResult& r) -> const auto& { return r.inliers; }))
      .def_property_readonly(
          "depth_inliers", view<KeypointResult>([](const KeypointResult& r) -> const auto& { return r.depth_inliers; }),
          "RGB-D: per keypoint, a 3D inlier (empty for RGB)")
      .def_readonly("num_used", &KeypointResult::num_used)
      .def_readonly("num_inliers", &KeypointResult::num_inliers)
      .def_readonly("iterations", &KeypointResult::iterations, "RANSAC samples drawn")
      .def_readonly("inlier_rms_px", &KeypointResult::inlier_rms_px)
      .def_readonly("threshold_px", &KeypointResult::threshold_px, "the RANSAC inlier threshold used, image px")
      .def_readonly("quality", &KeypointResult::quality, "inlier fraction x min(1, spread ratio), in [0, 1]")
      .def_property_readonly(
          "rejection", [](const KeypointResult& r) { return std::string(hp::to_string(r.rejection)); },
          "why the validity gate rejected the pose ('accepted' if not)")
      .def_readonly("timings", &KeypointResult::timings)
      .def_property_readonly(
          "error", [](const KeypointResult& r) { return error_message(r.status); }, "'' on success")
      .def_property_readonly(
          "error_code", [](const KeypointResult& r) { return error_code(r.status); }, "'' on success")
      .def("__bool__", [](const KeypointResult& r) { return static_cast<bool>(r); })
      .def("__repr__", [](const KeypointResult& r) { return result_repr("KeypointPoseResult", r); })
      .def(py::pickle(&keypoint_result_state, &keypoint_result_of_state));
}

void bind_pipeline_result(py::module_& m) {
  py::class_<PipelineResult, KeypointResult>(
      m, "PipelineResult",
      "estimate_pose's result (C++ PipelineResult): a KeypointPoseResult and the\n"
      "K decoded keypoints in image px.")
      .def_property_readonly(
          "keypoints", [](const PipelineResult& r) { return decoded_keypoints(r.keypoints); },
          "DecodedKeypoints in image px (new arrays on each access: keep it in a variable)")
      .def("__repr__", [](const PipelineResult& r) { return result_repr("PipelineResult", r); })
      .def(py::pickle(&pipeline_result_state, &pipeline_result_from_state));
}

void bind_gate_report(py::module_& m) {
  py::class_<Gate>(m, "GateReport", "gate_pose's verdict: .accepted, .rejection and the numbers (C++ GateReport).")
      .def_property_readonly("accepted", [](const Gate& g) { return static_cast<bool>(g); })
      .def_property_readonly("rejection", [](const Gate& g) { return std::string(hp::to_string(g.rejection)); })
      .def_readonly("quality", &Gate::quality)
      .def_readonly("inlier_fraction", &Gate::inlier_fraction)
      .def_readonly("spread_ratio", &Gate::spread_ratio)
      .def_readonly("mirror_ratio", &Gate::mirror_ratio)
      .def_readonly("scale_ratio", &Gate::scale_ratio)
      .def_readonly("image_scale", &Gate::image_scale)
      .def("__bool__", [](const Gate& g) { return static_cast<bool>(g); })
      .def(py::pickle(&gate_state, &gate_from_state));
}

}  // namespace

void bind_pose_types(py::module_& m) {
  bind_ransac_options(m);
  bind_keypoint_pose_options(m);
  bind_depth_options(m);
  bind_pipeline_options(m);
  bind_crop_options(m);
  bind_timings(m);
  bind_pnp_result(m);
  bind_keypoint_result(m);
  bind_pipeline_result(m);
  bind_gate_report(m);
}

}  // namespace heatpose_python
