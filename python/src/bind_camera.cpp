// heatpose Python bindings: cameras as OpenCV users pass them (K with distCoeffs, or
// cv::fisheye's k1..k4) and heatpose.CameraModel, the pickleable camera object.
#include "common.hpp"

#include <cmath>

namespace heatpose_python {

namespace {

const char* const kOpenCvNames[14] = {"k1", "k2", "p1", "p2", "k3", "k4",   "k5",
                                      "k6", "s1", "s2", "s3", "s4", "taux", "tauy"};
const char* const kOpenCvCounts =
    "4, 5, 8, 12 or 14 values in OpenCV's order (k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [taux tauy]]]])";

std::string shape_of(const py::array& a) {
  std::string out = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) out += (d ? ", " : "") + std::to_string(a.shape(d));
  return out + (a.ndim() == 1 ? ",)" : ")");
}

std::string prefix(const std::string& who) { return who.empty() ? std::string() : who + ": "; }

/// A vector of coefficients as cv2 hands them over: (N,), (1, N) or (N, 1) (or (1, 1, N)...:
/// every dimension but one of size 1).
std::vector<double> coefficients_of(const py::handle& obj, const char* name, const std::string& who) {
  const auto a = as_contiguous<double>(obj, name);
  py::ssize_t long_dims = 0;
  for (py::ssize_t d = 0; d < a.ndim(); ++d) long_dims += a.shape(d) != 1;
  if (a.ndim() == 0 || long_dims > 1)
    raise_value_error(prefix(who) + name + ": expected a vector ((N,), (1, N) or (N, 1)), got shape " + shape_of(a));
  return std::vector<double>(a.data(), a.data() + a.size());
}

/// A strict 3x3 camera matrix [fx 0 cx; 0 fy cy; 0 0 1] (what cv2 calls cameraMatrix).
hp::PinholeCamera<double> camera_matrix_of(const py::handle& obj, const std::string& who) {
  const auto a = as_contiguous<double>(obj, "camera_matrix");
  if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
    raise_value_error(prefix(who) +
                      "camera_matrix: expected a 3x3 matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], got shape " +
                      shape_of(a));
  const double* k = a.data();
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(k[i])) raise_value_error(prefix(who) + "camera_matrix: the values must be finite");
  if (k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
    raise_value_error(prefix(who) +
                      "camera_matrix: expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no skew, last row 0 0 1)");
  return hp::PinholeCamera<double>{k[0], k[4], k[2], k[5]};
}

}  // namespace

CameraModel CameraModel::make(Kind kind, const hp::PinholeCamera<double>& pinhole, std::vector<double> coefficients,
                              const std::string& who) {
  if (const hp::Status s = pinhole.validate(); !s)
    raise_value_error(prefix(who) + "camera_matrix: " + s.error().message);
  CameraModel out;
  out.pinhole = pinhole;
  out.camera = pinhole;
  if (kind == Kind::OpenCv && coefficients.empty()) kind = Kind::Pinhole;  // cv2: an empty distCoeffs is none
  out.kind = kind;
  if (kind == Kind::Pinhole) return out;
  const std::size_t n = coefficients.size();
  if (kind == Kind::OpenCv) {
    if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
      raise_value_error(prefix(who) + "dist_coeffs: expected " + kOpenCvCounts + ", got " + std::to_string(n));
    bool zero = true;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(coefficients[i]))
        raise_value_error(prefix(who) + "dist_coeffs: " + kOpenCvNames[i] + " (index " + std::to_string(i) +
                          ") is not finite");
      zero = zero && coefficients[i] == 0;
    }
    const hp::OpenCvCamera<double> lens(pinhole, coefficients);
    if (const hp::Status s = lens.validate(); !s) raise_value_error(prefix(who) + "dist_coeffs: " + s.error().message);
    if (!zero) out.camera = lens;  // all zero: exactly the pinhole
  } else {
    if (n != 4)
      raise_value_error(prefix(who) + "fisheye: expected 4 values (k1 k2 k3 k4, cv::fisheye), got " +
                        std::to_string(n));
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(coefficients[i]))
        raise_value_error(prefix(who) + "fisheye: k" + std::to_string(i + 1) + " is not finite");
    const hp::FisheyeCamera<double> lens(pinhole, coefficients);
    if (const hp::Status s = lens.validate(); !s) raise_value_error(prefix(who) + "fisheye: " + s.error().message);
    out.camera = lens;
  }
  out.coefficients = std::move(coefficients);
  return out;
}

const char* CameraModel::model_name() const {
  switch (kind) {
    case Kind::OpenCv: return "opencv";
    case Kind::Fisheye: return "fisheye";
    default: return "pinhole";
  }
}

CameraModel camera_model_of(const char* who, const py::handle& camera, const py::handle& camera_matrix,
                            const py::handle& dist_coeffs, const py::handle& fisheye) {
  const bool has_camera = !camera.is_none(), has_matrix = !camera_matrix.is_none();
  const bool has_dist = !dist_coeffs.is_none(), has_fisheye = !fisheye.is_none();
  const std::string w = who;
  if (has_camera && has_matrix)
    raise_value_error(prefix(w) + "give camera or camera_matrix (with dist_coeffs / fisheye), not both");
  if (has_dist && has_fisheye)
    raise_value_error(prefix(w) + "give dist_coeffs (OpenCV's model) or fisheye (cv::fisheye), not both");
  if (has_camera && py::isinstance<CameraModel>(camera)) {
    if (has_dist || has_fisheye)
      raise_value_error(prefix(w) +
                        "camera is a CameraModel, which carries its lens: dist_coeffs and fisheye must be None");
    return camera.cast<CameraModel>();
  }
  if (!has_camera && !has_matrix)
    raise_value_error(prefix(w) +
                      "no camera: give camera ((fx, fy, cx, cy), a 3x3 K or a CameraModel) or camera_matrix= (3x3, "
                      "with dist_coeffs= or fisheye=)");
  hp::PinholeCamera<double> pinhole;
  if (has_matrix) {
    pinhole = camera_matrix_of(camera_matrix, w);
  } else {
    try {
      pinhole = as_camera(camera, "camera");
    } catch (const py::value_error& e) {
      raise_value_error(prefix(w) + e.what());
    }
  }
  if (has_fisheye)
    return CameraModel::make(CameraModel::Kind::Fisheye, pinhole, coefficients_of(fisheye, "fisheye", w), w);
  if (has_dist)
    return CameraModel::make(CameraModel::Kind::OpenCv, pinhole, coefficients_of(dist_coeffs, "dist_coeffs", w), w);
  return CameraModel::make(CameraModel::Kind::Pinhole, pinhole, {}, w);
}

hp::PinholeCamera<double> pinhole_camera_of(const char* who, const char* why, const py::handle& camera,
                                            const py::handle& camera_matrix, const py::handle& dist_coeffs,
                                            const py::handle& fisheye) {
  const CameraModel model = camera_model_of(who, camera, camera_matrix, dist_coeffs, fisheye);
  if (const auto* pinhole = std::get_if<hp::PinholeCamera<double>>(&model.camera)) return *pinhole;
  raise_value_error(std::string(who) + ": takes a pinhole camera (" + why + "), got model '" + model.model_name() +
                    "' with non-zero coefficients; undistort first, or pass the camera without them");
}

namespace {

// The array properties are read-only copies (the model is immutable: a write raises
// instead of changing a temporary).
py::object coefficients_out(const CameraModel& c, CameraModel::Kind kind) {
  if (c.kind != kind) return py::none();
  std::vector<double> v = c.coefficients;
  return read_only(to_array(std::move(v)));
}
py::object camera_matrix_out(const CameraModel& c) { return read_only(to_numpy(c.pinhole.K())); }
py::object dist_coeffs_out(const CameraModel& c) { return coefficients_out(c, CameraModel::Kind::OpenCv); }
py::object fisheye_out(const CameraModel& c) { return coefficients_out(c, CameraModel::Kind::Fisheye); }

std::string num(double v) { return py::repr(py::float_(v)); }  // Python's shortest round trip

std::string repr(const CameraModel& c) {
  std::string s = std::string("CameraModel(model='") + c.model_name() + "', fx=" + num(c.pinhole.fx) +
                  ", fy=" + num(c.pinhole.fy) + ", cx=" + num(c.pinhole.cx) + ", cy=" + num(c.pinhole.cy);
  if (c.kind != CameraModel::Kind::Pinhole) {
    s += c.kind == CameraModel::Kind::OpenCv ? ", dist_coeffs=[" : ", fisheye=[";
    for (std::size_t i = 0; i < c.coefficients.size(); ++i) s += (i ? ", " : "") + num(c.coefficients[i]);
    s += "]";
  }
  return s + ")";
}

CameraModel::Kind kind_of(const std::string& name) {
  if (name == "pinhole") return CameraModel::Kind::Pinhole;
  if (name == "opencv") return CameraModel::Kind::OpenCv;
  if (name == "fisheye") return CameraModel::Kind::Fisheye;
  raise_value_error("CameraModel: model must be 'pinhole', 'opencv' or 'fisheye', got '" + name + "'");
}

py::object camera_state(const CameraModel& c) {
  return py::make_tuple(kStateVersion, std::string(c.model_name()),
                        py::make_tuple(c.pinhole.fx, c.pinhole.fy, c.pinhole.cx, c.pinhole.cy),
                        py::cast(c.coefficients));
}

/// (1, model, (fx, fy, cx, cy), coefficients); also the unversioned 3-tuple of earlier builds.
CameraModel camera_from_state(const py::object& state) {
  const char* type = "CameraModel";
  py::tuple f;
  if (py::isinstance<py::tuple>(state) && py::len(state) == 3 && py::isinstance<py::str>(state.cast<py::tuple>()[0]))
    f = state.cast<py::tuple>();
  else
    f = state_fields(state, type, 3);
  const auto model = state_value<std::string>(f, 0, type, "model");
  const auto k = state_value<std::array<double, 4>>(f, 1, type, "intrinsics");
  const auto coefficients = state_value<std::vector<double>>(f, 2, type, "coefficients");
  try {
    return CameraModel::make(kind_of(model), hp::PinholeCamera<double>{k[0], k[1], k[2], k[3]}, coefficients, type);
  } catch (const py::value_error& e) {
    raise_bad_state(type, e.what());
  }
}

bool camera_equal(const CameraModel& a, const py::object& other) {
  if (!py::isinstance<CameraModel>(other)) return false;
  const CameraModel& b = other.cast<const CameraModel&>();
  return a.kind == b.kind && a.pinhole.fx == b.pinhole.fx && a.pinhole.fy == b.pinhole.fy &&
         a.pinhole.cx == b.pinhole.cx && a.pinhole.cy == b.pinhole.cy && a.coefficients == b.coefficients;
}

}  // namespace

void bind_camera(py::module_& m) {
  py::class_<CameraModel>(
      m, "CameraModel",
      "A camera as OpenCV users hold it: camera_matrix (3x3 K) with dist_coeffs (OpenCV's order: k1 k2 p1 p2\n"
      "[k3 [k4 k5 k6 [s1 s2 s3 s4 [taux tauy]]]], 4/5/8/12/14 values, as cv2.calibrateCamera returns them) or\n"
      "fisheye (k1..k4, as cv2.fisheye.calibrate returns them), or neither (pinhole). Accepted wherever a call\n"
      "takes `camera`; pickleable (copy / deepcopy too). All-zero dist_coeffs give exactly the pinhole's answers.")
      .def(py::init([](const py::handle& camera_matrix, const py::object& dist_coeffs, const py::object& fisheye) {
             return camera_model_of("CameraModel", py::none(), camera_matrix, dist_coeffs, fisheye);
           }),
           py::arg("camera_matrix"), py::arg("dist_coeffs") = py::none(), py::arg("fisheye") = py::none())
      .def_property_readonly("camera_matrix", &camera_matrix_out, "(3, 3) K, a read-only copy")
      .def_property_readonly(
          "dist_coeffs", &dist_coeffs_out,
          "OpenCV's coefficients as given ((N,) float64, a read-only copy), None unless model is 'opencv'")
      .def_property_readonly("fisheye", &fisheye_out,
                             "k1..k4 ((4,) float64, a read-only copy), None unless model is 'fisheye'")
      .def_property_readonly(
          "model", [](const CameraModel& c) { return std::string(c.model_name()); }, "'pinhole', 'opencv' or 'fisheye'")
      .def_property_readonly(
          "intrinsics",
          [](const CameraModel& c) { return py::make_tuple(c.pinhole.fx, c.pinhole.fy, c.pinhole.cx, c.pinhole.cy); },
          "(fx, fy, cx, cy)")
      .def(
          "project",
          [](const CameraModel& c, const py::handle& points, const py::object& R, const py::object& t) {
            const auto rows = as_rows<double, 3>(points, "points");
            Matrix3X<double> p = rows.map;
            if (R.is_none() != t.is_none()) raise_value_error("CameraModel.project: give R and t together");
            if (!R.is_none()) {
              const hp::Pose<double> pose = as_pose(R, t, "CameraModel.project");
              p = (pose.R * p).colwise() + pose.t;
            }
            for (Eigen::Index i = 0; i < p.cols(); ++i)
              if (!(p(2, i) > 0) || !p.col(i).allFinite())
                raise_value_error("CameraModel.project: point " + std::to_string(i) +
                                  " is not finite or not in front of the camera (z <= 0)");
            Matrix2X<double> uv =
                with_camera(c.camera, [&](const auto& cam) { return Matrix2X<double>(cam.project(p)); });
            return to_rows<double, 2>(std::move(uv));
          },
          py::arg("points"), py::arg("R") = py::none(), py::arg("t") = py::none(),
          "Image px (N, 2) of camera-frame points (N, 3) (object points with R, t: R x + t), as\n"
          "cv2.projectPoints; ValueError for a point at z <= 0.")
      .def(
          "undistort",
          [](const CameraModel& c, const py::handle& points_2d) {
            const auto rows = as_rows<double, 2>(points_2d, "points_2d");
            Matrix2X<double> xn = unwrap(with_camera(c.camera, [&](const auto& cam) {
              auto r = cam.undistort(rows.map);
              return r ? hp::Expected<Matrix2X<double>>(std::move(*r)) : hp::Expected<Matrix2X<double>>(r.error());
            }));
            return to_rows<double, 2>(std::move(xn));
          },
          py::arg("points_2d"),
          "Normalised rays (x/z, y/z) (N, 2) of raw image px (N, 2), as cv2.undistortPoints without R and P, to\n"
          "1e-9 px; ValueError naming a point the lens cannot invert (beyond its monotone region).")
      .def("__repr__", &repr)
      .def("__eq__", &camera_equal)
      .def(py::pickle(&camera_state, &camera_from_state));
}

}  // namespace heatpose_python
