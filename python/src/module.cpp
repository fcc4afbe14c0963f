// heatpose Python bindings: the module and the conversions of common.hpp.
#include "common.hpp"
#include "options.hpp"

#include <cmath>
#include <cstring>

#include "heatpose/version.hpp"

namespace heatpose_python {

namespace {
PyObject*& failure_type() {
  static PyObject* type = nullptr;  // heatpose.PoseError, set when the module loads (never freed)
  return type;
}
}  // namespace

void raise_error(const hp::Error& error) {
  switch (error.code) {
    case hp::ErrorCode::IoError: PyErr_SetString(PyExc_OSError, error.message.c_str()); break;
    case hp::ErrorCode::InvalidArgument:
    case hp::ErrorCode::ParseError: PyErr_SetString(PyExc_ValueError, error.message.c_str()); break;
    default:  // Degenerate, NoConsensus, NotConverged, Unsupported: the data has no answer
      PyErr_SetString(failure_type(), (std::string(hp::to_string(error.code)) + ": " + error.message).c_str());
      break;
  }
  throw py::error_already_set();
}

void raise_type_error(const std::string& message) { throw py::type_error(message); }
void raise_value_error(const std::string& message) { throw py::value_error(message); }

py::object host_array_source(const py::handle& obj, const char* name) {
  if (py::isinstance<py::array>(obj)) return py::reinterpret_borrow<py::object>(obj);
  if (!py::hasattr(obj, "device")) {
    if (!py::hasattr(obj, "__dlpack__") || py::hasattr(obj, "__array__"))
      return py::reinterpret_borrow<py::object>(obj);
    // A DLPack producer without __array__ (e.g. a JAX array): numpy views its host memory in place.
    try {
      return py::module_::import("numpy").attr("from_dlpack")(obj);
    } catch (const py::error_already_set& e) {
      raise_type_error(std::string(name) + ": cannot read the __dlpack__ tensor on the host (" +
                       py::str(e.value()).cast<std::string>() + "); pass a CPU tensor (.cpu())");
    }
  }
  const py::object device = obj.attr("device");
  const std::string type =
      py::hasattr(device, "type") ? py::str(device.attr("type")).cast<std::string>() : std::string();
  const bool cuda = py::hasattr(obj, "is_cuda") && py::bool_(obj.attr("is_cuda"));
  if (cuda || type != "cpu")
    raise_type_error(std::string(name) + ": the tensor is on device '" + py::str(device).cast<std::string>() +
                     "'; heatpose reads host memory: pass tensor.detach().cpu() (or .cpu())");
  if (py::hasattr(obj, "requires_grad") && py::bool_(obj.attr("requires_grad")) && py::hasattr(obj, "detach"))
    return obj.attr("detach")();  // the same memory, without the graph (heatpose only reads it)
  return py::reinterpret_borrow<py::object>(obj);
}

void raise_bad_state(const char* type, const std::string& why) {
  throw py::value_error(std::string("heatpose.") + type + ": cannot unpickle: " + why);
}

py::tuple state_fields(const py::object& state, const char* type, std::size_t fields) {
  if (!py::isinstance<py::tuple>(state))
    raise_bad_state(type, std::string("the state must be a tuple, got ") +
                              py::str(state.get_type().attr("__name__")).cast<std::string>());
  const auto t = py::reinterpret_borrow<py::tuple>(state);
  if (t.size() == 0 || !py::isinstance<py::int_>(t[0]))
    raise_bad_state(type, "the state must start with its version (an int)");
  const int version = t[0].cast<int>();
  if (version != kStateVersion)
    raise_bad_state(type, "state version " + std::to_string(version) + " is not " + std::to_string(kStateVersion) +
                              " (pickled by another heatpose version?)");
  if (t.size() != fields + 1)
    raise_bad_state(
        type, "expected " + std::to_string(fields) + " fields after the version, got " + std::to_string(t.size() - 1));
  py::tuple out(fields);
  for (std::size_t i = 0; i < fields; ++i) out[i] = t[i + 1];
  return out;
}

py::array read_only(py::array a) {
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

// ---- Options classes (options.hpp).

namespace {
std::string type_name(const py::handle& obj) { return py::str(obj.get_type().attr("__name__")).cast<std::string>(); }
py::tuple fields_of(const py::handle& options) { return options.get_type().attr("_fields"); }
}  // namespace

py::object apply_fields(py::object options, const py::dict& fields, const char* who) {
  const py::tuple names = fields_of(options);
  for (const auto item : fields) {
    const py::str key(item.first);
    if (!names.contains(key)) {
      std::string known;
      for (const py::handle n : names) known += std::string(known.empty() ? "" : ", ") + py::str(n).cast<std::string>();
      raise_type_error(std::string(who) + ": " + type_name(options) + " has no option '" + key.cast<std::string>() +
                       "' (its options: " + known + ")");
    }
    try {
      options.attr(key) = item.second;
    } catch (const py::error_already_set& e) {
      if (!e.matches(PyExc_TypeError)) throw;
      raise_type_error(std::string(who) + ": " + type_name(options) + "." + key.cast<std::string>() + " expects " +
                       type_name(options.attr(key)) + ", got " + type_name(item.second));
    }
  }
  return options;
}

std::string options_repr(const py::object& self) {
  std::string out = type_name(self) + "(";
  bool first = true;
  for (const py::handle name : fields_of(self)) {
    out += std::string(first ? "" : ", ") + py::str(name).cast<std::string>() + "=" +
           py::repr(self.attr(name)).cast<std::string>();
    first = false;
  }
  return out + ")";
}

bool options_equal(const py::object& self, const py::object& other) {
  if (!other.get_type().is(self.get_type())) return false;
  for (const py::handle name : fields_of(self))
    if (!self.attr(name).equal(other.attr(name))) return false;
  return true;
}

py::object options_state(const py::object& self) {
  py::dict fields;
  for (const py::handle name : fields_of(self)) fields[name] = self.attr(name);
  return py::make_tuple(kStateVersion, fields);
}

py::dict options_state_fields(const py::object& state, const char* type) {
  const py::tuple f = state_fields(state, type, 1);
  if (!py::isinstance<py::dict>(f[0])) raise_bad_state(type, "the fields must be a dict");
  return py::reinterpret_borrow<py::dict>(f[0]);
}

bool is_float32_array(const py::handle& obj) {
  if (!py::isinstance<py::array>(obj)) return false;
  const auto a = py::reinterpret_borrow<py::array>(obj);
  return a.dtype().kind() == 'f' && a.dtype().itemsize() == 4;
}

py::array_t<double> to_numpy(const Eigen::Matrix3d& m) {
  py::array_t<double> out({3, 3});
  auto v = out.mutable_unchecked<2>();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v(r, c) = m(r, c);
  return out;
}

py::array_t<double> to_numpy(const Eigen::Vector3d& t) {
  py::array_t<double> out(3);
  auto v = out.mutable_unchecked<1>();
  for (int r = 0; r < 3; ++r) v(r) = t(r);
  return out;
}

hp::PinholeCamera<double> as_camera(const py::handle& obj, const char* name) {
  const auto a = as_contiguous<double>(obj, name);
  hp::PinholeCamera<double> camera;
  if (a.ndim() == 1 && a.shape(0) == 4) {
    camera = hp::PinholeCamera<double>{a.data()[0], a.data()[1], a.data()[2], a.data()[3]};
  } else if (a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3) {
    const double* k = a.data();
    camera = hp::PinholeCamera<double>{k[0], k[4], k[2], k[5]};
  } else {
    raise_value_error(std::string(name) + ": expected (fx, fy, cx, cy) or a 3x3 intrinsic matrix");
  }
  if (const hp::Status s = camera.validate(); !s) raise_value_error(std::string(name) + ": " + s.error().message);
  return camera;
}

Eigen::Matrix3d as_rotation(const py::handle& R, const char* name) {
  const auto r = as_contiguous<double>(R, name);
  if (r.ndim() != 2 || r.shape(0) != 3 || r.shape(1) != 3)
    raise_value_error(std::string(name) + ": the rotation must be 3x3");
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data());
}

hp::Pose<double> as_pose(const py::handle& R, const py::handle& t, const char* name) {
  hp::Pose<double> pose;
  pose.R = as_rotation(R, name);
  const auto tt = as_contiguous<double>(t, name);
  if (tt.size() != 3) raise_value_error(std::string(name) + ": the translation must have 3 entries");
  pose.t = Eigen::Map<const Eigen::Vector3d>(tt.data());
  return pose;
}

MapArray as_maps(const py::handle& obj, const char* name, int min_rank, int max_rank) {
  MapArray out;
  out.keep = py::array::ensure(host_array_source(obj, name));  // numpy as it is; CPU tensors via __array__
  if (!out.keep) raise_type_error(std::string(name) + ": expected an array (numpy, or a CPU tensor)");
  if (out.keep.dtype().kind() == 'f' && out.keep.dtype().itemsize() == 8)
    out.keep = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(out.keep);  // float64: one copy
  const py::dtype dtype = out.keep.dtype();
  if (dtype.kind() != 'f' || (dtype.itemsize() != 4 && dtype.itemsize() != 2))
    raise_type_error(std::string(name) + ": heatmaps must be float32, float16 or float64, got " + dtype_name(dtype));
  out.type = dtype.itemsize() == 2 ? MapType::Float16 : MapType::Float32;
  const auto rank = static_cast<int>(out.keep.ndim());
  if (rank < min_rank || rank > max_rank)
    raise_value_error(std::string(name) + ": expected " + std::to_string(min_rank) +
                      (min_rank == max_rank ? "" : " or " + std::to_string(max_rank)) + " dimensions, got " +
                      std::to_string(rank));
  const auto item = static_cast<py::ssize_t>(dtype.itemsize());
  for (int d = 0; d < rank; ++d) {
    if (out.keep.strides(d) % item != 0) {  // e.g. a view into a packed record array
      out.keep = py::array::ensure(py::module_::import("numpy").attr("ascontiguousarray")(out.keep));
      break;
    }
  }
  out.data = out.keep.data();
  for (int d = 0; d < rank; ++d) {
    out.shape.push_back(static_cast<hp::TensorIndex>(out.keep.shape(d)));
    out.strides.push_back(static_cast<hp::TensorIndex>(out.keep.strides(d) / item));
  }
  return out;
}

namespace {

// Test hooks: the address each conversion hands to C++, to check that no copy was made.
std::uintptr_t points_address(const py::handle& points) {
  if (is_float32_array(points)) return reinterpret_cast<std::uintptr_t>(as_rows<float, 3>(points, "points").map.data());
  return reinterpret_cast<std::uintptr_t>(as_rows<double, 3>(points, "points").map.data());
}
std::uintptr_t maps_address(const py::handle& maps) {
  return reinterpret_cast<std::uintptr_t>(as_maps(maps, "heatmaps", 1, 4).data);
}

}  // namespace

}  // namespace heatpose_python

PYBIND11_MODULE(_heatpose, m) {
  namespace hpy = heatpose_python;
  m.doc() =
      "heatpose: keypoint heatmaps -> 6D object poses (sampling, heatmap codec, PnP + RANSAC, metrics).\n"
      "Points are (N, 3) arrays (rows), poses are object -> camera (R 3x3, t 3), pixels use pixel-centre\n"
      "coordinates. The C++ library's names and numbers; see the README's Python section.";
  m.attr("__version__") = HEATPOSE_VERSION_STRING;
  hpy::failure_type() = PyErr_NewExceptionWithDoc(
      "heatpose.PoseError", "The data has no answer: degenerate geometry, no consensus, no convergence.",
      PyExc_RuntimeError, nullptr);
  m.attr("PoseError") = pybind11::reinterpret_borrow<pybind11::object>(hpy::failure_type());
  hpy::bind_camera(m);
  hpy::bind_geometry(m);
  hpy::bind_heatmap(m);
  hpy::bind_pose(m);
  hpy::bind_metrics(m);
  auto synth = m.def_submodule("synth", "Rendered training data (heatpose/synth/training.hpp).");
  hpy::bind_synth(synth);
  auto testing = m.def_submodule("_testing", "Hooks for heatpose's own tests.");
  testing.def("points_address", &hpy::points_address, "The address of the (N, 3) points as C++ receives them.");
  testing.def("maps_address", &hpy::maps_address, "The address of the heatmaps as C++ receives them.");
}
