// heatpose Python bindings: conversions shared by the binding translation units.
//
// Arrays in: points are (N, 3) rows (numpy's convention), which is exactly the memory of
// Eigen's column-major 3 x N, so a C-contiguous float64 (or float32, where the C++ call
// takes float) array is used in place; any other layout or real dtype is converted once.
// Heatmaps are viewed in place through TensorView with numpy's strides (any strides that
// are whole elements, negative too). Errors: TypeError for a wrong dtype, ValueError for a
// wrong shape or a value the C++ call rejects (its message), OSError for I/O.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <map>
#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/fisheye_camera.hpp"
#include "heatpose/core/opencv_camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/half.hpp"
#include "heatpose/io/mesh_types.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/core/tensor_view.hpp"

namespace heatpose {
template <typename Scalar>
struct DecodedKeypoint;
}  // namespace heatpose

namespace heatpose_python {

namespace py = pybind11;
namespace hp = heatpose;

template <typename S>
using Matrix3X = Eigen::Matrix<S, 3, Eigen::Dynamic>;
template <typename S>
using Matrix3XMap = Eigen::Map<const Matrix3X<S>>;
template <typename S>
using Matrix2X = Eigen::Matrix<S, 2, Eigen::Dynamic>;

// ---- Argument types: any Python object, shown in signatures (help(), docstrings) under the
// name users know (numpy.typing.ArrayLike, Optional[PipelineOptions]) instead of `object`.

inline bool accept_any(PyObject*) { return true; }
/// An array-like argument (numpy array, CPU tensor, nested sequence), converted by the call.
struct ArrayLike : py::object {
  PYBIND11_OBJECT_DEFAULT(ArrayLike, py::object, accept_any)
};
/// An optional array-like argument (None allowed).
struct OptionalArray : py::object {
  PYBIND11_OBJECT_DEFAULT(OptionalArray, py::object, accept_any)
};
/// A camera argument: (fx, fy, cx, cy), a 3x3 K or a CameraModel, or None.
struct CameraArg : py::object {
  PYBIND11_OBJECT_DEFAULT(CameraArg, py::object, accept_any)
};
/// A detection: a box (4 numbers), a CropTransform, or N of either for a batch.
struct BoxArg : py::object {
  PYBIND11_OBJECT_DEFAULT(BoxArg, py::object, accept_any)
};
/// estimate_pose's result: a PipelineResult, or a list of them for a batch.
struct PoseOrPoses : py::object {
  PYBIND11_OBJECT_DEFAULT(PoseOrPoses, py::object, accept_any)
};
/// An optional T (a bound class), checked by the call that reads it (options_of).
template <typename T>
struct OptionalOf : py::object {
  PYBIND11_OBJECT_DEFAULT(OptionalOf, py::object, accept_any)
};

/// Raises the Python exception for a heatpose error: OSError for I/O, ValueError otherwise.
[[noreturn]] void raise_error(const hp::Error& error);

inline void check(const hp::Status& status) {
  if (!status) raise_error(status.error());
}

template <typename T>
T unwrap(hp::Expected<T>&& value) {
  if (!value) raise_error(value.error());
  return std::move(*value);
}

/// f() with the GIL released (f must not touch Python objects); its result.
template <typename F>
auto without_gil(F&& f) {
  py::gil_scoped_release release;
  return f();
}

[[noreturn]] void raise_type_error(const std::string& message);
[[noreturn]] void raise_value_error(const std::string& message);

inline std::string dtype_name(const py::dtype& dtype) { return py::str(py::handle(dtype)).cast<std::string>(); }

/// What numpy should read for `obj`: a numpy array as it is; a tensor (anything with a
/// `device`, such as torch's) only from the CPU (TypeError naming `name` and `.cpu()` for
/// a CUDA / other-device tensor), detached when it requires grad (read only, the graph is
/// untouched: `.detach()` shares the memory).
py::object host_array_source(const py::handle& obj, const char* name);

// ---- Pickling: every value type's state is a tuple (version, fields...).

/// The version of the pickled states this module writes.
constexpr int kStateVersion = 1;

/// ValueError: "heatpose.<type>: cannot unpickle: <why>".
[[noreturn]] void raise_bad_state(const char* type, const std::string& why);

/// The fields of a pickled `state` after its version, checked: ValueError (raise_bad_state)
/// unless it is a tuple (kStateVersion, `fields` values).
py::tuple state_fields(const py::object& state, const char* type, std::size_t fields);

/// Field i of `fields` as T; ValueError naming `field` when it does not convert.
template <typename T>
T state_value(const py::tuple& fields, std::size_t i, const char* type, const char* field) {
  try {
    return fields[i].cast<T>();
  } catch (const py::cast_error&) {
    raise_bad_state(type, std::string(field) + " has the wrong type (" +
                              std::string(py::str(fields[i].get_type().attr("__name__"))) + ")");
  }
}

/// Field i as a fresh C-contiguous array of T with `shape` (-1: any extent); ValueError
/// naming `field` otherwise. A copy, so that an unpickled (or copied) value owns its arrays.
template <typename T>
py::array_t<T> state_array(const py::tuple& fields, std::size_t i, const char* type, const char* field,
                           std::vector<py::ssize_t> shape) {
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(fields[i]);
  if (!a) {
    PyErr_Clear();
    raise_bad_state(type, std::string(field) + " is not an array");
  }
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t d = 0; ok && d < shape.size(); ++d) {
    if (shape[d] < 0) shape[d] = a.shape(static_cast<py::ssize_t>(d));
    ok = a.shape(static_cast<py::ssize_t>(d)) == shape[d];
  }
  if (!ok) raise_bad_state(type, std::string(field) + " has the wrong shape");
  return py::array_t<T>(shape, a.data());  // no base: copies
}

/// Field i as a fresh C-contiguous array of T of any shape; ValueError naming `field`
/// when it is not an array.
template <typename T>
py::array_t<T> state_array_any(const py::tuple& fields, std::size_t i, const char* type, const char* field) {
  const py::array a = py::array::ensure(fields[i]);
  if (!a) {
    PyErr_Clear();
    raise_bad_state(type, std::string(field) + " is not an array");
  }
  return state_array<T>(fields, i, type, field, std::vector<py::ssize_t>(static_cast<std::size_t>(a.ndim()), -1));
}

/// `a`, marked read-only (numpy raises "assignment destination is read-only" on a write).
py::array read_only(py::array a);

/// A read-only numpy view of C++ storage: an (N, R) array over the R x N column-major
/// matrix `m`, which `owner` (the Python object holding it) keeps alive.
template <typename S, int R>
py::array_t<S> read_only_rows(const Eigen::Matrix<S, R, Eigen::Dynamic>& m, const py::handle& owner) {
  py::array_t<S> out({static_cast<py::ssize_t>(m.cols()), static_cast<py::ssize_t>(R)},
                     {static_cast<py::ssize_t>(R * sizeof(S)), static_cast<py::ssize_t>(sizeof(S))}, m.data(), owner);
  return py::reinterpret_steal<py::array_t<S>>(read_only(std::move(out)).release());
}

/// Whether `obj` is a numpy array of real numbers stored as float32.
bool is_float32_array(const py::handle& obj);

/// An (N, R) array of reals as Eigen's R x N (columns = rows of the array), used in place
/// when it is a C-contiguous array of S, copied (converted) otherwise. `keep` holds the
/// array the map points into.
template <typename S, int R>
struct Rows {
  py::array_t<S, py::array::c_style> keep;
  Eigen::Map<const Eigen::Matrix<S, R, Eigen::Dynamic>> map{nullptr, R, 0};
};

/// The array `obj` as C-contiguous S (no copy when it already is); TypeError naming `name`
/// for non-numeric input.
template <typename S>
py::array_t<S, py::array::c_style> as_contiguous(const py::handle& obj, const char* name) {
  py::array any = py::array::ensure(host_array_source(obj, name));
  if (!any) raise_type_error(std::string(name) + ": expected an array of numbers");
  const char kind = any.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    raise_type_error(std::string(name) + ": expected real numbers, got dtype " + dtype_name(any.dtype()));
  auto out = py::array_t<S, py::array::c_style | py::array::forcecast>::ensure(any);
  if (!out) raise_type_error(std::string(name) + ": cannot convert to " + (sizeof(S) == 4 ? "float32" : "float64"));
  return out;
}

template <typename S, int R>
Rows<S, R> as_rows(const py::handle& obj, const char* name) {
  Rows<S, R> rows;
  rows.keep = as_contiguous<S>(obj, name);
  if (rows.keep.ndim() != 2 || rows.keep.shape(1) != R)
    raise_value_error(std::string(name) + ": expected shape (N, " + std::to_string(R) + "), got " +
                      std::string(py::str(py::cast(
                          std::vector<py::ssize_t>(rows.keep.shape(), rows.keep.shape() + rows.keep.ndim())))));
  new (&rows.map) Eigen::Map<const Eigen::Matrix<S, R, Eigen::Dynamic>>(rows.keep.data(), R, rows.keep.shape(0));
  return rows;
}

/// An R x N Eigen matrix handed to numpy as an (N, R) array that owns it (no copy).
template <typename S, int R>
py::array_t<S> to_rows(Eigen::Matrix<S, R, Eigen::Dynamic>&& m) {
  auto* owned = new Eigen::Matrix<S, R, Eigen::Dynamic>(std::move(m));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<Eigen::Matrix<S, R, Eigen::Dynamic>*>(p); });
  return py::array_t<S>({static_cast<py::ssize_t>(owned->cols()), static_cast<py::ssize_t>(R)},
                        {static_cast<py::ssize_t>(R * sizeof(S)), static_cast<py::ssize_t>(sizeof(S))}, owned->data(),
                        free_when_done);
}

/// A std::vector handed to numpy without a copy.
template <typename T>
py::array_t<T> to_array(std::vector<T>&& v) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(owned->size())}, {static_cast<py::ssize_t>(sizeof(T))}, owned->data(),
                        free_when_done);
}

py::array_t<double> to_numpy(const Eigen::Matrix3d& m);

/// f(column) for every row of an (N, 2) array: an (N, 2) array of the results.
template <typename F>
py::array_t<double> map_rows2(const py::handle& xy, const char* name, F&& f) {
  const auto rows = as_rows<double, 2>(xy, name);
  Matrix2X<double> out(2, rows.map.cols());
  for (Eigen::Index i = 0; i < rows.map.cols(); ++i) out.col(i) = f(Eigen::Vector2d(rows.map.col(i)));
  return to_rows<double, 2>(std::move(out));
}
py::array_t<double> to_numpy(const Eigen::Vector3d& v);

/// A camera from (fx, fy, cx, cy) or a 3x3 intrinsic matrix.
hp::PinholeCamera<double> as_camera(const py::handle& obj, const char* name = "camera");

/// The C++ camera a call runs with: the three models every camera-taking call accepts.
using AnyCamera = std::variant<hp::PinholeCamera<double>, hp::OpenCvCamera<double>, hp::FisheyeCamera<double>>;

/// heatpose.CameraModel: a lens as OpenCV users hold it (K with distCoeffs in OpenCV's order,
/// or cv::fisheye's k1..k4), kept as given, and the C++ camera the calls use (the pinhole
/// itself for all-zero (or no) OpenCV coefficients, so that those give exactly the pinhole
/// answer).
struct CameraModel {
  enum class Kind { Pinhole, OpenCv, Fisheye };
  Kind kind = Kind::Pinhole;
  hp::PinholeCamera<double> pinhole;
  std::vector<double> coefficients;  // dist_coeffs (OpenCv) or k1..k4 (Fisheye) as given; empty for Pinhole
  AnyCamera camera;

  /// Checked: InvalidArgument naming the problem (who is the caller's name for messages).
  static CameraModel make(Kind kind, const hp::PinholeCamera<double>& pinhole, std::vector<double> coefficients,
                          const std::string& who);
  const char* model_name() const;
};

/// The camera of a call that takes one: `camera` ((fx, fy, cx, cy), a 3x3 K or a
/// heatpose.CameraModel), or `camera_matrix` (3x3), each optionally with `dist_coeffs`
/// (4/5/8/12/14 values in OpenCV's order, any (N,), (1, N) or (N, 1) array) or `fisheye`
/// (4 values) as cv2 takes them. ValueError naming the argument (and `who`) otherwise.
CameraModel camera_model_of(const char* who, const py::handle& camera, const py::handle& camera_matrix,
                            const py::handle& dist_coeffs, const py::handle& fisheye);
inline AnyCamera camera_of(const char* who, const py::handle& camera, const py::handle& camera_matrix,
                           const py::handle& dist_coeffs, const py::handle& fisheye) {
  return camera_model_of(who, camera, camera_matrix, dist_coeffs, fisheye).camera;
}
/// The same for a call whose C++ side takes a pinhole camera only: ValueError for a lens
/// with distortion (zero dist_coeffs are the pinhole and accepted).
hp::PinholeCamera<double> pinhole_camera_of(const char* who, const char* why, const py::handle& camera,
                                            const py::handle& camera_matrix, const py::handle& dist_coeffs,
                                            const py::handle& fisheye);

/// f(camera) with the C++ camera type of `c` (PinholeCamera, OpenCvCamera or FisheyeCamera).
template <typename F>
decltype(auto) with_camera(const AnyCamera& c, F&& f) {
  return std::visit(std::forward<F>(f), c);
}

/// The keyword arguments every call that takes a camera adds (after py::kw_only()), in this
/// order in the bound function: camera_matrix, dist_coeffs, fisheye.
#define HEATPOSE_PY_CAMERA_KWARGS \
  py::arg("camera_matrix") = py::none(), py::arg("dist_coeffs") = py::none(), py::arg("fisheye") = py::none()

/// The docstring sentence on those arguments.
#define HEATPOSE_PY_CAMERA_DOC                                                                                \
  "camera: (fx, fy, cx, cy), a 3x3 K or a CameraModel; or camera_matrix= (3x3) with dist_coeffs= (OpenCV's\n" \
  "order, 4/5/8/12/14 values) or fisheye= (k1..k4, cv::fisheye), as cv2.solvePnP takes them (dist_coeffs /\n" \
  "fisheye may also go with an array camera). Image points are raw (distorted) px.\n"

/// A 3x3 rotation (row-major numpy layout).
Eigen::Matrix3d as_rotation(const py::handle& R, const char* name);

/// A pose from a 3x3 rotation and a 3-vector translation (object -> camera).
hp::Pose<double> as_pose(const py::handle& R, const py::handle& t, const char* name);

/// Heatmap element types the decoder reads in place.
enum class MapType { Float32, Float16 };

/// A numpy (or __array__ / buffer) array of heatmaps: its pointer, shape and strides in
/// elements, checked (`rank` dimensions). float32 and float16 are read in place (any
/// whole-element strides); float64 is converted to float32 once (a C-contiguous copy: the
/// decoder works in float32, whose 24-bit mantissa is far below any heatmap's noise). CPU
/// tensors are read through numpy (host_array_source: detached if they require grad).
struct MapArray {
  py::array keep;
  MapType type = MapType::Float32;
  const void* data = nullptr;
  std::vector<hp::TensorIndex> shape, strides;
};
MapArray as_maps(const py::handle& obj, const char* name, int min_rank, int max_rank);

template <typename T, int Rank>
hp::TensorView<const T, Rank> view_of(const MapArray& a) {
  typename hp::TensorView<const T, Rank>::Extents extents{}, strides{};
  for (int d = 0; d < Rank; ++d) {
    extents[static_cast<std::size_t>(d)] = a.shape[static_cast<std::size_t>(d)];
    strides[static_cast<std::size_t>(d)] = a.strides[static_cast<std::size_t>(d)];
  }
  return hp::TensorView<const T, Rank>(static_cast<const T*>(a.data), extents, strides);
}

/// Calls f(view) with the TensorView<const T, Rank> of `a` for its element type.
template <int Rank, typename F>
decltype(auto) with_view(const MapArray& a, F&& f) {
  if (a.type == MapType::Float16) return f(view_of<hp::Float16, Rank>(a));
  return f(view_of<float, Rank>(a));
}

/// A mesh in numpy form: vertices (N, 3) float64, faces (F, 3) int32, optional attributes.
struct PyMesh {
  hp::MeshD mesh;
};

/// K decoded keypoints as a heatpose.DecodedKeypoints (new (K, ...) arrays).
py::object decoded_keypoints(const std::vector<hp::DecodedKeypoint<double>>& keypoints);

/// A read-only numpy view of an Eigen matrix or array (column-major, any size) that `owner`
/// (the Python object holding it) keeps alive: 1-D for a (row or column) vector, else (rows, cols).
template <typename Derived>
py::array matrix_view(const Eigen::PlainObjectBase<Derived>& m, const py::handle& owner) {
  using S = typename Derived::Scalar;
  const auto item = static_cast<py::ssize_t>(sizeof(S));
  py::array out;
  if (Derived::IsVectorAtCompileTime)
    out = py::array_t<S>({static_cast<py::ssize_t>(m.size())}, {item}, m.data(), owner);
  else
    out = py::array_t<S>({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())},
                         {item, item * static_cast<py::ssize_t>(m.rows())}, m.data(), owner);
  return read_only(std::move(out));
}

void bind_camera(py::module_& m);
void bind_geometry(py::module_& m);
void bind_synth(py::module_& m);
void bind_heatmap(py::module_& m);
void bind_pose(py::module_& m);
void bind_pose_types(py::module_& m);
void bind_metrics(py::module_& m);

}  // namespace heatpose_python

namespace pybind11 {
namespace detail {
template <>
struct handle_type_name<heatpose_python::ArrayLike> {
  static constexpr auto name = const_name("numpy.typing.ArrayLike");
};
template <>
struct handle_type_name<heatpose_python::OptionalArray> {
  static constexpr auto name = const_name("Optional[numpy.typing.ArrayLike]");
};
template <>
struct handle_type_name<heatpose_python::CameraArg> {
  static constexpr auto name = const_name("Optional[Union[heatpose.CameraModel, numpy.typing.ArrayLike]]");
};
template <>
struct handle_type_name<heatpose_python::BoxArg> {
  static constexpr auto name =
      const_name("Union[numpy.typing.ArrayLike, heatpose.CropTransform, Sequence[heatpose.CropTransform]]");
};
template <>
struct handle_type_name<heatpose_python::PoseOrPoses> {
  static constexpr auto name = const_name("Union[heatpose.PipelineResult, List[heatpose.PipelineResult]]");
};
template <typename T>
struct handle_type_name<heatpose_python::OptionalOf<T>> {
  static constexpr auto name = const_name("Optional[") + make_caster<T>::name + const_name("]");
};
}  // namespace detail
}  // namespace pybind11
