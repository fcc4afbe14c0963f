// heatpose Python bindings: ADD, ADD-S, the BOP errors (VSD with the model's depth rendered
// as heatpose-bop renders it), ObjectModel, BOP results files, the BOP tables and recalls
// that heatpose.bop (python/heatpose/bop.py, the Python heatpose-bop) scores with.
#include "common.hpp"
#include "options.hpp"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "heatpose/metrics/add.hpp"
#include "heatpose/metrics/adds.hpp"
#include "heatpose/metrics/bop.hpp"
#include "heatpose/metrics/bop_evaluation.hpp"
#include "heatpose/metrics/bop_results.hpp"
#include "heatpose/metrics/errors.hpp"
#include "heatpose/metrics/object_model.hpp"
#include "heatpose/metrics/recall.hpp"
#include "heatpose/metrics/vsd.hpp"
#include "heatpose/synth/render.hpp"

namespace heatpose_python {

namespace {

using Model = hp::ObjectModel<double>;

std::vector<hp::Pose<double>> as_symmetries(const py::object& symmetries) {
  std::vector<hp::Pose<double>> out;
  if (symmetries.is_none()) return out;
  const auto a = as_contiguous<double>(symmetries, "symmetries");
  if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4)
    raise_value_error("symmetries: expected (S, 4, 4) rigid transformations in the object frame");
  for (py::ssize_t s = 0; s < a.shape(0); ++s) {
    const double* m = a.data() + 16 * s;
    hp::Pose<double> p;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) p.R(i, j) = m[4 * i + j];
      p.t(i) = m[4 * i + 3];
    }
    out.push_back(p);
  }
  return out;
}

// The error functions take (points, R_est, t_est, R_gt, t_gt): one lambda shape for each.
template <typename F>
auto pose_metric(F f) {
  return [f](const py::handle& points, const py::handle& R_est, const py::handle& t_est, const py::handle& R_gt,
             const py::handle& t_gt) {
    const auto rows = as_rows<double, 3>(points, "points");
    const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
    return unwrap(without_gil([&] { return f(rows.map, est, gt); }));
  };
}

std::vector<hp::BopTarget> as_targets(const py::handle& targets) {
  const auto t = as_contiguous<std::int64_t>(targets, "targets");
  if (t.ndim() != 2 || t.shape(1) != 4)
    raise_value_error("targets: expected (T, 4) rows of scene_id, im_id, obj_id, inst_count");
  std::vector<hp::BopTarget> out(static_cast<std::size_t>(t.shape(0)));
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::int64_t* row = t.data() + 4 * i;
    out[i] = hp::BopTarget{static_cast<int>(row[0]), static_cast<int>(row[1]), static_cast<int>(row[2]),
                           static_cast<int>(row[3])};
  }
  return out;
}

/// {(scene_id, im_id): [(obj_id, visib_fract), ...]} in gt_id order.
hp::BopGroundTruths as_ground_truths(const py::dict& gts) {
  hp::BopGroundTruths out;
  for (const auto& [key, instances] : gts) {
    const auto image = key.cast<std::pair<int, int>>();
    auto& list = out[image];
    for (const py::handle instance : instances) {
      const auto pair = instance.cast<std::pair<int, double>>();
      list.push_back(hp::BopGroundTruth{pair.first, pair.second});
    }
  }
  return out;
}

/// Records: (scene_id, im_id, obj_id, est_id, score, {gt_id: error or [errors]}).
std::vector<hp::BopErrorRecord> as_records(const py::iterable& records) {
  std::vector<hp::BopErrorRecord> out;
  for (const py::handle item : records) {
    const auto r = item.cast<py::tuple>();
    if (r.size() != 6)
      raise_value_error("records: each is (scene_id, im_id, obj_id, est_id, score, {gt_id: error(s)})");
    hp::BopErrorRecord rec;
    rec.scene_id = r[0].cast<int>();
    rec.im_id = r[1].cast<int>();
    rec.obj_id = r[2].cast<int>();
    rec.est_id = r[3].cast<int>();
    rec.score = r[4].cast<double>();
    std::map<int, std::vector<double>> sorted;
    for (const auto& [gt, value] : r[5].cast<py::dict>()) {
      std::vector<double> values;
      if (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value))
        values.push_back(value.cast<double>());
      else
        values = value.cast<std::vector<double>>();
      sorted[gt.cast<int>()] = std::move(values);
    }
    for (auto& [gt, values] : sorted) rec.errors.emplace_back(gt, std::move(values));
    out.push_back(std::move(rec));
  }
  return out;
}

// ObjectModel's (estimate, truth) errors: one lambda shape for each.
template <typename Method>
auto model_metric(Method method) {
  return [method](const Model& model, const py::handle& R_est, const py::handle& t_est, const py::handle& R_gt,
                  const py::handle& t_gt) {
    const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
    return unwrap(without_gil([&] { return (model.*method)(est, gt); }));
  };
}

Model make_model(const py::handle& points, bool symmetric, double diameter, const py::object& symmetries,
                 int leaf_size) {
  const auto rows = as_rows<double, 3>(points, "points");
  hp::ObjectModelOptions<double> o;
  o.symmetric = symmetric;
  o.diameter = diameter;
  o.leaf_size = leaf_size;
  o.symmetries = as_symmetries(symmetries);
  return unwrap(without_gil([&] { return Model::create(rows.map, o); }));
}

/// (S, 4, 4) rigid transformations.
py::array_t<double> symmetries_out(const std::vector<hp::Pose<double>>& poses) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t(4), py::ssize_t(4)});
  double* o = out.mutable_data();
  for (std::size_t k = 0; k < poses.size(); ++k, o += 16) {
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        o[4 * i + j] = i < 3 ? (j < 3 ? poses[k].R(i, j) : poses[k].t(i)) : (j == 3 ? 1.0 : 0.0);
  }
  return out;
}

/// The points: a read-only view of the model's storage (the tree indexes them).
py::array_t<double> model_points(const py::object& self) {
  return read_only_rows(self.cast<const Model&>().points(), self);
}
py::array_t<double> model_symmetries(const Model& model) {
  return py::reinterpret_steal<py::array_t<double>>(read_only(symmetries_out(model.symmetries())).release());
}

// The state: the points, the flags and the diameter as computed (so that loading does not
// recompute it: the same answers bit for bit); the indexes are rebuilt on load.
py::object model_state(const Model& model) {
  return py::make_tuple(kStateVersion, to_rows<double, 3>(Matrix3X<double>(model.points())), model.symmetric(),
                        model.diameter(), symmetries_out(model.symmetries()));
}

Model model_from_state(const py::object& state) {
  const char* type = "ObjectModel";
  const py::tuple f = state_fields(state, type, 4);
  const py::array_t<double> points = state_array<double>(f, 0, type, "points", {-1, 3});
  const bool symmetric = state_value<bool>(f, 1, type, "symmetric");
  const double diameter = state_value<double>(f, 2, type, "diameter");
  const py::array_t<double> symmetries = state_array<double>(f, 3, type, "symmetries", {-1, 4, 4});
  if (!(diameter > 0)) raise_bad_state(type, "the diameter must be > 0");
  try {
    // the kd-tree's leaf size is not part of the state: the indexes answer exactly at any leaf size
    return make_model(points, symmetric, diameter, symmetries, hp::ObjectModelOptions<double>{}.leaf_size);
  } catch (const py::error_already_set& e) {
    if (!e.matches(PyExc_ValueError)) throw;
    raise_bad_state(type, py::str(e.value()).cast<std::string>());
  }
}

// ---- VSD and what heatpose-bop scores around it.

/// An (H, W) depth image as float64 (a C-contiguous copy unless it already is; float32,
/// uint16 and every other real dtype convert exactly).
py::array_t<double, py::array::c_style> depth_image(const py::handle& obj, const char* name) {
  auto a = as_contiguous<double>(obj, name);
  if (a.ndim() != 2)
    raise_value_error(std::string("vsd_error: ") + name + ": expected an (H, W) depth image, got " +
                      std::to_string(a.ndim()) + " dimensions");
  return a;
}

hp::TensorView<const double, 2> depth_view(const py::array_t<double, py::array::c_style>& a) {
  return hp::TensorView<const double, 2>(
      a.data(), {static_cast<hp::TensorIndex>(a.shape(0)), static_cast<hp::TensorIndex>(a.shape(1))});
}

void bind_metric_options(py::module_& m) {
  using Vsd = hp::VsdOptions;
  OptionsClass<Vsd>(m, "VsdOptions", "BOP19's VSD (C++ VsdOptions).")
      .field("delta", &Vsd::delta, "visibility tolerance, mm (BOP: 15, ITODD 5)")
      .property(
          "taus", [](const Vsd& o) { return py::tuple(py::cast(o.taus)); },
          [](Vsd& o, const std::vector<double>& taus) { o.taus = taus; },
          "misalignment tolerances (a tuple; assign a new sequence to change them), one error per tau")
      .field("normalized_by_diameter", &Vsd::normalized_by_diameter, "taus are fractions of the diameter")
      .finish([](const Vsd& o) -> hp::Status {
        if (!(std::isfinite(o.delta) && o.delta >= 0))  // vsd_error's rules, checked at construction too
          return hp::Status(hp::ErrorCode::InvalidArgument, "VsdOptions: delta must be finite and >= 0");
        for (std::size_t i = 0; i < o.taus.size(); ++i)
          if (!(std::isfinite(o.taus[i]) && o.taus[i] > 0))
            return hp::Status(hp::ErrorCode::InvalidArgument,
                              "VsdOptions: taus[" + std::to_string(i) + "] must be finite and > 0");
        return o.taus.empty() ? hp::Status(hp::ErrorCode::InvalidArgument, "VsdOptions: taus must not be empty")
                              : hp::Status();
      });
  using Cm = hp::CmDegreeOptions<double>;
  OptionsClass<Cm>(m, "CmDegreeOptions", "n cm n degree (C++ CmDegreeOptions).")
      .field("max_translation", &Cm::max_translation, "model units (50 = 5 cm in mm; 0.05 for metres)")
      .field("max_rotation_deg", &Cm::max_rotation_deg, "degrees")
      .finish([](const Cm& o) {
        return std::isfinite(o.max_translation) && std::isfinite(o.max_rotation_deg)
                   ? hp::Status()
                   : hp::Status(hp::ErrorCode::InvalidArgument, "CmDegreeOptions: the limits must be finite");
      });
}

std::vector<double> vsd(const py::handle& depth_test, const py::handle& depth_est, const py::handle& depth_gt,
                        const CameraArg& camera, double diameter, const OptionalArray& camera_matrix,
                        const OptionalArray& dist_coeffs, const OptionalArray& fisheye,
                        const OptionalOf<hp::VsdOptions>& options_arg, const py::kwargs& fields) {
  const auto test = depth_image(depth_test, "depth_test"), est = depth_image(depth_est, "depth_est");
  const auto gt = depth_image(depth_gt, "depth_gt");
  const auto options = options_of<hp::VsdOptions>(options_arg, fields, "vsd_error");
  const AnyCamera cam = camera_of("vsd_error", camera, camera_matrix, dist_coeffs, fisheye);
  auto errors = without_gil([&] {
    return with_camera(cam, [&](const auto& c) {
      return hp::vsd_error(depth_view(test), depth_view(est), depth_view(gt), c, diameter, options);
    });
  });
  if (errors) return std::move(*errors);
  raise_value_error(errors.error().message);
}

/// The depth (camera-frame z, 0 = background) of `mesh` at the pose, as heatpose-bop renders
/// models for VSD (heatpose's z-buffer rasterizer): an (height, width) float32 array.
py::array_t<float> render_depth(const PyMesh& mesh, const py::handle& R, const py::handle& t, const py::object& camera,
                                int width, int height, const py::object& camera_matrix, const py::object& dist_coeffs,
                                const py::object& fisheye) {
  if (width < 1 || width > 16384 || height < 1 || height > 16384)
    raise_value_error("render_depth: width and height must be in [1, 16384], got " + std::to_string(width) + " x " +
                      std::to_string(height));
  const hp::Pose<double> pose = as_pose(R, t, "pose");
  const AnyCamera cam = camera_of("render_depth", camera, camera_matrix, dist_coeffs, fisheye);
  hp::synth::RasterOptions<double> raster;
  raster.width = width, raster.height = height;
  auto view = unwrap(without_gil([&] {
    return with_camera(cam, [&](const auto& c) { return hp::synth::render_mesh(mesh.mesh, pose, c, raster); });
  }));
  auto* owned = new std::vector<float>(std::move(view.depth));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<float>*>(p); });
  return py::array_t<float>({static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width)}, owned->data(),
                            free_when_done);
}

Eigen::Vector3d vector3(const py::handle& v, const char* name) {
  const auto a = as_contiguous<double>(v, name);
  if (a.size() != 3) raise_value_error(std::string(name) + ": expected 3 numbers, got " + std::to_string(a.size()));
  return Eigen::Vector3d(a.data()[0], a.data()[1], a.data()[2]);
}

bool overlapping_spheres(double radius, const py::handle& t_est, const py::handle& t_gt) {
  return hp::overlapping_sphere_projections(radius, vector3(t_est, "t_est"), vector3(t_gt, "t_gt"));
}

py::array_t<std::int64_t> bop_assign(const py::handle& targets, const py::dict& ground_truths,
                                     const py::iterable& records, double threshold, int value, int values_per_error,
                                     double visib_gt_min) {
  const auto t = as_targets(targets);
  const auto g = as_ground_truths(ground_truths);
  const auto r = as_records(records);
  std::vector<int> matched =
      unwrap(without_gil([&] { return hp::bop_assign(t, g, r, threshold, value, values_per_error, visib_gt_min); }));
  return to_array(std::vector<std::int64_t>(matched.begin(), matched.end()));
}

double projection_error(const py::handle& points, const py::handle& R_est, const py::handle& t_est,
                        const py::handle& R_gt, const py::handle& t_gt, const py::object& camera,
                        const py::object& camera_matrix, const py::object& dist_coeffs, const py::object& fisheye) {
  const auto rows = as_rows<double, 3>(points, "points");
  const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
  const AnyCamera cam = camera_of("projection_error_2d", camera, camera_matrix, dist_coeffs, fisheye);
  return unwrap(without_gil(
      [&] { return with_camera(cam, [&](const auto& c) { return hp::projection_error_2d(rows.map, est, gt, c); }); }));
}

bool cm_degree(const ArrayLike& R_est, const ArrayLike& t_est, const ArrayLike& R_gt, const ArrayLike& t_gt,
               const OptionalOf<hp::CmDegreeOptions<double>>& options, const py::kwargs& fields) {
  const auto o = options_of<hp::CmDegreeOptions<double>>(options, fields, "cm_degree_correct");
  if (!(std::isfinite(o.max_translation) && std::isfinite(o.max_rotation_deg)))
    raise_value_error("cm_degree_correct: max_translation and max_rotation_deg must be finite");
  return hp::cm_degree_correct(as_pose(R_est, t_est, "estimate"), as_pose(R_gt, t_gt, "truth"), o);
}

/// The recall at each threshold (fraction of errors strictly below it).
std::vector<double> recall_at(const std::vector<double>& errors, const std::vector<double>& thresholds) {
  std::vector<double> out;
  for (const auto& p : unwrap(hp::recall_curve(errors, thresholds))) out.push_back(p.recall);
  return out;
}

/// The pose errors (ADD, ADD-S, MSSD, MSPD, rotation error) on raw points.
void bind_pose_errors(py::module_& m) {
  const char* pose_args = "points (N, 3) in the object frame; R_est, t_est and R_gt, t_gt object -> camera.";
  m.def("add_error", pose_metric([](const auto& p, const auto& e, const auto& g) { return hp::add_error(p, e, g); }),
        py::arg("points"), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
        (std::string("ADD: mean distance between the model points under both poses. ") + pose_args).c_str());
  m.def("adds_error", pose_metric([](const auto& p, const auto& e, const auto& g) { return hp::adds_error(p, e, g); }),
        py::arg("points"), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
        (std::string("ADD-S: mean distance from each true point to the closest estimated point (exact: a uniform grid, "
                     "a kd-tree for far queries). ") +
         pose_args)
            .c_str());
  m.def(
      "mssd_error",
      [](const py::handle& points, const py::handle& R_est, const py::handle& t_est, const py::handle& R_gt,
         const py::handle& t_gt, const py::object& symmetries) {
        const auto rows = as_rows<double, 3>(points, "points");
        const auto syms = as_symmetries(symmetries);
        const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
        return unwrap(without_gil([&] { return hp::mssd_error(rows.map, est, gt, syms); }));
      },
      py::arg("points"), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
      py::arg("symmetries") = py::none(),
      "BOP's MSSD: min over symmetries (S, 4, 4) of the max point distance (None: the identity only).");
  m.def(
      "mspd_error",
      [](const py::handle& points, const py::handle& R_est, const py::handle& t_est, const py::handle& R_gt,
         const py::handle& t_gt, const py::object& camera, const py::object& symmetries,
         const py::object& camera_matrix, const py::object& dist_coeffs, const py::object& fisheye) {
        const auto rows = as_rows<double, 3>(points, "points");
        const auto syms = as_symmetries(symmetries);
        const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
        const AnyCamera cam = camera_of("mspd_error", camera, camera_matrix, dist_coeffs, fisheye);
        return unwrap(without_gil([&] {
          return with_camera(cam, [&](const auto& c) { return hp::mspd_error(rows.map, est, gt, c, syms); });
        }));
      },
      py::arg("points"), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
      py::arg("camera") = py::none(), py::arg("symmetries") = py::none(), py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS,
      "BOP's MSPD in px: min over symmetries of the max projected distance. camera: (fx, fy, cx, cy), a 3x3 K,\n"
      "a CameraModel, or camera_matrix= with dist_coeffs= / fisheye= (projections through the lens).");
  m.def(
      "rotation_error_deg",
      [](const py::handle& R_est, const py::handle& R_gt) {
        return hp::rotation_error_deg(as_rotation(R_est, "R_est"), as_rotation(R_gt, "R_gt"));
      },
      py::arg("R_est"), py::arg("R_gt"), "The angle of R_est R_gt^T, degrees.");
}

/// ObjectModel: a model's points with their indexes, for scoring many poses.
void bind_object_model(py::module_& m) {
  py::class_<Model>(
      m, "ObjectModel",
      "A model's points with their nearest-neighbour indexes (grid and kd-tree) and diameter, for scoring many poses "
      "(ADD, ADD-S, MSSD).\n"
      "Pickleable (copy / deepcopy too): the points, flags, diameter and symmetries travel, the indexes are\n"
      "rebuilt on load (the same answers, bit for bit).")
      .def(py::init(&make_model), py::arg("points"), py::kw_only(), py::arg("symmetric") = false,
           py::arg("diameter") = 0.0, py::arg("symmetries") = py::none(),
           py::arg("leaf_size") = hp::ObjectModelOptions<double>{}.leaf_size,
           "points (N, 3); symmetric: add_or_adds scores ADD-S; diameter <= 0: computed exactly from the points;\n"
           "symmetries (S, 4, 4) for MSSD / MSPD; leaf_size: the kd-tree's (the C++ ObjectModelOptions' fields).")
      .def_property_readonly("diameter", &Model::diameter)
      .def_property_readonly("symmetric", &Model::symmetric)
      .def_property_readonly("size", &Model::size)
      .def_property_readonly("points", &model_points, "(N, 3) float64, a read-only view of the model's points")
      .def_property_readonly(
          "symmetries", &model_symmetries,
          "(S, 4, 4) symmetry transformations as given ((0, 4, 4): the identity only), a read-only copy")
      .def(py::pickle(&model_state, &model_from_state))
      .def("threshold", &Model::threshold, py::arg("fraction") = 0.1, "fraction x diameter (the ADD(-S) threshold)")
      .def("add", model_metric(&Model::add), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
           "ADD of the estimate against the truth")
      .def("adds", model_metric(&Model::adds), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
           "ADD-S with the kept tree")
      .def("add_or_adds", model_metric(&Model::add_or_adds), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"),
           py::arg("t_gt"), "ADD-S for a symmetric model, ADD otherwise")
      .def("mssd", model_metric(&Model::mssd), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
           "MSSD with the model's symmetries")
      .def(
          "mspd",
          [](const Model& model, const py::handle& R_est, const py::handle& t_est, const py::handle& R_gt,
             const py::handle& t_gt, const py::object& camera, const py::object& camera_matrix,
             const py::object& dist_coeffs, const py::object& fisheye) {
            const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
            const AnyCamera cam = camera_of("ObjectModel.mspd", camera, camera_matrix, dist_coeffs, fisheye);
            return unwrap(
                without_gil([&] { return with_camera(cam, [&](const auto& c) { return model.mspd(est, gt, c); }); }));
          },
          py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"), py::arg("camera") = py::none(),
          py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS,
          "MSPD with the model's symmetries, px (any camera, as mspd_error).");
}

/// symmetry_transformations: the discrete symmetries (S, 4, 4) and the continuous ones [(axis, offset)].
py::array_t<double> symmetry_transformations_of(const py::object& discrete, const py::object& continuous,
                                                double max_sym_disc_step) {
  std::vector<hp::Pose<double>> d = as_symmetries(discrete);
  std::vector<hp::ContinuousSymmetry<double>> c;
  if (!continuous.is_none()) {
    for (const py::handle item : continuous) {
      const auto pair = item.cast<py::tuple>();
      if (pair.size() != 2) raise_value_error("symmetry_transformations: continuous entries are (axis, offset)");
      const auto axis = as_contiguous<double>(pair[0], "axis");
      const auto offset = as_contiguous<double>(pair[1], "offset");
      if (axis.size() != 3 || offset.size() != 3)
        raise_value_error("symmetry_transformations: axis and offset have 3 entries");
      hp::ContinuousSymmetry<double> s;
      s.axis = Eigen::Vector3d(axis.data()[0], axis.data()[1], axis.data()[2]);
      s.offset = Eigen::Vector3d(offset.data()[0], offset.data()[1], offset.data()[2]);
      c.push_back(s);
    }
  }
  return symmetries_out(unwrap(hp::symmetry_transformations(d, c, max_sym_disc_step)));
}

/// read_bop_results_csv: the estimates as a dict of arrays.
py::dict read_results_csv(const std::string& path) {
  auto estimates = unwrap(hp::read_bop_results_csv<double>(path));
  const auto n = static_cast<py::ssize_t>(estimates.size());
  py::array_t<std::int32_t> scene(n), image(n), object(n);
  py::array_t<double> score(n), time(n), R({n, py::ssize_t(3), py::ssize_t(3)}), t({n, py::ssize_t(3)});
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& e = estimates[static_cast<std::size_t>(i)];
    scene.mutable_data()[i] = e.scene_id;
    image.mutable_data()[i] = e.im_id;
    object.mutable_data()[i] = e.obj_id;
    score.mutable_data()[i] = e.score;
    time.mutable_data()[i] = e.time;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R.mutable_data()[9 * i + 3 * r + c] = e.pose.R(r, c);
      t.mutable_data()[3 * i + r] = e.pose.t(r);
    }
  }
  py::dict out;
  out["scene_id"] = scene;
  out["im_id"] = image;
  out["obj_id"] = object;
  out["score"] = score;
  out["R"] = R;
  out["t"] = t;
  out["time"] = time;
  return out;
}

/// bop_select_estimates: (indices into the estimates, est_id) of the estimates each target keeps.
py::tuple select_estimates(const py::handle& targets, const py::dict& estimates) {
  struct Row {
    int scene_id, im_id, obj_id;
    double score;
  };
  const auto scene = as_contiguous<std::int64_t>(estimates["scene_id"], "scene_id");
  const auto image = as_contiguous<std::int64_t>(estimates["im_id"], "im_id");
  const auto object = as_contiguous<std::int64_t>(estimates["obj_id"], "obj_id");
  const auto score = as_contiguous<double>(estimates["score"], "score");
  const auto n = static_cast<std::size_t>(scene.size());
  if (image.size() != scene.size() || object.size() != scene.size() || score.size() != scene.size())
    raise_value_error("bop_select_estimates: scene_id, im_id, obj_id and score differ in length");
  std::vector<Row> rows(n);
  for (std::size_t i = 0; i < n; ++i)
    rows[i] = Row{static_cast<int>(scene.data()[i]), static_cast<int>(image.data()[i]),
                  static_cast<int>(object.data()[i]), score.data()[i]};
  const auto kept = hp::bop_select_estimates(as_targets(targets), rows);
  py::array_t<std::int64_t> index(static_cast<py::ssize_t>(kept.size())), est_id(static_cast<py::ssize_t>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) {
    index.mutable_data()[i] = static_cast<std::int64_t>(kept[i].first);
    est_id.mutable_data()[i] = kept[i].second;
  }
  return py::make_tuple(index, est_id);
}

/// bop_recalls: recalls [value][threshold], num_targets and average_recall as a dict.
py::dict recalls_of(const py::handle& targets, const py::dict& ground_truths, const py::iterable& records,
                    const std::vector<double>& thresholds, int values_per_error, double visib_gt_min) {
  const auto t = as_targets(targets);
  const auto g = as_ground_truths(ground_truths);
  const auto r = as_records(records);
  const hp::BopRecalls recalls =
      unwrap(without_gil([&] { return hp::bop_recalls(t, g, r, thresholds, values_per_error, visib_gt_min); }));
  py::dict result;
  result["recalls"] = py::cast(recalls.recalls);
  result["num_targets"] = recalls.num_targets;
  result["average_recall"] = recalls.average_recall;
  return result;
}

/// BOP19 scoring, the symmetries: bop_toolkit's symmetry transformations.
void bind_bop_symmetries(py::module_& m) {
  m.def("symmetry_transformations", &symmetry_transformations_of, py::arg("discrete") = py::none(),
        py::arg("continuous") = py::none(), py::arg("max_sym_disc_step") = 0.01,
        "bop_toolkit's get_symmetry_transformations: the identity and the discrete symmetries (S, 4, 4), each\n"
        "combined with every continuous symmetry [(axis, offset)] discretised in ceil(pi / max_sym_disc_step) steps.");
}

/// BOP19 scoring, the results files: reading them and bop_toolkit's choice of estimates.
void bind_bop_results(py::module_& m) {
  m.def("read_bop_results_csv", &read_results_csv, py::arg("path"),
        "A BOP results CSV (scene_id,im_id,obj_id,score,R,t,time) as a dict of arrays: R (E, 3, 3), t (E, 3) mm.");
  m.def("bop_select_estimates", &select_estimates, py::arg("targets"), py::arg("estimates"),
        "bop_toolkit's choice of estimates: for each target (T, 4) [scene_id, im_id, obj_id, inst_count], its\n"
        "inst_count best-scored estimates (a dict of arrays as read_bop_results_csv gives). Returns (indices into the\n"
        "estimates, est_id = index among the estimates of the same scene, image and object).");
}

/// BOP19 scoring, the matching and recalls.
void bind_bop_recalls(py::module_& m) {
  m.def("bop_recalls", &recalls_of, py::arg("targets"), py::arg("ground_truths"), py::arg("records"),
        py::arg("thresholds"), py::arg("values_per_error") = 1, py::arg("visib_gt_min") = -1.0,
        "bop_toolkit's matching and recall for one error type. targets (T, 4); ground_truths {(scene_id, im_id):\n"
        "[(obj_id, visib_fract), ...]} in gt_id order; records [(scene_id, im_id, obj_id, est_id, score,\n"
        "{gt_id: normalised error, or a list of values_per_error errors})]; thresholds on the normalised errors.\n"
        "Greedy matching in score order, strict error < threshold. Returns recalls [value][threshold], num_targets,\n"
        "average_recall.");
}

/// BOP19 scoring, the thresholds: on the normalised errors, and in model units / px.
void bind_bop_thresholds(py::module_& m) {
  m.def("bop19_correct_thresholds", &hp::bop19_correct_thresholds,
        "BOP19's thresholds on normalised MSSD / VSD errors: numpy.arange(0.05, 0.51, 0.05), bit for bit.");
  m.def("bop19_mspd_thresholds", &hp::bop19_mspd_thresholds,
        "BOP19's MSPD thresholds before the image-width factor: numpy.arange(5, 51, 5).");
  m.def("bop_mssd_thresholds", &hp::bop_mssd_thresholds<double>, py::arg("diameter"),
        "BOP19's MSSD thresholds: 0.05, 0.10, ..., 0.50 x diameter.");
  m.def("bop_mspd_thresholds", &hp::bop_mspd_thresholds<double>, py::arg("image_width"),
        "BOP19's MSPD thresholds: 5, 10, ..., 50 x image_width / 640 px.");
}

/// BOP19 scoring: symmetries, results files, matching and recalls, thresholds.
void bind_bop(py::module_& m) {
  bind_bop_symmetries(m);
  bind_bop_results(m);
  bind_bop_recalls(m);
  bind_bop_thresholds(m);
}

/// BOP19 scoring, the rest: VSD and the depth renders it compares, bop_toolkit's per-dataset tables, the
/// one-to-one assignment.
void bind_bop_vsd(py::module_& m) {
  m.def(
      "vsd_error", &vsd, py::arg("depth_test"), py::arg("depth_est"), py::arg("depth_gt"), py::arg("camera"),
      py::arg("diameter"), py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS, py::arg("options") = py::none(),
      "BOP19's VSD (bop_toolkit pose_error.vsd, visibility 'bop19', step cost), one error in [0, 1] per tau.\n"
      "depth_test: the measured depth (H, W) in mm, 0 = none (BOP: float32(png) * depth_scale); depth_est,\n"
      "depth_gt: the model's depth (camera z, 0 = background) rendered at the two poses (render_depth); any real\n"
      "dtype, converted to float64 (exact for float32). camera: the test image's, as mssd_error / mspd_error take it.\n"
      "options: VsdOptions; keyword arguments set its fields (delta: visibility tolerance, mm (BOP: 15, ITODD 5);\n"
      "taus: fractions of the diameter (default BOP19's 0.05..0.5, numpy.arange(0.05, 0.51, 0.05))).");
  m.def("render_depth", &render_depth, py::arg("mesh"), py::arg("R"), py::arg("t"), py::arg("camera"), py::arg("width"),
        py::arg("height"), py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS,
        "The depth (camera-frame z, model units; 0 = background) of the mesh at the pose (object -> camera), as the\n"
        "C++ heatpose-bop renders models for VSD (heatpose's z-buffer rasterizer): (height, width) float32.");
  m.def("overlapping_sphere_projections", &overlapping_spheres, py::arg("radius"), py::arg("t_est"), py::arg("t_gt"),
        "bop_toolkit's pre-check of VSD: whether the image discs of spheres of radius at t_est and t_gt overlap\n"
        "(BOP scores VSD = 1 for every tau, without rendering, when not; radius = diameter / 2).");
  m.def("bop_test_image_width", &hp::bop_test_image_width, py::arg("dataset"),
        "The test image width of a BOP dataset (bop_toolkit dataset_params: lmo 640, tless 720, itodd 1280, ...),\n"
        "which scales MSPD by 640 / width; 0 for an unknown name.");
  m.def(
      "bop_symmetric_object_ids", &hp::bop_symmetric_object_ids, py::arg("dataset"),
      "bop_toolkit's symmetric objects of a BOP dataset, scored with ADD-S in ADD(-S) (lmo: [10, 11]); [] if unknown.");
  m.def("bop_assign", &bop_assign, py::arg("targets"), py::arg("ground_truths"), py::arg("records"),
        py::arg("threshold") = std::numeric_limits<double>::infinity(), py::arg("value") = 0,
        py::arg("values_per_error") = 1, py::arg("visib_gt_min") = -1.0,
        "bop_recalls' matching alone: per record, the gt_id it matches at threshold on error value `value`, or -1\n"
        "(int64). threshold inf: each estimate takes its closest free valid ground truth (a one-to-one assignment).");
}

/// The LINEMOD-style scores: 2D projection error, n cm n degree, accuracy, AUC and recall curves.
void bind_accuracy(py::module_& m) {
  m.def("projection_error_2d", &projection_error, py::arg("points"), py::arg("R_est"), py::arg("t_est"),
        py::arg("R_gt"), py::arg("t_gt"), py::arg("camera") = py::none(), py::kw_only(), HEATPOSE_PY_CAMERA_KWARGS,
        "The 2D projection error (bop_toolkit proj): mean px distance of the points projected with both poses;\n"
        "inf when the estimate puts a point at or behind the camera.");
  m.def("cm_degree_correct", &cm_degree, py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
        py::arg("options") = py::none(),
        "n cm n degree (options: CmDegreeOptions, or its fields as keywords): translation error < max_translation "
        "(model units; 50 = 5 cm in mm) and rotation error <\n"
        "max_rotation_deg (both strict); False for non-finite poses.");
  m.def(
      "accuracy",
      [](const std::vector<double>& errors, double threshold) { return unwrap(hp::accuracy(errors, threshold)); },
      py::arg("errors"), py::arg("threshold"), "The fraction of errors strictly below threshold (NaN: wrong).");
  m.def(
      "vocap_auc",
      [](const std::vector<double>& errors, double max_threshold) {
        return unwrap(hp::vocap_auc(errors, max_threshold));
      },
      py::arg("errors"), py::arg("max_threshold"),
      "PoseCNN's VOCap area under the accuracy curve over [0, max_threshold], in [0, 1] (ADD-S AUC: 100 mm).");
  m.def("recall_curve", &recall_at, py::arg("errors"), py::arg("thresholds"),
        "The fraction of errors strictly below each threshold.");
  m.def("linear_thresholds", &hp::linear_thresholds<double>, py::arg("first"), py::arg("last"), py::arg("count"),
        "count thresholds evenly spaced over [first, last], both included.");
}

}  // namespace

void bind_metrics(py::module_& m) {
  bind_metric_options(m);
  bind_pose_errors(m);
  bind_object_model(m);
  bind_bop(m);
  bind_bop_vsd(m);
  bind_accuracy(m);
}

}  // namespace heatpose_python
