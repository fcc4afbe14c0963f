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
namespace obj {

/// Resolves an OBJ index (1-based, or negative relative to `count`) to 0-based; -1 if invalid.
HEATPOSE_COMPILE_ON_USE
std::int64_t resolve_index(std::int64_t index, std::int64_t count) {
  if (index > 0) return index - 1;
  if (index < 0 && index >= -count) return count + index;  // no negation: -INT64_MIN overflows
  return -1;
}

/// What the lines read so far hold; triangles and their uv / normal references per corner.
struct Tables {
  std::vector<double> positions, colors, texcoords, normals;
  std::vector<std::int64_t> triangles, tri_uv, tri_normal;  // per triangle corner, -1 = none
  bool any_color = false;
};

struct Corner {
  std::int64_t v, vt, vn;
};

/// The text of a token in an error message (at most 32 characters).
inline std::string shown(std::string_view token) { return std::string(token.substr(0, 32)); }

/// A 'v' line: x y z [w | r g b [a]]. Returns the error, empty when the line is good.
template <typename Scalar>
std::string read_vertex(const std::vector<std::string_view>& tokens, bool require_finite, Tables& t) {
  const std::size_t n = tokens.size() - 1;
  if (n != 3 && n != 4 && n != 6 && n != 7) return "'v' needs 3 coordinates (+ w or r g b)";
  double value[7] = {0, 0, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < n; ++i)
    if (!detail::parse_double(tokens[i + 1], value[i])) return "non-numeric token '" + shown(tokens[i + 1]) + "'";
  // Finite in Scalar, not only in double: 1e300 read as float is inf.
  if (require_finite && !(std::isfinite(static_cast<Scalar>(value[0])) &&
                          std::isfinite(static_cast<Scalar>(value[1])) && std::isfinite(static_cast<Scalar>(value[2]))))
    return "non-finite vertex coordinate (in the requested precision)";
  t.positions.insert(t.positions.end(), value, value + 3);
  if (n >= 6) {
    if (!t.any_color) t.colors.assign(t.positions.size() - 3, 0.0);
    t.any_color = true;
    t.colors.insert(t.colors.end(), value + 3, value + 6);
  } else if (t.any_color) {
    t.colors.insert(t.colors.end(), 3, 0.0);
  }
  return {};
}

/// A 'vt' (u [v [w]]) or 'vn' (x y z) line.
HEATPOSE_COMPILE_ON_USE
std::string read_attribute(const std::vector<std::string_view>& tokens, Tables& t) {
  const bool is_uv = tokens[0] == "vt";
  const std::size_t n = tokens.size() - 1;
  if (is_uv ? (n < 1 || n > 3) : n != 3) return "malformed '" + std::string(tokens[0]) + "' line";
  double value[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i)
    if (!detail::parse_double(tokens[i + 1], value[i])) return "non-numeric token '" + shown(tokens[i + 1]) + "'";
  if (is_uv)
    t.texcoords.insert(t.texcoords.end(), value, value + 2);
  else
    t.normals.insert(t.normals.end(), value, value + 3);
  return {};
}

/// One face corner v[/vt[/vn]] against the counts read so far.
HEATPOSE_COMPILE_ON_USE
std::string read_corner(std::string_view corner, const Tables& t, Corner& out) {
  const auto nv = static_cast<std::int64_t>(t.positions.size() / 3);
  const auto nt = static_cast<std::int64_t>(t.texcoords.size() / 2);
  const auto nn = static_cast<std::int64_t>(t.normals.size() / 3);
  std::string_view parts[3];
  std::size_t part = 0, start = 0;
  for (std::size_t c = 0; c <= corner.size(); ++c) {
    if (c == corner.size() || corner[c] == '/') {
      if (part >= 3) return "malformed face corner '" + shown(corner) + "'";
      parts[part++] = corner.substr(start, c - start);
      start = c + 1;
    }
  }
  out = Corner{-1, -1, -1};
  std::int64_t raw = 0;
  if (!detail::parse_int64(parts[0], raw)) return "malformed face corner '" + shown(corner) + "'";
  out.v = resolve_index(raw, nv);
  // Positive indices may only be checked once all vertices are known.
  if (out.v < 0 || (raw < 0 && out.v >= nv)) return "vertex index " + std::to_string(raw) + " out of range";
  if (part >= 2 && !parts[1].empty() &&
      (!detail::parse_int64(parts[1], raw) || (out.vt = resolve_index(raw, nt)) < 0 || out.vt >= nt))
    return "texture index in '" + shown(corner) + "' is invalid or out of range";
  if (part == 3 && (!detail::parse_int64(parts[2], raw) || (out.vn = resolve_index(raw, nn)) < 0 || out.vn >= nn))
    return "normal index in '" + shown(corner) + "' is invalid or out of range";
  return {};
}

/// An 'f' line, fanned into triangles (0, i - 1, i).
HEATPOSE_COMPILE_ON_USE
std::string read_face(const std::vector<std::string_view>& tokens, std::vector<Corner>& corners, Tables& t) {
  if (tokens.size() < 4) return "a face needs at least 3 vertices";
  corners.resize(tokens.size() - 1);
  for (std::size_t i = 1; i < tokens.size(); ++i)
    if (std::string error = read_corner(tokens[i], t, corners[i - 1]); !error.empty()) return error;
  for (std::size_t i = 2; i < corners.size(); ++i) {
    for (const Corner* c : {&corners[0], &corners[i - 1], &corners[i]}) {
      t.triangles.push_back(c->v);
      t.tri_uv.push_back(c->vt);
      t.tri_normal.push_back(c->vn);
    }
  }
  return {};
}

/// Per-corner attributes (`refs` into `table`, rows of `dim`) written to their vertices'
/// columns of `target` (left empty when no corner has one).
template <typename Scalar, typename Target>
void scatter(const Tables& t, const std::vector<std::int64_t>& refs, const std::vector<double>& table, int dim,
             Eigen::Index num_vertices, Target& target) {
  bool any = false;
  for (std::int64_t r : refs) any = any || r >= 0;
  if (!any) return;
  target.setZero(dim, num_vertices);
  for (std::size_t c = 0; c < t.triangles.size(); ++c) {
    if (refs[c] < 0) continue;
    for (int r = 0; r < dim; ++r)
      target(r, static_cast<Eigen::Index>(t.triangles[c])) = static_cast<Scalar>(
          table[static_cast<std::size_t>(refs[c]) * static_cast<std::size_t>(dim) + static_cast<std::size_t>(r)]);
  }
}

/// The mesh of everything read: vertices, faces (every reference checked), colours, normals, uvs.
template <typename Scalar>
Expected<Mesh<Scalar>> assemble(const Tables& t, const std::string& name, const MeshReadOptions& options) {
  const auto num_vertices = static_cast<Eigen::Index>(t.positions.size() / 3);
  if (num_vertices == 0) return Error{ErrorCode::ParseError, name + ": no vertices ('v' lines)"};
  for (const std::int64_t v : t.triangles)
    if (v >= num_vertices || v > INT_MAX)
      return Error{ErrorCode::ParseError, name + ": a face references vertex " + std::to_string(v + 1) +
                                              " but the file has " + std::to_string(num_vertices) + " vertices"};
  Mesh<Scalar> mesh;
  mesh.vertices = Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>>(t.positions.data(), 3, num_vertices)
                      .template cast<Scalar>();
  const auto num_triangles = static_cast<Eigen::Index>(t.triangles.size() / 3);
  mesh.faces.resize(3, num_triangles);
  for (Eigen::Index f = 0; f < num_triangles; ++f)
    for (int r = 0; r < 3; ++r) mesh.faces(r, f) = static_cast<int>(t.triangles[static_cast<std::size_t>(3 * f + r)]);
  if (options.read_colors && t.any_color)
    mesh.colors = Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>>(t.colors.data(), 3, num_vertices)
                      .template cast<Scalar>();
  if (options.read_normals) scatter<Scalar>(t, t.tri_normal, t.normals, 3, num_vertices, mesh.normals);
  if (options.read_uvs) scatter<Scalar>(t, t.tri_uv, t.texcoords, 2, num_vertices, mesh.uvs);
  return mesh;
}

}  // namespace obj
}  // namespace detail

/// Parses an OBJ file held in memory; `name` is used in error messages.
template <typename Scalar = double>
Expected<Mesh<Scalar>> read_obj_from_buffer(const char* data, std::size_t size, const std::string& name = "<buffer>",
                                            const MeshReadOptions& options = MeshReadOptions()) {
  if (size == 0) return Error{ErrorCode::ParseError, name + ": empty file"};
  detail::obj::Tables tables;
  std::vector<detail::obj::Corner> corners;
  std::vector<std::string_view> tokens;
  std::size_t pos = 0, line_number = 0;
  // A UTF-8 byte-order mark (editors on Windows write one) is not part of the first line.
  if (size >= 3 && static_cast<unsigned char>(data[0]) == 0xEF && static_cast<unsigned char>(data[1]) == 0xBB &&
      static_cast<unsigned char>(data[2]) == 0xBF)
    pos = 3;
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
    std::string error;
    if (key == "v")
      error = detail::obj::read_vertex<Scalar>(tokens, options.require_finite, tables);
    else if (key == "vt" || key == "vn")
      error = detail::obj::read_attribute(tokens, tables);
    else if (key == "f")
      error = detail::obj::read_face(tokens, corners, tables);
    // Everything else (o, g, s, usemtl, mtllib, l, p, vp, ...) carries nothing we need.
    if (!error.empty())
      return Error{ErrorCode::ParseError, name + ": line " + std::to_string(line_number) + ": " + error};
  }
  return detail::obj::assemble<Scalar>(tables, name, options);
}

/// Reads an OBJ file (see the file comment for what is supported).
template <typename Scalar = double>
Expected<Mesh<Scalar>> read_obj(const std::string& path, const MeshReadOptions& options = MeshReadOptions()) {
  return detail::read_and_parse(path, [&options](const char* data, std::size_t size, const std::string& name) {
    return read_obj_from_buffer<Scalar>(data, size, name, options);
  });
}

}  // namespace heatpose
