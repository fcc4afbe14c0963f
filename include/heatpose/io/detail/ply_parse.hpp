// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file io/detail/ply_parse.hpp
/// Internals of the PLY reader: header parsing and the ascii / binary body decoders.
///
/// Allocation policy: before an element is decoded, its declared count is checked against
/// the bytes left in the buffer (each item needs at least its fixed-size bytes in binary,
/// two bytes per property in ascii), so a lying header ("element vertex 1000000000000")
/// fails instead of allocating.
#pragma once

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/detail/huge_pages.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/io/detail/common.hpp"
#include "heatpose/io/mesh_types.hpp"

namespace heatpose {
namespace detail {
namespace ply {

enum class PlyType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64, Invalid };
enum class PlyEncoding { Ascii, BinaryLittleEndian, BinaryBigEndian };

inline PlyType type_from_name(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::Int8;
  if (name == "uchar" || name == "uint8") return PlyType::UInt8;
  if (name == "short" || name == "int16") return PlyType::Int16;
  if (name == "ushort" || name == "uint16") return PlyType::UInt16;
  if (name == "int" || name == "int32") return PlyType::Int32;
  if (name == "uint" || name == "uint32") return PlyType::UInt32;
  if (name == "float" || name == "float32") return PlyType::Float32;
  if (name == "double" || name == "float64") return PlyType::Float64;
  return PlyType::Invalid;
}

inline std::size_t type_size(PlyType type) {
  switch (type) {
    case PlyType::Int8:
    case PlyType::UInt8: return 1;
    case PlyType::Int16:
    case PlyType::UInt16: return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
    case PlyType::Invalid: return 0;
  }
  return 0;
}

inline bool type_is_integral(PlyType type) { return type != PlyType::Float32 && type != PlyType::Float64; }

/// Where a decoded vertex property goes.
enum class PlySlot : std::uint8_t { None, X, Y, Z, NX, NY, NZ, Red, Green, Blue, U, V, FaceIndices };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Invalid;
  bool is_list = false;
  PlyType count_type = PlyType::Invalid;
  PlySlot slot = PlySlot::None;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::Ascii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;
};

inline Error error(const std::string& name, const std::string& what) {
  return Error{ErrorCode::ParseError, name + ": " + what};
}

inline PlySlot vertex_slot(std::string_view n) {
  if (n == "x") return PlySlot::X;
  if (n == "y") return PlySlot::Y;
  if (n == "z") return PlySlot::Z;
  if (n == "nx") return PlySlot::NX;
  if (n == "ny") return PlySlot::NY;
  if (n == "nz") return PlySlot::NZ;
  if (n == "red" || n == "r" || n == "diffuse_red") return PlySlot::Red;
  if (n == "green" || n == "g" || n == "diffuse_green") return PlySlot::Green;
  if (n == "blue" || n == "b" || n == "diffuse_blue") return PlySlot::Blue;
  if (n == "u" || n == "s" || n == "texture_u" || n == "texture_s") return PlySlot::U;
  if (n == "v" || n == "t" || n == "texture_v" || n == "texture_t") return PlySlot::V;
  return PlySlot::None;
}

/// A 'format' line: the encoding and version 1.0. Returns the error, empty when good.
HEATPOSE_COMPILE_ON_USE
std::string read_format(const std::vector<std::string_view>& tokens, PlyHeader& header) {
  if (tokens.size() != 3) return "malformed 'format' line";
  if (tokens[1] == "ascii")
    header.encoding = PlyEncoding::Ascii;
  else if (tokens[1] == "binary_little_endian")
    header.encoding = PlyEncoding::BinaryLittleEndian;
  else if (tokens[1] == "binary_big_endian")
    header.encoding = PlyEncoding::BinaryBigEndian;
  else
    return "unknown format '" + std::string(tokens[1]) + "'";
  if (tokens[2] != "1.0" && tokens[2] != "1") return "unsupported PLY version '" + std::string(tokens[2]) + "'";
  return {};
}

/// An 'element <name> <count>' line.
HEATPOSE_COMPILE_ON_USE
std::string read_element(const std::vector<std::string_view>& tokens, PlyHeader& header) {
  std::int64_t count = 0;
  if (tokens.size() != 3 || !parse_int64(tokens[2], count) || count < 0)
    return "malformed 'element' line (need: element <name> <count>)";
  PlyElement element;
  element.name = std::string(tokens[1]);
  element.count = static_cast<std::uint64_t>(count);
  header.elements.push_back(std::move(element));
  return {};
}

/// A 'property <type> <name>' or 'property list <count type> <type> <name>' line, for the
/// last element.
HEATPOSE_COMPILE_ON_USE
std::string read_property(const std::vector<std::string_view>& tokens, PlyHeader& header) {
  if (header.elements.empty()) return "'property' before any 'element'";
  PlyProperty property;
  if (tokens.size() >= 2 && tokens[1] == "list") {
    if (tokens.size() != 5) return "malformed list property";
    property.is_list = true;
    property.count_type = type_from_name(tokens[2]);
    property.type = type_from_name(tokens[3]);
    property.name = std::string(tokens[4]);
    if (property.count_type == PlyType::Invalid || property.type == PlyType::Invalid)
      return "unknown type in list property '" + property.name + "'";
    if (!type_is_integral(property.count_type))
      return "list count type of '" + property.name + "' is not an integer type";
  } else {
    if (tokens.size() != 3) return "malformed property line";
    property.type = type_from_name(tokens[1]);
    property.name = std::string(tokens[2]);
    if (property.type == PlyType::Invalid)
      return "unknown type '" + std::string(tokens[1]) + "' of property '" + property.name + "'";
  }
  header.elements.back().properties.push_back(std::move(property));
  return {};
}

/// Parses the header of `data` (which must start with "ply").
HEATPOSE_COMPILE_ON_USE
Expected<PlyHeader> parse_header(const char* data, std::size_t size, const std::string& name) {
  PlyHeader header;
  std::size_t pos = 0;
  std::size_t line_number = 0;
  bool have_format = false;
  std::vector<std::string_view> tokens;
  for (;;) {
    if (pos >= size) return ply::error(name, "header has no 'end_header' line");
    const void* nl = std::memchr(data + pos, '\n', size - pos);
    const std::size_t line_end = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - data) : size;
    std::string_view line(data + pos, line_end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = nl ? line_end + 1 : size;
    ++line_number;
    if (line_number == 1) {
      if (line != "ply") return ply::error(name, "not a PLY file (first line is not 'ply')");
      continue;
    }
    split_tokens(line, tokens);
    if (tokens.empty()) continue;
    const std::string_view key = tokens[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      if (!nl) return ply::error(name, "header ends without a newline after 'end_header'");
      break;
    }
    std::string problem;
    if (key == "format")
      problem = read_format(tokens, header), have_format = have_format || problem.empty();
    else if (key == "element")
      problem = read_element(tokens, header);
    else if (key == "property")
      problem = read_property(tokens, header);
    else
      problem = "unknown header keyword '" + std::string(key) + "'";
    if (!problem.empty()) return ply::error(name, "header line " + std::to_string(line_number) + ": " + problem);
  }
  if (!have_format) return ply::error(name, "header has no 'format' line");
  header.body_offset = pos;
  return header;
}

/// A value of type T stored at `at` in the file's byte order (swap: the other one).
template <typename T>
T load_ply_value(const char* at, bool swap) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, at, sizeof(T));
  if (swap) std::reverse(bytes, bytes + sizeof(T));
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

/// Calls f(T()) with T the C++ type of a PLY scalar type (false for Invalid).
template <typename F>
bool visit_type(PlyType type, F&& f) {
  switch (type) {
    case PlyType::Int8: f(std::int8_t()); return true;
    case PlyType::UInt8: f(std::uint8_t()); return true;
    case PlyType::Int16: f(std::int16_t()); return true;
    case PlyType::UInt16: f(std::uint16_t()); return true;
    case PlyType::Int32: f(std::int32_t()); return true;
    case PlyType::UInt32: f(std::uint32_t()); return true;
    case PlyType::Float32: f(float()); return true;
    case PlyType::Float64: f(double()); return true;
    case PlyType::Invalid: break;
  }
  return false;
}

/// Sequential reader of binary values with bounds checks.
class PlyBinaryCursor {
 public:
  PlyBinaryCursor(const char* data, std::size_t size, bool swap) : data_(data), size_(size), swap_(swap) {}
  std::size_t remaining() const { return size_ - pos_; }
  std::size_t position() const { return pos_; }
  bool skip(std::size_t bytes) {
    if (bytes > remaining()) return false;
    pos_ += bytes;
    return true;
  }
  /// Reads one value of `type` as a double; false at end of data.
  bool read(PlyType type, double& value) {
    const std::size_t n = ply::type_size(type);
    if (n == 0 || n > remaining()) return false;
    ply::visit_type(type,
                    [&](auto t) { value = static_cast<double>(load_ply_value<decltype(t)>(data_ + pos_, swap_)); });
    pos_ += n;
    return true;
  }
  std::string describe() const { return "byte " + std::to_string(pos_); }
  const char* current() const { return data_ + pos_; }
  bool swaps() const { return swap_; }

 private:
  const char* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool swap_;
};

/// Sequential reader of whitespace-separated ascii numbers, tracking line numbers.
class PlyAsciiCursor {
 public:
  PlyAsciiCursor(const char* data, std::size_t size, std::size_t first_line)
      : data_(data), size_(size), line_(first_line) {}
  std::size_t remaining() const { return size_ - pos_; }
  /// Reads the next token as a number; `ok` false and `bad_token` set if it is not one.
  bool read(PlyType /*type*/, double& value) {
    while (pos_ < size_ && is_space(data_[pos_])) {
      if (data_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= size_) {
      bad_token_.clear();
      return false;
    }
    const std::size_t start = pos_;
    while (pos_ < size_ && !is_space(data_[pos_])) ++pos_;
    const std::string_view token(data_ + start, pos_ - start);
    if (!parse_double(token, value)) {
      bad_token_ = std::string(token.substr(0, 32));
      return false;
    }
    return true;
  }
  bool skip(std::size_t) { return true; }
  std::string describe() const {
    std::string s = "line " + std::to_string(line_);
    if (!bad_token_.empty()) s += ": non-numeric token '" + bad_token_ + "'";
    return s;
  }

 private:
  const char* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  std::size_t line_;
  std::string bad_token_;
};

/// Where one property's values go: row `row` of a 3xN (or 2xN) mesh attribute, column
/// stride `stride`, divided by `divisor` (255 for integer colours); row == null = skipped.
template <typename Scalar>
struct PlyDestination {
  Scalar* row = nullptr;
  Eigen::Index stride = 3;
  Scalar divisor = Scalar(1);
};

/// Rejects an element whose declared count cannot fit in the bytes left (each item takes at
/// least `min_bytes`) or exceeds INT_MAX.
template <typename Cursor>
Status check_element_count(const PlyElement& element, const Cursor& cursor, std::size_t min_bytes,
                           const std::string& name) {
  if (element.count > 0 && min_bytes > 0 && element.count > (cursor.remaining() + 1) / min_bytes)
    return ply::error(name, "element '" + element.name + "' declares " + std::to_string(element.count) +
                                " items, more than the remaining " + std::to_string(cursor.remaining()) +
                                " bytes can hold (truncated file or bad count)");
  if (element.count > static_cast<std::uint64_t>(INT_MAX))
    return ply::error(name, "element '" + element.name + "' count " + std::to_string(element.count) +
                                " exceeds the supported maximum");
  return Status::ok();
}

/// The vertex element: each property's slot, the attribute storage the options ask for, and
/// each property's destination.
template <typename Scalar>
Status prepare_vertex(const PlyElement& element, Eigen::Index count, const MeshReadOptions& options,
                      const std::string& name, Mesh<Scalar>& mesh, std::vector<PlySlot>& slots,
                      std::vector<PlyDestination<Scalar>>& dest) {
  bool has[3] = {false, false, false};
  bool has_normal = false, has_color = false, has_uv = false, color_integral = true;
  for (std::size_t i = 0; i < element.properties.size(); ++i) {
    const PlyProperty& p = element.properties[i];
    if (p.is_list) continue;
    const PlySlot s = ply::vertex_slot(p.name);
    slots[i] = s;
    if (s == PlySlot::X) has[0] = true;
    if (s == PlySlot::Y) has[1] = true;
    if (s == PlySlot::Z) has[2] = true;
    if (s == PlySlot::NX || s == PlySlot::NY || s == PlySlot::NZ) has_normal = true;
    if (s == PlySlot::Red || s == PlySlot::Green || s == PlySlot::Blue) {
      has_color = true;
      color_integral = ply::type_is_integral(p.type);
    }
    if (s == PlySlot::U || s == PlySlot::V) has_uv = true;
  }
  if (!has[0] || !has[1] || !has[2]) return ply::error(name, "vertex element lacks an x, y or z property");
  // Every item writes x, y and z (or the read fails), so the vertices need no zeroing; nor
  // do the normals when all three components are present. Not zeroing leaves the first
  // write to the decoder, after the huge-page advice.
  mesh.vertices.resize(3, count);
  advise_huge_pages(mesh.vertices.data(), static_cast<std::size_t>(mesh.vertices.size()) * sizeof(Scalar));
  if (options.read_normals && has_normal) {
    mesh.normals.resize(3, count);
    advise_huge_pages(mesh.normals.data(), static_cast<std::size_t>(mesh.normals.size()) * sizeof(Scalar));
    bool all[3] = {false, false, false};
    for (std::size_t i = 0; i < element.properties.size(); ++i)
      if (!element.properties[i].is_list && slots[i] >= PlySlot::NX && slots[i] <= PlySlot::NZ)
        all[static_cast<int>(slots[i]) - static_cast<int>(PlySlot::NX)] = true;
    if (!all[0] || !all[1] || !all[2]) mesh.normals.setZero();
  }
  if (options.read_colors && has_color) mesh.colors.setZero(3, count);
  if (options.read_uvs && has_uv) mesh.uvs.setZero(2, count);
  const bool want_normals = mesh.normals.cols() > 0, want_colors = mesh.colors.cols() > 0,
             want_uvs = mesh.uvs.cols() > 0;
  // Integer colours k map to k / 255 computed in Scalar, so k/255 round-trips exactly.
  const Scalar color_divisor = color_integral ? Scalar(255) : Scalar(1);
  for (std::size_t i = 0; i < element.properties.size(); ++i) {
    PlyDestination<Scalar>& d = dest[i];
    switch (slots[i]) {
      case PlySlot::X: d.row = mesh.vertices.data(); break;
      case PlySlot::Y: d.row = mesh.vertices.data() + 1; break;
      case PlySlot::Z: d.row = mesh.vertices.data() + 2; break;
      case PlySlot::NX: d.row = want_normals ? mesh.normals.data() : nullptr; break;
      case PlySlot::NY: d.row = want_normals ? mesh.normals.data() + 1 : nullptr; break;
      case PlySlot::NZ: d.row = want_normals ? mesh.normals.data() + 2 : nullptr; break;
      case PlySlot::Red:
        d.row = want_colors ? mesh.colors.data() : nullptr;
        d.divisor = color_divisor;
        break;
      case PlySlot::Green:
        d.row = want_colors ? mesh.colors.data() + 1 : nullptr;
        d.divisor = color_divisor;
        break;
      case PlySlot::Blue:
        d.row = want_colors ? mesh.colors.data() + 2 : nullptr;
        d.divisor = color_divisor;
        break;
      case PlySlot::U:
        d.row = want_uvs ? mesh.uvs.data() : nullptr;
        d.stride = 2;
        break;
      case PlySlot::V:
        d.row = want_uvs ? mesh.uvs.data() + 1 : nullptr;
        d.stride = 2;
        break;
      case PlySlot::None:
      case PlySlot::FaceIndices: break;
    }
  }
  return Status::ok();
}

/// The face element: the list property that holds the vertex indices.
HEATPOSE_COMPILE_ON_USE
Status prepare_face(const PlyElement& element, Eigen::Index count, const std::string& name,
                    std::vector<PlySlot>& slots) {
  for (std::size_t i = 0; i < element.properties.size(); ++i) {
    const PlyProperty& p = element.properties[i];
    if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
      slots[i] = PlySlot::FaceIndices;
      return Status::ok();
    }
  }
  if (count > 0) return ply::error(name, "face element has no 'vertex_indices' list property");
  return Status::ok();
}

/// One property of `count` fixed-stride records, as type Src, into every `to.stride`-th
/// Scalar of `to.row`: a loop the compiler turns into plain loads and stores.
template <typename Src, typename Scalar>
void decode_column(const char* base, std::size_t stride, std::size_t offset, Eigen::Index begin, Eigen::Index end,
                   bool swap, const PlyDestination<Scalar>& to) {
  const char* at = base + static_cast<std::size_t>(begin) * stride + offset;
  Scalar* out = to.row + begin * to.stride;
  if (swap) {
    for (Eigen::Index i = begin; i < end; ++i, at += stride, out += to.stride)
      *out = static_cast<Scalar>(load_ply_value<Src>(at, true)) / to.divisor;
  } else if (to.divisor == Scalar(1)) {  // x / 1 == x: skipping the division changes no bit
    for (Eigen::Index i = begin; i < end; ++i, at += stride, out += to.stride)
      *out = static_cast<Scalar>(load_ply_value<Src>(at, false));
  } else {
    for (Eigen::Index i = begin; i < end; ++i, at += stride, out += to.stride)
      *out = static_cast<Scalar>(load_ply_value<Src>(at, false)) / to.divisor;
  }
}

/// Binary elements without lists are fixed-stride records: decode only the properties that
/// have a destination, straight from the buffer, one typed loop per property over blocks
/// of records small enough to stay in cache between the properties.
template <typename Scalar>
Status decode_fixed_stride(const PlyElement& element, Eigen::Index count, std::size_t stride,
                           const std::vector<PlyDestination<Scalar>>& dest, PlyBinaryCursor& cursor,
                           const std::string& name) {
  if (static_cast<std::size_t>(count) > cursor.remaining() / std::max<std::size_t>(stride, 1))
    return ply::error(name, "element '" + element.name + "': truncated data (" + std::to_string(count) + " items of " +
                                std::to_string(stride) + " bytes need more than the remaining " +
                                std::to_string(cursor.remaining()) + ")");
  struct Field {
    std::size_t offset;
    PlyType type;
    PlyDestination<Scalar> to;
  };
  std::vector<Field> fields;
  std::size_t offset = 0;
  for (std::size_t pi = 0; pi < element.properties.size(); ++pi) {
    if (dest[pi].row) fields.push_back({offset, element.properties[pi].type, dest[pi]});
    offset += ply::type_size(element.properties[pi].type);
  }
  const char* base = cursor.current();
  const bool swap = cursor.swaps();
  const Eigen::Index block =
      std::max<Eigen::Index>(1, static_cast<Eigen::Index>((std::size_t(64) << 10) / std::max<std::size_t>(stride, 1)));
  for (Eigen::Index begin = 0; begin < count; begin += block) {
    const Eigen::Index end = std::min(count, begin + block);
    for (const Field& f : fields)
      ply::visit_type(f.type, [&](auto type) {
        ply::decode_column<decltype(type)>(base, stride, f.offset, begin, end, swap, f.to);
      });
  }
  cursor.skip(static_cast<std::size_t>(count) * stride);
  return Status::ok();
}

/// A binary face element whose only property is the index list, while every face is a
/// triangle of valid indices: straight into `faces` (3 x count), typed loads, no triangle
/// list in between. Returns the number of faces done; it stops early (the caller goes on
/// item by item, which reports errors in its words) at a polygon, a bad index or the end.
template <typename Count, typename Index>
Eigen::Index decode_binary_triangles(Eigen::Index count, PlyBinaryCursor& cursor, int* faces) {
  const bool swap = cursor.swaps();
  constexpr std::size_t record = sizeof(Count) + 3 * sizeof(Index);
  const char* at = cursor.current();
  const std::size_t available = cursor.remaining() / record;
  const Eigen::Index limit = std::min<Eigen::Index>(
      count, static_cast<Eigen::Index>(std::min<std::size_t>(available, static_cast<std::size_t>(count))));
  Eigen::Index done = 0;
  for (; done < limit; ++done, at += record) {
    if (load_ply_value<Count>(at, swap) != Count(3)) break;
    const Index a = load_ply_value<Index>(at + sizeof(Count), swap);
    const Index b = load_ply_value<Index>(at + sizeof(Count) + sizeof(Index), swap);
    const Index c = load_ply_value<Index>(at + sizeof(Count) + 2 * sizeof(Index), swap);
    // Valid: 0 <= index <= INT_MAX (the item-by-item rule), tested in a type wide enough.
    const std::int64_t lo =
        std::min({static_cast<std::int64_t>(a), static_cast<std::int64_t>(b), static_cast<std::int64_t>(c)});
    const std::int64_t hi =
        std::max({static_cast<std::int64_t>(a), static_cast<std::int64_t>(b), static_cast<std::int64_t>(c)});
    if (lo < 0 || hi > INT_MAX) break;
    faces[3 * done] = static_cast<int>(a);
    faces[3 * done + 1] = static_cast<int>(b);
    faces[3 * done + 2] = static_cast<int>(c);
  }
  cursor.skip(static_cast<std::size_t>(done) * record);
  return done;
}

/// ply::decode_binary_triangles for the element's list types, if they are integer types
/// (count: any; indices: 16 or 32 bit); 0 faces done otherwise.
inline Eigen::Index decode_binary_triangles(const PlyProperty& list, Eigen::Index count, PlyBinaryCursor& cursor,
                                            int* faces) {
  Eigen::Index done = 0;
  ply::visit_type(list.count_type, [&](auto count_type) {
    using Count = decltype(count_type);
    if constexpr (std::is_integral<Count>::value) {
      ply::visit_type(list.type, [&](auto index_type) {
        using Index = decltype(index_type);
        if constexpr (std::is_integral<Index>::value && sizeof(Index) >= 2)
          done = ply::decode_binary_triangles<Count, Index>(count, cursor, faces);
      });
    }
  });
  return done;
}

/// One face's index list (length already read), fan-triangulated into `triangles`.
template <typename Cursor>
Status read_face(std::size_t length, PlyType type, Eigen::Index item, Cursor& cursor, const std::string& name,
                 std::vector<int>& triangles) {
  if (length < 3)
    return ply::error(name, "face " + std::to_string(item) + " has " + std::to_string(length) +
                                " vertices (a face needs at least 3)");
  int first = 0, previous = 0;
  for (std::size_t j = 0; j < length; ++j) {
    double value = 0;
    if (!cursor.read(type, value))
      return ply::error(name,
                        "face " + std::to_string(item) + ": truncated or malformed index at " + cursor.describe());
    if (!(value >= 0) || value != std::floor(value) || value > static_cast<double>(INT_MAX))
      return ply::error(name, "face " + std::to_string(item) + ": invalid vertex index " + std::to_string(value));
    const int index = static_cast<int>(value);
    if (j == 0) first = index;
    if (j >= 2) {
      triangles.push_back(first);
      triangles.push_back(previous);
      triangles.push_back(index);
    }
    previous = index;
  }
  return Status::ok();
}

/// Any element item by item from `first` (ASCII, or binary with lists): scalars to their
/// destinations, face index lists triangulated, other lists skipped.
template <typename Scalar, typename Cursor>
Status decode_items(const PlyElement& element, Eigen::Index first, Eigen::Index count, bool ascii,
                    const std::vector<PlySlot>& slots, const std::vector<PlyDestination<Scalar>>& dest, Cursor& cursor,
                    const std::string& name, std::vector<int>& triangles) {
  for (Eigen::Index item = first; item < count; ++item) {
    for (std::size_t pi = 0; pi < element.properties.size(); ++pi) {
      const PlyProperty& p = element.properties[pi];
      double value = 0;
      if (!p.is_list) {
        if (!cursor.read(p.type, value))
          return ply::error(name, "element '" + element.name + "' item " + std::to_string(item) + ", property '" +
                                      p.name + "': truncated or malformed data at " + cursor.describe());
        const PlyDestination<Scalar>& d = dest[pi];
        if (d.row) d.row[item * d.stride] = static_cast<Scalar>(value) / d.divisor;
        continue;
      }
      double length_value = 0;
      if (!cursor.read(p.count_type, length_value))
        return ply::error(name, "element '" + element.name + "' item " + std::to_string(item) + ", list '" + p.name +
                                    "': truncated or malformed count at " + cursor.describe());
      if (!(length_value >= 0) || length_value != std::floor(length_value) ||
          length_value > static_cast<double>(cursor.remaining()))
        return ply::error(name, "element '" + element.name + "' item " + std::to_string(item) + ", list '" + p.name +
                                    "': invalid list length at " + cursor.describe());
      const auto length = static_cast<std::size_t>(length_value);
      if (slots[pi] == PlySlot::FaceIndices) {
        if (Status s = ply::read_face(length, p.type, item, cursor, name, triangles); !s) return s;
      } else if (!ascii) {
        if (!cursor.skip(length * ply::type_size(p.type)))
          return ply::error(name, "element '" + element.name + "' item " + std::to_string(item) + ": list '" + p.name +
                                      "' runs past the end of the file");
      } else {
        for (std::size_t j = 0; j < length; ++j)
          if (!cursor.read(p.type, value))
            return ply::error(name, "element '" + element.name + "' item " + std::to_string(item) + ", list '" +
                                        p.name + "': truncated or malformed data at " + cursor.describe());
      }
    }
  }
  return Status::ok();
}

/// The faces from the triangulated indices, checked against the vertex count; the optional
/// finiteness check of the vertices.
template <typename Scalar>
Status finish_mesh(const std::vector<int>& triangles, bool faces_in_mesh, Eigen::Index num_vertices,
                   const MeshReadOptions& options, const std::string& name, Mesh<Scalar>& mesh) {
  if (!faces_in_mesh)
    mesh.faces = Eigen::Map<const Eigen::Matrix<int, 3, Eigen::Dynamic>>(
        triangles.data(), 3, static_cast<Eigen::Index>(triangles.size() / 3));
  const int* index = mesh.faces.data();
  for (Eigen::Index i = 0; i < mesh.faces.size(); ++i)
    if (index[i] >= num_vertices)
      return ply::error(name, "face " + std::to_string(i / 3) + " (after triangulation) references vertex " +
                                  std::to_string(index[i]) + " but there are only " + std::to_string(num_vertices) +
                                  " vertices");
  if (options.require_finite)
    for (Eigen::Index i = 0; i < mesh.vertices.size(); ++i)
      if (!std::isfinite(mesh.vertices.data()[i]))
        return ply::error(name, "vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
  return Status::ok();
}

/// Decodes the body into `mesh` (vertices, faces, requested attributes), element by element:
/// check the count, map the properties to destinations (vertex, face or skipped), decode
/// (fixed-stride records or item by item), then build the faces.
template <typename Scalar, typename Cursor>
Status decode_body(const PlyHeader& header, Cursor& cursor, bool ascii, const MeshReadOptions& options,
                   const std::string& name, Mesh<Scalar>& mesh) {
  bool have_vertex = false;
  bool faces_in_mesh = false;  // the faces went straight into mesh.faces (all triangles)
  std::vector<int> triangles;
  Eigen::Index num_vertices = 0;
  for (const PlyElement& element : header.elements) {
    const bool is_vertex = element.name == "vertex";
    if (is_vertex && have_vertex) return ply::error(name, "more than one 'vertex' element");
    std::size_t min_bytes = 0;  // the least one item of this element occupies
    for (const PlyProperty& p : element.properties)
      min_bytes += ascii ? 2 : (p.is_list ? ply::type_size(p.count_type) : ply::type_size(p.type));
    if (Status s = ply::check_element_count(element, cursor, min_bytes, name); !s) return s;
    const auto count = static_cast<Eigen::Index>(element.count);
    std::vector<PlySlot> slots(element.properties.size(), PlySlot::None);
    std::vector<PlyDestination<Scalar>> dest(element.properties.size());
    if (is_vertex) {
      if (Status s = ply::prepare_vertex(element, count, options, name, mesh, slots, dest); !s) return s;
      have_vertex = true;
      num_vertices = count;
    } else if (element.name == "face") {
      if (Status s = ply::prepare_face(element, count, name, slots); !s) return s;
      if constexpr (std::is_same<Cursor, PlyBinaryCursor>::value) {
        // The usual binary face element, one index list of triangles: decoded in place,
        // until (if ever) a polygon or a bad index hands over to the item-by-item path.
        if (element.properties.size() == 1 && slots[0] == PlySlot::FaceIndices && triangles.empty() && !faces_in_mesh &&
            count > 0) {
          mesh.faces.resize(3, count);
          advise_huge_pages(mesh.faces.data(), static_cast<std::size_t>(mesh.faces.size()) * sizeof(int));
          const Eigen::Index done =
              ply::decode_binary_triangles(element.properties[0], count, cursor, mesh.faces.data());
          if (done == count) {
            faces_in_mesh = true;
            continue;
          }
          triangles.reserve(static_cast<std::size_t>(count) * 3);
          triangles.assign(mesh.faces.data(), mesh.faces.data() + 3 * done);
          mesh.faces.resize(3, 0);
          if (Status s = ply::decode_items(element, done, count, ascii, slots, dest, cursor, name, triangles); !s)
            return s;
          continue;
        }
      }
      if (faces_in_mesh) {  // a second face element: both go through the triangle list
        triangles.assign(mesh.faces.data(), mesh.faces.data() + mesh.faces.size());
        faces_in_mesh = false;
      }
      triangles.reserve(triangles.size() + static_cast<std::size_t>(count) * 3);
    }
    // An element without properties occupies no bytes: nothing to loop over, whatever its count.
    if (element.properties.empty()) continue;
    bool fixed_stride = !ascii;
    for (const PlyProperty& p : element.properties) fixed_stride = fixed_stride && !p.is_list;
    Status status;
    if constexpr (std::is_same<Cursor, PlyBinaryCursor>::value) {
      if (fixed_stride && count > 0) {
        status = ply::decode_fixed_stride(element, count, min_bytes, dest, cursor, name);
        if (!status) return status;
        continue;
      }
    }
    status = ply::decode_items(element, 0, count, ascii, slots, dest, cursor, name, triangles);
    if (!status) return status;
  }
  if (!have_vertex) return ply::error(name, "no 'vertex' element");
  return ply::finish_mesh(triangles, faces_in_mesh, num_vertices, options, name, mesh);
}

}  // namespace ply
}  // namespace detail
}  // namespace heatpose
