// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file synth/shapes.hpp
/// Procedural triangle meshes made by code (no downloads), in model units (millimetres for
/// the demo object): box, UV sphere, cylinder, torus, transforms and merging, and
/// `demo_object()`, an asymmetric toy drill of LINEMOD size with flat faces, sharp edges and
/// curved parts, on which FPS and CPS pick visibly different keypoints.
/// All faces are counter-clockwise seen from outside (outward normals).
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "heatpose/io/mesh_types.hpp"

namespace heatpose {
namespace synth {

namespace detail {

template <typename Scalar>
struct MeshBuilder {
  std::vector<Eigen::Matrix<Scalar, 3, 1>> vertices;
  std::vector<Eigen::Vector3i> faces;
  int add(const Eigen::Matrix<Scalar, 3, 1>& v) {
    vertices.push_back(v);
    return static_cast<int>(vertices.size()) - 1;
  }
  void quad(int a, int b, int c, int d) {  // a-b-c-d counter-clockwise
    faces.emplace_back(a, b, c);
    faces.emplace_back(a, c, d);
  }
  /// Two triangles per cell of a grid of vertex indices idx[r * cols + c]: rows r in
  /// [0, rows] (or [0, rows) wrapping around with `wrap_rows`), columns always wrapping.
  /// Each cell is quad(r c, r+1 c, r+1 c+1, r c+1), or its reverse winding with `flip`.
  void grid(const std::vector<int>& idx, int rows, int cols, bool wrap_rows, bool flip) {
    const auto at = [&](int r, int c) { return idx[static_cast<std::size_t>(r * cols + c)]; };
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const int r1 = wrap_rows ? (r + 1) % rows : r + 1, c1 = (c + 1) % cols;
        if (flip)
          quad(at(r, c), at(r, c1), at(r1, c1), at(r1, c));
        else
          quad(at(r, c), at(r1, c), at(r1, c1), at(r, c1));
      }
  }
  /// Merges vertices with identical coordinates (shared edges of separately built patches).
  Mesh<Scalar> build() const {
    std::map<std::tuple<Scalar, Scalar, Scalar>, int> index;
    std::vector<int> remap(vertices.size());
    Mesh<Scalar> mesh;
    std::vector<Eigen::Matrix<Scalar, 3, 1>> unique;
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      const auto& v = vertices[i];
      const auto key = std::make_tuple(v.x() + Scalar(0), v.y() + Scalar(0), v.z() + Scalar(0));  // -0 -> +0
      const auto it = index.find(key);
      if (it != index.end()) {
        remap[i] = it->second;
      } else {
        remap[i] = static_cast<int>(unique.size());
        index.emplace(key, remap[i]);
        unique.push_back(v);
      }
    }
    mesh.vertices.resize(3, static_cast<Eigen::Index>(unique.size()));
    for (std::size_t i = 0; i < unique.size(); ++i) mesh.vertices.col(static_cast<Eigen::Index>(i)) = unique[i];
    std::vector<Eigen::Vector3i> kept;
    for (const auto& f : faces) {
      const Eigen::Vector3i g(remap[static_cast<std::size_t>(f[0])], remap[static_cast<std::size_t>(f[1])],
                              remap[static_cast<std::size_t>(f[2])]);
      if (g[0] != g[1] && g[1] != g[2] && g[0] != g[2]) kept.push_back(g);  // drop collapsed pole faces
    }
    mesh.faces.resize(3, static_cast<Eigen::Index>(kept.size()));
    for (std::size_t i = 0; i < kept.size(); ++i) mesh.faces.col(static_cast<Eigen::Index>(i)) = kept[i];
    return mesh;
  }
};

inline int segments_for(double length, double max_edge) {
  return max_edge > 0 ? std::max(1, static_cast<int>(std::ceil(length / max_edge - 1e-9))) : 1;
}

}  // namespace detail

/// An axis-aligned box of edge lengths `size`, centred at the origin; each face is a grid
/// whose cells are at most `max_edge` long (0: one quad per face).
template <typename Scalar>
Mesh<Scalar> box(const Eigen::Matrix<Scalar, 3, 1>& size, double max_edge = 0) {
  detail::MeshBuilder<Scalar> b;
  const Eigen::Matrix<Scalar, 3, 1> half = size / Scalar(2);
  for (int axis = 0; axis < 3; ++axis) {
    const int u_axis = (axis + 1) % 3, v_axis = (axis + 2) % 3;
    const int nu = detail::segments_for(static_cast<double>(size[u_axis]), max_edge);
    const int nv = detail::segments_for(static_cast<double>(size[v_axis]), max_edge);
    for (int sign : {-1, 1}) {
      std::vector<int> grid;
      for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) {
          Eigen::Matrix<Scalar, 3, 1> p;
          p[axis] = Scalar(sign) * half[axis];
          p[u_axis] = -half[u_axis] + size[u_axis] * Scalar(i) / Scalar(nu);
          p[v_axis] = -half[v_axis] + size[v_axis] * Scalar(j) / Scalar(nv);
          grid.push_back(b.add(p));
        }
      for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
          const int a = grid[static_cast<std::size_t>(j * (nu + 1) + i)], c = a + 1;
          const int d = grid[static_cast<std::size_t>((j + 1) * (nu + 1) + i)], e = d + 1;
          // (u, v, axis) is right-handed, so u-then-v is counter-clockwise seen from +axis.
          if (sign > 0)
            b.quad(a, c, e, d);
          else
            b.quad(a, d, e, c);
        }
    }
  }
  return b.build();
}

/// A sphere of `radius` at the origin: `segments` around z, `rings` from pole to pole.
template <typename Scalar>
Mesh<Scalar> uv_sphere(Scalar radius, int segments = 32, int rings = 16) {
  detail::MeshBuilder<Scalar> b;
  segments = std::max(3, segments);
  rings = std::max(2, rings);
  const double pi = 3.14159265358979323846;
  std::vector<int> idx;
  for (int r = 0; r <= rings; ++r) {
    const double theta = pi * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * pi * s / segments;
      const bool pole = r == 0 || r == rings;
      const double st = pole ? 0.0 : std::sin(theta);
      const double ct = r == 0 ? 1.0 : (r == rings ? -1.0 : std::cos(theta));
      idx.push_back(b.add(Eigen::Matrix<Scalar, 3, 1>(static_cast<Scalar>(radius * st * std::cos(phi)),
                                                      static_cast<Scalar>(radius * st * std::sin(phi)),
                                                      static_cast<Scalar>(radius * ct))));
    }
  }
  b.grid(idx, rings, segments, false, false);
  return b.build();
}

/// A closed cylinder of `radius` along z from -height/2 to height/2, `segments` around,
/// `stacks` along the side, flat caps (sharp rim edges).
template <typename Scalar>
Mesh<Scalar> cylinder(Scalar radius, Scalar height, int segments = 32, int stacks = 1) {
  detail::MeshBuilder<Scalar> b;
  segments = std::max(3, segments);
  stacks = std::max(1, stacks);
  const double pi = 3.14159265358979323846;
  std::vector<int> idx;
  for (int k = 0; k <= stacks; ++k)
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * pi * s / segments;
      idx.push_back(b.add(Eigen::Matrix<Scalar, 3, 1>(static_cast<Scalar>(radius * std::cos(phi)),
                                                      static_cast<Scalar>(radius * std::sin(phi)),
                                                      -height / 2 + height * Scalar(k) / Scalar(stacks))));
    }
  b.grid(idx, stacks, segments, false, true);
  const int bottom = b.add(Eigen::Matrix<Scalar, 3, 1>(0, 0, -height / 2));
  const int top = b.add(Eigen::Matrix<Scalar, 3, 1>(0, 0, height / 2));
  for (int s = 0; s < segments; ++s) {
    const int s1 = (s + 1) % segments;
    b.faces.emplace_back(bottom, idx[static_cast<std::size_t>(s1)], idx[static_cast<std::size_t>(s)]);
    b.faces.emplace_back(top, idx[static_cast<std::size_t>(stacks * segments + s)],
                         idx[static_cast<std::size_t>(stacks * segments + s1)]);
  }
  return b.build();
}

/// A torus around the z axis: tube centre at distance `major_radius`, tube `minor_radius`.
template <typename Scalar>
Mesh<Scalar> torus(Scalar major_radius, Scalar minor_radius, int major_segments = 48, int minor_segments = 16) {
  detail::MeshBuilder<Scalar> b;
  major_segments = std::max(3, major_segments);
  minor_segments = std::max(3, minor_segments);
  const double pi = 3.14159265358979323846;
  std::vector<int> idx;
  for (int i = 0; i < major_segments; ++i)
    for (int j = 0; j < minor_segments; ++j) {
      const double u = 2 * pi * i / major_segments, v = 2 * pi * j / minor_segments;
      const double r = static_cast<double>(major_radius) + static_cast<double>(minor_radius) * std::cos(v);
      idx.push_back(
          b.add(Eigen::Matrix<Scalar, 3, 1>(static_cast<Scalar>(r * std::cos(u)), static_cast<Scalar>(r * std::sin(u)),
                                            static_cast<Scalar>(static_cast<double>(minor_radius) * std::sin(v)))));
    }
  b.grid(idx, major_segments, minor_segments, true, false);
  return b.build();
}

/// `mesh` with every vertex mapped to R v + t (normals rotated).
template <typename Scalar>
Mesh<Scalar> transformed(Mesh<Scalar> mesh, const Eigen::Matrix<Scalar, 3, 3>& R,
                         const Eigen::Matrix<Scalar, 3, 1>& t) {
  mesh.vertices = (R * mesh.vertices).colwise() + t;
  if (mesh.has_normals()) mesh.normals = R * mesh.normals;
  return mesh;
}

/// Vertices and faces of `a` followed by those of `b` (attributes are dropped).
template <typename Scalar>
Mesh<Scalar> merged(const Mesh<Scalar>& a, const Mesh<Scalar>& b) {
  Mesh<Scalar> m;
  m.vertices.resize(3, a.vertices.cols() + b.vertices.cols());
  m.vertices << a.vertices, b.vertices;
  m.faces.resize(3, a.faces.cols() + b.faces.cols());
  m.faces << a.faces, (b.faces.array() + static_cast<int>(a.vertices.cols())).matrix();
  return m;
}

/// A toy cordless drill in millimetres, about 230 mm across, centred on its bounding box:
/// a box housing and battery and a tilted box handle (flat faces, sharp edges), a
/// cylindrical chuck and bit (curved, with rims), a spherical knob and a switch on one side
/// only (no mirror symmetry). x points along the bit, z up.
template <typename Scalar>
Mesh<Scalar> demo_object() {
  using V = Eigen::Matrix<Scalar, 3, 1>;
  using M = Eigen::Matrix<Scalar, 3, 3>;
  const M I = M::Identity();
  const M to_x = Eigen::AngleAxis<Scalar>(Scalar(1.5707963267948966), V::UnitY()).toRotationMatrix();
  const M tilt = Eigen::AngleAxis<Scalar>(Scalar(-0.26), V::UnitY()).toRotationMatrix();
  Mesh<Scalar> m = transformed(box<Scalar>(V(130, 50, 60), 6.0), I, V(0, 0, 40));
  m = merged(m, transformed(cylinder<Scalar>(Scalar(16), Scalar(36), 40, 6), to_x, V(83, 0, 40)));
  m = merged(m, transformed(cylinder<Scalar>(Scalar(5), Scalar(30), 20, 6), to_x, V(116, 0, 40)));
  m = merged(m, transformed(box<Scalar>(V(38, 44, 95), 6.0), tilt, V(-28, 0, -30)));
  m = merged(m, transformed(box<Scalar>(V(70, 62, 24), 6.0), I, V(-40, 0, -86)));
  m = merged(m, transformed(uv_sphere<Scalar>(Scalar(11), 24, 12), I, V(-45, 27, 62)));
  m = merged(m, transformed(box<Scalar>(V(16, 10, 12), 4.0), I, V(25, 29, 52)));
  m = merged(
      m, transformed(torus<Scalar>(Scalar(10), Scalar(3.5), 32, 10),
                     Eigen::AngleAxis<Scalar>(Scalar(1.5707963267948966), V::UnitX()).toRotationMatrix(), V(2, 0, -2)));
  const V centre = (m.vertices.rowwise().minCoeff() + m.vertices.rowwise().maxCoeff()) / Scalar(2);
  m.vertices.colwise() -= centre;
  return m;
}

}  // namespace synth
}  // namespace heatpose
