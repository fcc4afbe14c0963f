// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file io/mesh_types.hpp
/// `Mesh<Scalar>`: a triangle mesh in the object frame, in the file's units (LINEMOD/BOP
/// models: millimetres), and the options shared by the PLY and OBJ readers.
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace heatpose {

/// A triangle mesh. `faces` holds vertex (column) indices of `vertices`, counter-clockwise
/// as stored in the file; polygons are fan-triangulated on reading. The optional per-vertex
/// attributes are either empty (0 columns) or have one column per vertex.
template <typename Scalar>
struct Mesh {
  using Matrix3X = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;
  using Matrix2X = Eigen::Matrix<Scalar, 2, Eigen::Dynamic>;

  Matrix3X vertices;                            ///< 3xN positions
  Eigen::Matrix<int, 3, Eigen::Dynamic> faces;  ///< 3xF triangles
  Matrix3X normals;                             ///< 3xN or empty (nx, ny, nz)
  Matrix3X colors;                              ///< 3xN RGB in [0, 1] or empty
  Matrix2X uvs;                                 ///< 2xN texture coordinates or empty

  Eigen::Index num_vertices() const { return vertices.cols(); }
  Eigen::Index num_faces() const { return faces.cols(); }
  bool has_normals() const { return normals.cols() > 0; }
  bool has_colors() const { return colors.cols() > 0; }
  bool has_uvs() const { return uvs.cols() > 0; }
};

using MeshF = Mesh<float>;
using MeshD = Mesh<double>;

/// What to read besides positions and faces. Attributes not asked for are skipped (no
/// memory is spent on them); asked-for attributes the file lacks stay empty.
struct MeshReadOptions {
  bool read_normals = false;
  bool read_colors = false;
  bool read_uvs = false;
  /// Reject files whose vertex coordinates are NaN or infinite (a ParseError naming the
  /// vertex). Off only for tools that want to inspect broken files.
  bool require_finite = true;

  static MeshReadOptions all() {
    MeshReadOptions o;
    o.read_normals = o.read_colors = o.read_uvs = true;
    return o;
  }
};

}  // namespace heatpose
