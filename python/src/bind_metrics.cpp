// heatpose Python bindings: ADD, ADD-S, the BOP errors, ObjectModel, BOP results files.
#include "common.hpp"

#include "heatpose/metrics/add.hpp"
#include "heatpose/metrics/adds.hpp"
#include "heatpose/metrics/bop.hpp"
#include "heatpose/metrics/bop_results.hpp"
#include "heatpose/metrics/errors.hpp"
#include "heatpose/metrics/object_model.hpp"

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
    hp::Expected<double> e = hp::Error{};
    {
      py::gil_scoped_release release;
      e = f(rows.map, est, gt);
    }
    return unwrap(std::move(e));
  };
}

}  // namespace

void bind_metrics(py::module_& m) {
  const char* pose_args = "points (N, 3) in the object frame; R_est, t_est and R_gt, t_gt object -> camera.";
  m.def("add_error", pose_metric([](const auto& p, const auto& e, const auto& g) { return hp::add_error(p, e, g); }),
        py::arg("points"), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
        (std::string("ADD: mean distance between the model points under both poses. ") + pose_args).c_str());
  m.def("adds_error", pose_metric([](const auto& p, const auto& e, const auto& g) { return hp::adds_error(p, e, g); }),
        py::arg("points"), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
        (std::string("ADD-S: mean distance from each true point to the closest estimated point (exact kd-tree). ") +
         pose_args).c_str());
  m.def(
      "mssd_error",
      [](const py::handle& points, const py::handle& R_est, const py::handle& t_est, const py::handle& R_gt,
         const py::handle& t_gt, const py::object& symmetries) {
        const auto rows = as_rows<double, 3>(points, "points");
        const auto syms = as_symmetries(symmetries);
        const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
        py::gil_scoped_release release;
        auto e = hp::mssd_error(rows.map, est, gt, syms);
        py::gil_scoped_acquire acquire;
        return unwrap(std::move(e));
      },
      py::arg("points"), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
      py::arg("symmetries") = py::none(),
      "BOP's MSSD: min over symmetries (S, 4, 4) of the max point distance (None: the identity only).");
  m.def(
      "mspd_error",
      [](const py::handle& points, const py::handle& R_est, const py::handle& t_est, const py::handle& R_gt,
         const py::handle& t_gt, const py::handle& camera, const py::object& symmetries) {
        const auto rows = as_rows<double, 3>(points, "points");
        const auto syms = as_symmetries(symmetries);
        const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
        const hp::PinholeCamera<double> cam = as_camera(camera);
        py::gil_scoped_release release;
        auto e = hp::mspd_error(rows.map, est, gt, cam, syms);
        py::gil_scoped_acquire acquire;
        return unwrap(std::move(e));
      },
      py::arg("points"), py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"), py::arg("camera"),
      py::arg("symmetries") = py::none(), "BOP's MSPD in px: min over symmetries of the max projected distance.");
  m.def(
      "rotation_error_deg",
      [](const py::handle& R_est, const py::handle& R_gt) {
        const hp::Pose<double> e = as_pose(R_est, py::array_t<double>(3), "R_est");
        const hp::Pose<double> g = as_pose(R_gt, py::array_t<double>(3), "R_gt");
        return hp::rotation_error_deg(e.R, g.R);
      },
      py::arg("R_est"), py::arg("R_gt"), "The angle of R_est R_gt^T, degrees.");

  py::class_<Model>(m, "ObjectModel",
                    "A model's points with their kd-tree and diameter, for scoring many poses (ADD, ADD-S, MSSD).")
      .def(py::init([](const py::handle& points, bool symmetric, double diameter, const py::object& symmetries) {
             const auto rows = as_rows<double, 3>(points, "points");
             hp::ObjectModelOptions<double> o;
             o.symmetric = symmetric;
             o.diameter = diameter;
             o.symmetries = as_symmetries(symmetries);
             py::gil_scoped_release release;
             auto model = Model::create(rows.map, o);
             py::gil_scoped_acquire acquire;
             return unwrap(std::move(model));
           }),
           py::arg("points"), py::kw_only(), py::arg("symmetric") = false, py::arg("diameter") = 0.0,
           py::arg("symmetries") = py::none(),
           "points (N, 3); symmetric: add_or_adds scores ADD-S; diameter <= 0: computed exactly from the points.")
      .def_property_readonly("diameter", &Model::diameter)
      .def_property_readonly("symmetric", &Model::symmetric)
      .def_property_readonly("size", &Model::size)
      .def("threshold", &Model::threshold, py::arg("fraction") = 0.1, "fraction x diameter (the ADD(-S) threshold)")
      .def("add", [](const Model& model, const py::handle& R_est, const py::handle& t_est, const py::handle& R_gt,
                     const py::handle& t_gt) {
        const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
        py::gil_scoped_release release;
        auto e = model.add(est, gt);
        py::gil_scoped_acquire acquire;
        return unwrap(std::move(e));
      }, py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"))
      .def("adds", [](const Model& model, const py::handle& R_est, const py::handle& t_est, const py::handle& R_gt,
                      const py::handle& t_gt) {
        const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
        py::gil_scoped_release release;
        auto e = model.adds(est, gt);
        py::gil_scoped_acquire acquire;
        return unwrap(std::move(e));
      }, py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"))
      .def("add_or_adds", [](const Model& model, const py::handle& R_est, const py::handle& t_est,
                             const py::handle& R_gt, const py::handle& t_gt) {
        const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
        py::gil_scoped_release release;
        auto e = model.add_or_adds(est, gt);
        py::gil_scoped_acquire acquire;
        return unwrap(std::move(e));
      }, py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"))
      .def("mssd", [](const Model& model, const py::handle& R_est, const py::handle& t_est, const py::handle& R_gt,
                      const py::handle& t_gt) {
        const hp::Pose<double> est = as_pose(R_est, t_est, "estimate"), gt = as_pose(R_gt, t_gt, "truth");
        py::gil_scoped_release release;
        auto e = model.mssd(est, gt);
        py::gil_scoped_acquire acquire;
        return unwrap(std::move(e));
      }, py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"));

  m.def(
      "read_bop_results_csv",
      [](const std::string& path) {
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
      },
      py::arg("path"),
      "A BOP results CSV (scene_id,im_id,obj_id,score,R,t,time) as a dict of arrays: R (E, 3, 3), t (E, 3) mm.");
  m.def("bop_mssd_thresholds", &hp::bop_mssd_thresholds<double>, py::arg("diameter"),
        "BOP19's MSSD thresholds: 0.05, 0.10, ..., 0.50 x diameter.");
  m.def("bop_mspd_thresholds", &hp::bop_mspd_thresholds<double>, py::arg("image_width"),
        "BOP19's MSPD thresholds: 5, 10, ..., 50 x image_width / 640 px.");
}

}  // namespace heatpose_python
