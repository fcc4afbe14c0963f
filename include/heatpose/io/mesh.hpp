// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file io/mesh.hpp
/// `read_mesh`: reads a PLY or OBJ model, chosen by the file extension (case-insensitive),
/// into `Mesh<Scalar>` (vertices 3xN, faces 3xF, in the file's units). Also pulls in
/// `read_ply`, `read_obj` and `write_ply`.
///
///   auto mesh = heatpose::read_mesh("obj_000001.ply");   // Mesh<double>, millimetres
///   if (!mesh) std::cerr << mesh.error().message << "\n";
#pragma once

#include <string>

#include "heatpose/config.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/io/detail/common.hpp"
#include "heatpose/io/mesh_types.hpp"
#include "heatpose/io/obj.hpp"
#include "heatpose/io/ply.hpp"

namespace heatpose {

/// Reads `path` as PLY (".ply") or OBJ (".obj"); any other extension is Unsupported.
template <typename Scalar = double>
Expected<Mesh<Scalar>> read_mesh(const std::string& path, const MeshReadOptions& options = MeshReadOptions()) {
  const std::string ext = detail::lower_extension(path);
  if (ext == ".ply") return read_ply<Scalar>(path, options);
  if (ext == ".obj") return read_obj<Scalar>(path, options);
  return Error{ErrorCode::Unsupported, path + ": unknown mesh extension '" + ext + "' (expected .ply or .obj)"};
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_MESH_IO(EXTERN, S)                                                        \
  EXTERN template Expected<Mesh<S>> read_mesh(const std::string&, const MeshReadOptions&);             \
  EXTERN template Expected<Mesh<S>> read_ply(const std::string&, const MeshReadOptions&);              \
  EXTERN template Expected<Mesh<S>> read_ply_from_buffer(const char*, std::size_t, const std::string&, \
                                                         const MeshReadOptions&);                      \
  EXTERN template Expected<Mesh<S>> read_obj(const std::string&, const MeshReadOptions&);              \
  EXTERN template Expected<Mesh<S>> read_obj_from_buffer(const char*, std::size_t, const std::string&, \
                                                         const MeshReadOptions&);                      \
  EXTERN template Expected<std::string> write_ply_to_buffer(const Mesh<S>&, PlyFormat);                \
  EXTERN template Status write_ply(const std::string&, const Mesh<S>&, PlyFormat);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_MESH_IO(extern, float)
HEATPOSE_INSTANTIATE_MESH_IO(extern, double)
#endif

}  // namespace heatpose
