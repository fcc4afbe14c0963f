// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file io/detail/common.hpp
/// Internals shared by the mesh readers and writers: whole-file reading, tokenising, byte
/// order (locale-free numbers: core/detail/numbers.hpp).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "heatpose/config.hpp"
#include "heatpose/core/detail/huge_pages.hpp"
#include "heatpose/core/detail/numbers.hpp"
#include "heatpose/core/expected.hpp"

namespace heatpose {
namespace detail {

inline bool host_is_little_endian() {
  const std::uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

/// A file's bytes: a plain array, not value-initialised, so that a large file is written
/// once (by the read) rather than zeroed first, and advised to huge pages before that write.
struct FileBytes {
  std::unique_ptr<char[]> data;
  std::size_t size = 0;
  std::size_t capacity = 0;
  /// Grows the capacity to at least `n`, keeping the first `size` bytes.
  void reserve(std::size_t n) {
    if (n <= capacity) return;
    std::unique_ptr<char[]> grown(new char[n]);
    advise_huge_pages(grown.get(), n);
    if (size > 0) std::memcpy(grown.get(), data.get(), size);
    data = std::move(grown);
    capacity = n;
  }
  void append(const char* bytes, std::size_t n) {
    if (n == 0) return;
    if (size + n > capacity) reserve(std::max(size + n, 2 * capacity));
    std::memcpy(data.get() + size, bytes, n);
    size += n;
  }
};

/// Reads a whole file into `out`. The stream's reported size is trusted only after a first
/// read succeeded (a directory opens but reports a size of ~LONG_MAX and fails to read), and
/// only to size one allocation; the data read decides the final size.
HEATPOSE_COMPILE_ON_USE
Status read_file_bytes(const std::string& path, FileBytes& out) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return Status(ErrorCode::IoError, path + ": cannot open file for reading");
  out.size = 0;
  char chunk[1 << 16];
  std::size_t got = std::fread(chunk, 1, sizeof(chunk), file);
  if (std::ferror(file) != 0) {
    std::fclose(file);
    return Status(ErrorCode::IoError, path + ": cannot read (a directory, or not a regular file?)");
  }
  if (got == sizeof(chunk) && std::fseek(file, 0, SEEK_END) == 0) {
    // Larger than one chunk: one allocation of the real size when the stream is seekable.
    const long size = std::ftell(file);
    if (size > static_cast<long>(got)) out.reserve(static_cast<std::size_t>(size));
    std::fseek(file, static_cast<long>(got), SEEK_SET);
  }
  out.append(chunk, got);
  if (out.capacity > out.size) out.size += std::fread(out.data.get() + out.size, 1, out.capacity - out.size, file);
  if (got == sizeof(chunk)) {
    for (;;) {  // the rest, if the file grew or the stream is not seekable (pipes)
      got = std::fread(chunk, 1, sizeof(chunk), file);
      out.append(chunk, got);
      if (got < sizeof(chunk)) break;
    }
  }
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) return Status(ErrorCode::IoError, path + ": read error");
  return Status::ok();
}

/// Reads `path` whole and parses the bytes with parse(data, size, path) (a *_from_buffer
/// reader); a read failure is returned as is.
template <typename Parse>
auto read_and_parse(const std::string& path, const Parse& parse) -> decltype(parse(nullptr, std::size_t(0), path)) {
  FileBytes bytes;
  if (const Status status = read_file_bytes(path, bytes); !status) return status.error();
  return parse(bytes.data.get(), bytes.size, path);
}

inline Status write_file_bytes(const std::string& path, const std::string& data) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) return Status(ErrorCode::IoError, path + ": cannot open file for writing");
  const std::size_t put = std::fwrite(data.data(), 1, data.size(), file);
  const bool closed = std::fclose(file) == 0;
  if (put != data.size() || !closed) return Status(ErrorCode::IoError, path + ": write error");
  return Status::ok();
}

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

/// Splits a line into whitespace-separated tokens (views into `line`).
inline void split_tokens(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

/// Lower-case file extension including the dot ("" if none).
inline std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return ext;
}

}  // namespace detail
}  // namespace heatpose
