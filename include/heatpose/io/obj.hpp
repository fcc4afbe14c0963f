// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file io/obj.hpp
/// Wavefront OBJ reading (YCB models and most CAD exports).
///
/// Understood: `v x y z [w]` and `v x y z r g b` (colours in [0, 1]); `vn`, `vt`; `f` with
/// corners `v`, `v/vt`, `v//vn`, `v/vt/vn`, 1-based or negative (relative: -1 is the last
/// vertex defined so far) indices, polygons fan-triangulated (v0, v_i, v_i+1). `o`, `g`,
/// `s`, `usemtl`, `mtllib`, `l`, `p` and other statements are ignored; `#` starts a comment.
/// OBJ indexes normals and texture coordinates per face corner; on request they are copied
/// to the corner's vertex (the last corner referencing a vertex wins; unreferenced vertices
/// get zeros). Malformed input gives a ParseError naming the file, the line and the problem.
#pragma once

#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/io/detail/common.hpp"
#include "heatpose/io/mesh_types.hpp"

namespace heatpose {

namespace detail {

/// Resolves an OBJ index (1-based, or negative relative to `count`) to 0-based; -1 if invalid.
HEATPOSE_COMPILE_ON_USE
std::int64_t resolve_obj_index(std::int64_t index, std::int64_t count) {
  if (index > 0) return index - 1;
  if (index < 0 && index >= -count) return count + index;  // no negation: -INT64_MIN overflows
  return -1;
}

}  // namespace detail

/// Parses an OBJ file held in memory; `name` is used in error messages.
template <typename Scalar = double>
Expected<Mesh<Scalar>> read_obj_from_buffer(const char* data, std::size_t size, const std::string& name = "<buffer>",
                                            const MeshReadOptions& options = MeshReadOptions()) {
  if (size == 0) return Error{ErrorCode::ParseError, name + ": empty file"};
  std::vector<double> positions, colors, texcoords, normals;
  std::vector<std::int64_t> triangles, tri_uv, tri_normal;  // per triangle corner, -1 = none
  bool any_color = false;
  std::vector<std::string_view> tokens;
  std::size_t pos = 0, line_number = 0;
  // A UTF-8 byte-order mark (editors on Windows write one) is not part of the first line.
  if (size >= 3 && static_cast<unsigned char>(data[0]) == 0xEF && static_cast<unsigned char>(data[1]) == 0xBB &&
      static_cast<unsigned char>(data[2]) == 0xBF)
    pos = 3;
  auto fail = [&](const std::string& what) {
    return Error{ErrorCode::ParseError, name + ": line " + std::to_string(line_number) + ": " + what};
  };
  struct Corner {
    std::int64_t v, vt, vn;
  };
  std::vector<Corner> corners;
  while (pos < size) {
    const void* nl = std::memchr(data + pos, '\n', size - pos);
    const std::size_t line_end = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - data) : size;
    std::string_view line(data + pos, line_end - pos);
    pos = nl ? line_end + 1 : size;
    ++line_number;
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    detail::split_tokens(line, tokens);
    if (tokens.empty()) continue;
    const std::string_view key = tokens[0];
    if (key == "v") {
      const std::size_t n = tokens.size() - 1;
      if (n != 3 && n != 4 && n != 6 && n != 7) return fail("'v' needs 3 coordinates (+ w or r g b)");
      double value[7] = {0, 0, 0, 0, 0, 0, 0};
      for (std::size_t i = 0; i < n; ++i)
        if (!detail::parse_double(tokens[i + 1], value[i]))
          return fail("non-numeric token '" + std::string(tokens[i + 1].substr(0, 32)) + "'");
      // Finite in Scalar, not only in double: 1e300 read as float is inf.
      if (options.require_finite &&
          !(std::isfinite(static_cast<Scalar>(value[0])) && std::isfinite(static_cast<Scalar>(value[1])) &&
            std::isfinite(static_cast<Scalar>(value[2]))))
        return fail("non-finite vertex coordinate (in the requested precision)");
      positions.insert(positions.end(), value, value + 3);
      if (n >= 6) {
        if (!any_color) colors.assign(positions.size() - 3, 0.0);
        any_color = true;
        colors.insert(colors.end(), value + 3, value + 6);
      } else if (any_color) {
        colors.insert(colors.end(), 3, 0.0);
      }
    } else if (key == "vt" || key == "vn") {
      const bool is_uv = key == "vt";
      const std::size_t n = tokens.size() - 1;
      if (is_uv ? (n < 1 || n > 3) : n != 3) return fail(std::string("malformed '") + std::string(key) + "' line");
      double value[3] = {0, 0, 0};
      for (std::size_t i = 0; i < n; ++i)
        if (!detail::parse_double(tokens[i + 1], value[i]))
          return fail("non-numeric token '" + std::string(tokens[i + 1].substr(0, 32)) + "'");
      if (is_uv)
        texcoords.insert(texcoords.end(), value, value + 2);
      else
        normals.insert(normals.end(), value, value + 3);
    } else if (key == "f") {
      if (tokens.size() < 4) return fail("a face needs at least 3 vertices");
      corners.clear();
      const auto nv = static_cast<std::int64_t>(positions.size() / 3);
      const auto nt = static_cast<std::int64_t>(texcoords.size() / 2);
      const auto nn = static_cast<std::int64_t>(normals.size() / 3);
      for (std::size_t i = 1; i < tokens.size(); ++i) {
        const std::string_view corner = tokens[i];
        std::string_view parts[3];
        std::size_t part = 0, start = 0;
        for (std::size_t c = 0; c <= corner.size(); ++c) {
          if (c == corner.size() || corner[c] == '/') {
            if (part >= 3) return fail("malformed face corner '" + std::string(corner.substr(0, 32)) + "'");
            parts[part++] = corner.substr(start, c - start);
            start = c + 1;
          }
        }
        Corner resolved{-1, -1, -1};
        std::int64_t raw = 0;
        if (!detail::parse_int64(parts[0], raw))
          return fail("malformed face corner '" + std::string(corner.substr(0, 32)) + "'");
        resolved.v = detail::resolve_obj_index(raw, nv);
        // Positive indices may only be checked once all vertices are known.
        if (resolved.v < 0 || (raw < 0 && resolved.v >= nv))
          return fail("vertex index " + std::to_string(raw) + " out of range");
        if (part >= 2 && !parts[1].empty()) {
          if (!detail::parse_int64(parts[1], raw) || (resolved.vt = detail::resolve_obj_index(raw, nt)) < 0 ||
              resolved.vt >= nt)
            return fail("texture index in '" + std::string(corner.substr(0, 32)) + "' is invalid or out of range");
        }
        if (part == 3) {
          if (!detail::parse_int64(parts[2], raw) || (resolved.vn = detail::resolve_obj_index(raw, nn)) < 0 ||
              resolved.vn >= nn)
            return fail("normal index in '" + std::string(corner.substr(0, 32)) + "' is invalid or out of range");
        }
        corners.push_back(resolved);
      }
      for (std::size_t i = 2; i < corners.size(); ++i) {
        for (const Corner* c : {&corners[0], &corners[i - 1], &corners[i]}) {
          triangles.push_back(c->v);
          tri_uv.push_back(c->vt);
          tri_normal.push_back(c->vn);
        }
      }
    }
    // Everything else (o, g, s, usemtl, mtllib, l, p, vp, ...) carries nothing we need.
  }
  const auto num_vertices = static_cast<Eigen::Index>(positions.size() / 3);
  if (num_vertices == 0) return Error{ErrorCode::ParseError, name + ": no vertices ('v' lines)"};
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    if (triangles[i] >= num_vertices || triangles[i] > INT_MAX) {
      return Error{ErrorCode::ParseError, name + ": a face references vertex " + std::to_string(triangles[i] + 1) +
                                              " but the file has " + std::to_string(num_vertices) + " vertices"};
    }
  }
  Mesh<Scalar> mesh;
  mesh.vertices = Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>>(positions.data(), 3, num_vertices)
                      .template cast<Scalar>();
  const auto num_triangles = static_cast<Eigen::Index>(triangles.size() / 3);
  mesh.faces.resize(3, num_triangles);
  for (Eigen::Index f = 0; f < num_triangles; ++f)
    for (int r = 0; r < 3; ++r) mesh.faces(r, f) = static_cast<int>(triangles[static_cast<std::size_t>(3 * f + r)]);
  if (options.read_colors && any_color)
    mesh.colors = Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>>(colors.data(), 3, num_vertices)
                      .template cast<Scalar>();
  auto scatter = [&](const std::vector<std::int64_t>& refs, const std::vector<double>& table, int dim, auto& target) {
    bool any = false;
    for (std::int64_t r : refs) any = any || r >= 0;
    if (!any) return;
    target.setZero(dim, num_vertices);
    for (std::size_t c = 0; c < triangles.size(); ++c) {
      if (refs[c] < 0) continue;
      for (int r = 0; r < dim; ++r)
        target(r, static_cast<Eigen::Index>(triangles[c])) =
            static_cast<Scalar>(table[static_cast<std::size_t>(refs[c]) * static_cast<std::size_t>(dim == 2 ? 2 : 3) +
                                      static_cast<std::size_t>(r)]);
    }
  };
  if (options.read_normals) scatter(tri_normal, normals, 3, mesh.normals);
  if (options.read_uvs) scatter(tri_uv, texcoords, 2, mesh.uvs);
  return mesh;
}

/// Reads an OBJ file (see the file comment for what is supported).
template <typename Scalar = double>
Expected<Mesh<Scalar>> read_obj(const std::string& path, const MeshReadOptions& options = MeshReadOptions()) {
  return detail::read_and_parse(path, [&options](const char* data, std::size_t size, const std::string& name) {
    return read_obj_from_buffer<Scalar>(data, size, name, options);
  });
}

}  // namespace heatpose
