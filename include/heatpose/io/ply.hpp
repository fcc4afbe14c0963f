// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file io/ply.hpp
/// PLY (Stanford polygon file) reading and writing: the format of LINEMOD / BOP models.
///
/// Reading: ascii, binary_little_endian and binary_big_endian; properties in any order and
/// of any scalar type under both spellings (char/int8, uchar/uint8, short/int16,
/// ushort/uint16, int/int32, uint/uint32, float/float32, double/float64); x, y, z required;
/// nx/ny/nz, red/green/blue (integer types are divided by 255) and u/v (also s/t,
/// texture_u/texture_v) read when MeshReadOptions asks; faces from the `vertex_indices`
/// (or `vertex_index`) list of any count and index type, polygons fan-triangulated
/// (v0, v_i, v_i+1); comment / obj_info lines, CRLF line ends, and other elements with
/// their list properties skipped. Every malformed input gives a ParseError whose message
/// starts with the file (or buffer) name and says what is wrong.
///
/// Writing: ascii or binary (either byte order), float properties for MeshF and double for
/// MeshD, shortest round-trip decimals in ascii, so read_ply(write_ply(mesh)) gives back the
/// same vertices, faces, normals and uvs bit for bit; colours are stored as uchar, exact
/// for values k/255.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/expected.hpp"
#include "heatpose/io/detail/common.hpp"
#include "heatpose/io/detail/ply_parse.hpp"
#include "heatpose/io/mesh_types.hpp"

namespace heatpose {

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

/// Parses a PLY file held in memory; `name` is used in error messages.
template <typename Scalar = double>
Expected<Mesh<Scalar>> read_ply_from_buffer(const char* data, std::size_t size, const std::string& name = "<buffer>",
                                            const MeshReadOptions& options = MeshReadOptions()) {
  if (size == 0) return detail::ply::error(name, "empty file");
  auto header = detail::ply::parse_header(data, size, name);
  if (!header) return header.error();
  Mesh<Scalar> mesh;
  const char* body = data + header->body_offset;
  const std::size_t body_size = size - header->body_offset;
  Status status;
  if (header->encoding == detail::ply::PlyEncoding::Ascii) {
    std::size_t header_lines = 0;
    for (std::size_t i = 0; i < header->body_offset; ++i) header_lines += data[i] == '\n';
    detail::ply::PlyAsciiCursor cursor(body, body_size, header_lines + 1);
    status = detail::ply::decode_body(*header, cursor, true, options, name, mesh);
  } else {
    const bool file_little = header->encoding == detail::ply::PlyEncoding::BinaryLittleEndian;
    detail::ply::PlyBinaryCursor cursor(body, body_size, file_little != detail::host_is_little_endian());
    status = detail::ply::decode_body(*header, cursor, false, options, name, mesh);
  }
  if (!status) return status.error();
  return mesh;
}

/// Reads a PLY file (see the file comment for what is supported).
template <typename Scalar = double>
Expected<Mesh<Scalar>> read_ply(const std::string& path, const MeshReadOptions& options = MeshReadOptions()) {
  return detail::read_and_parse(path, [&options](const char* data, std::size_t size, const std::string& name) {
    return read_ply_from_buffer<Scalar>(data, size, name, options);
  });
}

namespace detail {

template <typename T>
void append_binary(std::string& out, T value, bool swap) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (swap) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

}  // namespace detail

/// Encodes `mesh` as PLY text/bytes. Fails (InvalidArgument) if a face index is out of range
/// or an attribute's column count differs from the vertex count.
template <typename Scalar>
Expected<std::string> write_ply_to_buffer(const Mesh<Scalar>& mesh, PlyFormat format = PlyFormat::BinaryLittleEndian) {
  const Eigen::Index n = mesh.vertices.cols();
  auto attribute_ok = [n](Eigen::Index cols) { return cols == 0 || cols == n; };
  if (!attribute_ok(mesh.normals.cols()) || !attribute_ok(mesh.colors.cols()) || !attribute_ok(mesh.uvs.cols())) {
    return Error{ErrorCode::InvalidArgument,
                 "write_ply: normals/colors/uvs must be empty or have one column per vertex"};
  }
  if (mesh.faces.size() > 0 && (mesh.faces.minCoeff() < 0 || mesh.faces.maxCoeff() >= n)) {
    return Error{ErrorCode::InvalidArgument, "write_ply: a face index is out of range"};
  }
  const bool ascii = format == PlyFormat::Ascii;
  const bool swap = !ascii && ((format == PlyFormat::BinaryLittleEndian) != detail::host_is_little_endian());
  const char* type = sizeof(Scalar) == sizeof(float) ? "float" : "double";
  std::string out = "ply\nformat ";
  out += ascii ? "ascii" : (format == PlyFormat::BinaryLittleEndian ? "binary_little_endian" : "binary_big_endian");
  out += " 1.0\ncomment written by heatpose\nelement vertex " + std::to_string(n) + "\n";
  for (const char* axis : {"x", "y", "z"}) out += std::string("property ") + type + " " + axis + "\n";
  if (mesh.has_normals())
    for (const char* axis : {"nx", "ny", "nz"}) out += std::string("property ") + type + " " + axis + "\n";
  if (mesh.has_colors())
    for (const char* c : {"red", "green", "blue"}) out += std::string("property uchar ") + c + "\n";
  if (mesh.has_uvs())
    for (const char* c : {"u", "v"}) out += std::string("property ") + type + " " + c + "\n";
  out += "element face " + std::to_string(mesh.faces.cols()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + static_cast<std::size_t>(n) * (ascii ? 96 : 64) +
              static_cast<std::size_t>(mesh.faces.cols()) * (ascii ? 40 : 13));
  auto put_scalar = [&](Scalar v, bool last) {
    if (ascii) {
      detail::append_number(out, v);
      out += last ? '\n' : ' ';
    } else {
      detail::append_binary(out, v, swap);
    }
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool more = mesh.has_normals() || mesh.has_colors() || mesh.has_uvs();
    put_scalar(mesh.vertices(0, i), false);
    put_scalar(mesh.vertices(1, i), false);
    put_scalar(mesh.vertices(2, i), !more);
    if (mesh.has_normals()) {
      const bool tail = !mesh.has_colors() && !mesh.has_uvs();
      for (int r = 0; r < 3; ++r) put_scalar(mesh.normals(r, i), tail && r == 2);
    }
    if (mesh.has_colors()) {
      for (int r = 0; r < 3; ++r) {
        const Scalar c = std::min(Scalar(1), std::max(Scalar(0), mesh.colors(r, i)));
        const auto byte = static_cast<unsigned char>(std::lround(static_cast<double>(c) * 255.0));
        if (ascii) {
          detail::append_number(out, static_cast<int>(byte));
          out += (r == 2 && !mesh.has_uvs()) ? '\n' : ' ';
        } else {
          out += static_cast<char>(byte);
        }
      }
    }
    if (mesh.has_uvs())
      for (int r = 0; r < 2; ++r) put_scalar(mesh.uvs(r, i), r == 1);
  }
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    if (ascii) {
      out += "3";
      for (int r = 0; r < 3; ++r) {
        out += ' ';
        detail::append_number(out, mesh.faces(r, f));
      }
      out += '\n';
    } else {
      out += static_cast<char>(3);
      for (int r = 0; r < 3; ++r) detail::append_binary(out, static_cast<std::int32_t>(mesh.faces(r, f)), swap);
    }
  }
  return out;
}

/// Writes `mesh` to `path` (binary little endian by default).
template <typename Scalar>
Status write_ply(const std::string& path, const Mesh<Scalar>& mesh, PlyFormat format = PlyFormat::BinaryLittleEndian) {
  auto bytes = write_ply_to_buffer(mesh, format);
  if (!bytes) return Status(ErrorCode::InvalidArgument, path + ": " + bytes.error().message);
  return detail::write_file_bytes(path, *bytes);
}

}  // namespace heatpose
