// heatpose Python bindings: meshes, surface sampling, keypoint selection (FPS, curvature).
#include "common.hpp"
#include "options.hpp"

#include "heatpose/io/mesh.hpp"
#include "heatpose/sampling/cps.hpp"
#include "heatpose/sampling/curvature.hpp"
#include "heatpose/sampling/fps.hpp"
#include "heatpose/sampling/surface.hpp"
#include "heatpose/spatial/points.hpp"

namespace heatpose_python {

namespace {

py::array_t<std::int64_t> indices_out(std::vector<Eigen::Index>&& picks) {
  std::vector<std::int64_t> out(picks.begin(), picks.end());
  return to_array(std::move(out));
}

// FPS / curvature / CPS on float32 points in float (as the C++ call with Matrix3Xf), on
// anything else in double.
template <typename F>
py::object on_points(const py::handle& points, F&& f) {
  if (is_float32_array(points)) {
    const auto rows = as_rows<float, 3>(points, "points");
    return f(rows.map);
  }
  const auto rows = as_rows<double, 3>(points, "points");
  return f(rows.map);
}

const std::array<Choice<hp::CpsMode>, 3> kCpsModes = {
    {{hp::CpsMode::WeightedFps, "weighted_fps"}, {hp::CpsMode::TopK, "top_k"}, {hp::CpsMode::Separated, "separated"}}};

void bind_geometry_options(py::module_& m) {
  using Cps = hp::CpsOptions;
  OptionsClass<Cps>(m, "CpsOptions", "Curvature point sampling (C++ CpsOptions).")
      .choice("mode", &Cps::mode, kCpsModes,
              "'weighted_fps' (FPS on distance x curvature), 'top_k' (most curved), 'separated' (most curved at\n"
              "least min_separation apart)")
      .field("knn", &Cps::knn, "neighbourhood size for the curvature")
      .field("min_separation", &Cps::min_separation,
             "separated: minimum distance between picks (<= 0: 0.5 d / sqrt(k))")
      .finish([](const Cps& o) {
        return o.knn >= 3 && std::isfinite(o.min_separation)
                   ? hp::Status()
                   : hp::Status(hp::ErrorCode::InvalidArgument,
                                "CpsOptions: knn must be >= 3 and min_separation finite");
      });
  using Read = hp::MeshReadOptions;
  OptionsClass<Read>(m, "MeshReadOptions", "What read_mesh reads (C++ MeshReadOptions).")
      .field("read_normals", &Read::read_normals, "vertex normals, when the file has them")
      .field("read_colors", &Read::read_colors, "vertex colours, when the file has them")
      .field("read_uvs", &Read::read_uvs, "texture coordinates, when the file has them")
      .field("require_finite", &Read::require_finite, "reject NaN or infinite vertex coordinates (a ParseError)")
      .finish([](const Read&) { return hp::Status(); })
      .def_static("all", &Read::all, "Every attribute.");
}

void bind_sampling_options(py::module_& m) {
  OptionsClass<hp::FpsOptions>(m, "FpsOptions", "Farthest point sampling (C++ FpsOptions).")
      .field("start_index", &hp::FpsOptions::start_index,
             "-1: seed at the bounding-box centre (PVNet's rule), >= 0: start at that point (Open3D's rule with 0)")
      .finish([](const hp::FpsOptions& o) {
        return o.start_index >= -1
                   ? hp::Status()
                   : hp::Status(hp::ErrorCode::InvalidArgument, "FpsOptions: start_index must be >= -1");
      });
  OptionsClass<hp::SurfaceSampleOptions>(m, "SurfaceSampleOptions",
                                         "Area-uniform surface sampling (C++ SurfaceSampleOptions).")
      .field("seed", &hp::SurfaceSampleOptions::seed, "the sampler's seed (same seed, same points)")
      .finish([](const hp::SurfaceSampleOptions&) { return hp::Status(); });
}

py::tuple sample_surface(const PyMesh& mesh, Eigen::Index count, const OptionalOf<hp::SurfaceSampleOptions>& options,
                         const py::kwargs& fields) {
  const auto o = options_of<hp::SurfaceSampleOptions>(options, fields, "sample_surface");
  auto samples = unwrap(without_gil([&] { return hp::sample_surface(mesh.mesh, count, o); }));
  return py::make_tuple(to_rows<double, 3>(std::move(samples.points)), to_array(std::move(samples.face_indices)));
}

py::object farthest_point_sampling(const ArrayLike& points, Eigen::Index k, const OptionalOf<hp::FpsOptions>& options,
                                   bool return_distances, const py::kwargs& fields) {
  const auto o = options_of<hp::FpsOptions>(options, fields, "farthest_point_sampling");
  return on_points(points, [&](const auto& p) -> py::object {
    auto result = unwrap(without_gil([&] { return hp::farthest_point_sampling_with_distances(p, k, o); }));
    auto picks = indices_out(std::move(result.indices));
    if (!return_distances) return std::move(picks);
    return py::make_tuple(picks, to_array(std::move(result.selection_distances)));
  });
}

PyMesh read_mesh(const std::string& path, const OptionalOf<hp::MeshReadOptions>& options, const py::kwargs& fields) {
  const auto o = options_of<hp::MeshReadOptions>(options, fields, "read_mesh");
  return PyMesh{unwrap(without_gil([&] { return hp::read_mesh<double>(path, o); }))};
}

py::object curvature_point_sampling(const ArrayLike& points, Eigen::Index k, const OptionalOf<hp::CpsOptions>& options,
                                    const py::kwargs& fields) {
  const auto o = options_of<hp::CpsOptions>(options, fields, "curvature_point_sampling");
  return on_points(points, [&](const auto& p) -> py::object {
    return indices_out(unwrap(without_gil([&] { return hp::curvature_point_sampling(p, k, o); })));
  });
}

PyMesh make_mesh(const py::handle& vertices, const py::handle& faces) {
  PyMesh out;
  out.mesh.vertices = as_rows<double, 3>(vertices, "vertices").map;
  const auto f = as_contiguous<std::int32_t>(faces, "faces");
  if (f.ndim() != 2 || f.shape(1) != 3) raise_value_error("faces: expected shape (F, 3)");
  out.mesh.faces = Eigen::Map<const Eigen::Matrix<int, 3, Eigen::Dynamic>>(f.data(), 3, f.shape(0));
  return out;
}

// The arrays are read-only views of the mesh's own storage (no copy; the view keeps the
// Mesh alive): a write raises instead of changing a temporary.
const PyMesh& mesh_of(const py::object& self) { return self.cast<const PyMesh&>(); }
py::array_t<double> mesh_vertices(const py::object& self) { return read_only_rows(mesh_of(self).mesh.vertices, self); }
py::array_t<int> mesh_faces(const py::object& self) { return read_only_rows(mesh_of(self).mesh.faces, self); }
py::array_t<double> mesh_normals(const py::object& self) { return read_only_rows(mesh_of(self).mesh.normals, self); }
py::array_t<double> mesh_colors(const py::object& self) { return read_only_rows(mesh_of(self).mesh.colors, self); }
py::array_t<double> mesh_uvs(const py::object& self) { return read_only_rows(mesh_of(self).mesh.uvs, self); }

/// mesh.vertices = array: the same number of vertices (so that the faces stay valid and
/// earlier views see the new values), written in place.
void set_mesh_vertices(PyMesh& s, const py::handle& vertices) {
  const auto rows = as_rows<double, 3>(vertices, "vertices");
  if (rows.map.cols() != s.mesh.vertices.cols())
    raise_value_error("Mesh.vertices: expected " + std::to_string(s.mesh.vertices.cols()) +
                      " vertices (the faces index them), got " + std::to_string(rows.map.cols()) +
                      "; build a new Mesh(vertices, faces) to change the topology");
  s.mesh.vertices = rows.map;
}

py::object mesh_state(const PyMesh& s) {
  const hp::MeshD& m = s.mesh;
  return py::make_tuple(kStateVersion, to_rows<double, 3>(Matrix3X<double>(m.vertices)),
                        to_rows<int, 3>(Eigen::Matrix<int, 3, Eigen::Dynamic>(m.faces)),
                        to_rows<double, 3>(Matrix3X<double>(m.normals)), to_rows<double, 3>(Matrix3X<double>(m.colors)),
                        to_rows<double, 2>(Matrix2X<double>(m.uvs)));
}

template <typename S, int R>
Eigen::Matrix<S, R, Eigen::Dynamic> state_rows(const py::tuple& f, std::size_t i, const char* field) {
  const auto a = state_array<S>(f, i, "Mesh", field, {-1, R});
  return Eigen::Map<const Eigen::Matrix<S, R, Eigen::Dynamic>>(a.data(), R, a.shape(0));
}

PyMesh mesh_from_state(const py::object& state) {
  const py::tuple f = state_fields(state, "Mesh", 5);
  PyMesh out;
  hp::MeshD& m = out.mesh;
  m.vertices = state_rows<double, 3>(f, 0, "vertices");
  m.faces = state_rows<int, 3>(f, 1, "faces");
  m.normals = state_rows<double, 3>(f, 2, "normals");
  m.colors = state_rows<double, 3>(f, 3, "colors");
  m.uvs = state_rows<double, 2>(f, 4, "uvs");
  const auto n = m.vertices.cols();
  for (const auto cols : {m.normals.cols(), m.colors.cols(), m.uvs.cols()})
    if (cols != 0 && cols != n) raise_bad_state("Mesh", "an attribute's row count differs from the vertices'");
  return out;
}

}  // namespace

void bind_geometry(py::module_& m) {
  bind_geometry_options(m);
  bind_sampling_options(m);
  py::class_<PyMesh>(
      m, "Mesh",
      "A triangle mesh: vertices (N, 3) float64, faces (F, 3) int32 vertex indices. The array properties\n"
      "are read-only views of the mesh's storage (no copy; writing raises); assign a whole (N, 3) array to\n"
      "`vertices` to move them. Pickleable (copy / deepcopy too).")
      .def(py::init(&make_mesh), py::arg("vertices"), py::arg("faces"))
      .def_property("vertices", &mesh_vertices, &set_mesh_vertices,
                    "(N, 3) float64, a read-only view of the mesh's storage. Assigning an (N, 3) array (the same N)\n"
                    "replaces the positions in place (views taken before see the new values).")
      .def_property_readonly("faces", &mesh_faces, "(F, 3) int32 vertex indices, a read-only view")
      .def_property_readonly("normals", &mesh_normals,
                             "(N, 3), or (0, 3) when the file had none or they were not asked for; a read-only view")
      .def_property_readonly("colors", &mesh_colors, "(N, 3) RGB in [0, 1], or (0, 3); a read-only view")
      .def_property_readonly("uvs", &mesh_uvs, "(N, 2) texture coordinates, or (0, 2); a read-only view")
      .def(py::pickle(&mesh_state, &mesh_from_state))
      .def_property_readonly("num_vertices", [](const PyMesh& s) { return s.mesh.num_vertices(); })
      .def_property_readonly("num_faces", [](const PyMesh& s) { return s.mesh.num_faces(); })
      .def("__repr__", [](const PyMesh& s) {
        return "<heatpose.Mesh " + std::to_string(s.mesh.num_vertices()) + " vertices, " +
               std::to_string(s.mesh.num_faces()) + " faces>";
      });

  m.def("read_mesh", &read_mesh, py::arg("path"), py::arg("options") = py::none(),
        "Reads a PLY (ascii or binary) or OBJ mesh. options: MeshReadOptions; keyword arguments set its fields\n"
        "(read_normals=True). OSError if the file cannot be read, ValueError if it is malformed.");

  m.def(
      "write_ply",
      [](const std::string& path, const PyMesh& mesh, bool binary) {
        check(hp::write_ply(path, mesh.mesh, binary ? hp::PlyFormat::BinaryLittleEndian : hp::PlyFormat::Ascii));
      },
      py::arg("path"), py::arg("mesh"), py::arg("binary") = true,
      "Writes the mesh as PLY (binary little endian or ascii).");

  m.def("sample_surface", &sample_surface, py::arg("mesh"), py::arg("count"), py::arg("options") = py::none(),
        "count points uniformly distributed over the mesh's area: (points (count, 3), face_indices (count,)).\n"
        "options: SurfaceSampleOptions; keyword arguments set its fields (seed=0).");

  m.def("farthest_point_sampling", &farthest_point_sampling, py::arg("points"), py::arg("k"),
        py::arg("options") = py::none(), py::kw_only(), py::arg("return_distances") = false,
        "Farthest point sampling: indices of k points in pick order. options: FpsOptions; keyword arguments set its\n"
        "fields (start_index=-1 seeds at the bounding-box centre (PVNet's rule: the seed stays in the picked set),\n"
        ">= 0 starts at that point (Open3D's rule with 0)). float32 points are sampled in float, others in float64.\n"
        "With return_distances, also each pick's distance to the points picked before it.");

  m.def(
      "point_curvature",
      [](const py::handle& points, int knn) {
        return on_points(points, [&](const auto& p) -> py::object {
          using S = typename std::decay_t<decltype(p)>::Scalar;
          auto c = unwrap(without_gil([&] { return hp::point_curvature(p, knn); }));
          return py::array_t<S>(c.size(), c.data());
        });
      },
      py::arg("points"), py::arg("knn") = 30,
      "Surface variation lambda0 / (lambda0 + lambda1 + lambda2) of each point's knn nearest points (itself "
      "included).");

  m.def("curvature_point_sampling", &curvature_point_sampling, py::arg("points"), py::arg("k"),
        py::arg("options") = py::none(),
        "Curvature-driven keypoints: k indices. options: CpsOptions; keyword arguments set its fields (mode=\n"
        "'weighted_fps': FPS on distance x curvature, 'top_k': most curved, 'separated': most curved at least\n"
        "min_separation apart (<= 0: 0.5 diameter / sqrt(k)); knn=30).");

  m.def(
      "point_diameter",
      [](const py::handle& points) {
        const auto rows = as_rows<double, 3>(points, "points");
        if (rows.map.cols() == 0) raise_value_error("point_diameter: no points");
        if (!rows.map.allFinite()) raise_value_error("point_diameter: non-finite point");
        py::gil_scoped_release release;
        return hp::point_diameter(rows.map);
      },
      py::arg("points"), "The largest distance between two of the points (BOP's object diameter), exact.");
}

}  // namespace heatpose_python
