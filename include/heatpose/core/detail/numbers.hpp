// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/detail/numbers.hpp
/// Locale-free number parsing and formatting (std::from_chars / std::to_chars), shared by
/// the mesh readers and writers and the BOP results files: the process's C locale (a comma
/// decimal separator under de_DE, say) never changes what a file means.
#pragma once

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>

#include "heatpose/config.hpp"

namespace heatpose {
namespace detail {

/// Parses the whole of `token` as a double (decimal, exponent, inf, nan). False if any
/// character is left over or the token is empty.
HEATPOSE_COMPILE_ON_USE
bool parse_double(std::string_view token, double& value) {
  if (token.empty()) return false;
  const char* begin = token.data();
  const char* end = begin + token.size();
  if (*begin == '+') ++begin;  // from_chars rejects a leading '+', files use it
  if (begin == end) return false;
  const auto result = std::from_chars(begin, end, value);
  if (result.ec == std::errc::result_out_of_range) {
    // Denormal/overflowing literal: keep the sign and magnitude class.
    return false;
  }
  return result.ec == std::errc() && result.ptr == end;
}

/// Parses the whole of `token` as a signed integer.
HEATPOSE_COMPILE_ON_USE
bool parse_int64(std::string_view token, std::int64_t& value) {
  if (token.empty()) return false;
  const char* begin = token.data();
  const char* end = begin + token.size();
  if (*begin == '+') ++begin;
  if (begin == end) return false;
  const auto result = std::from_chars(begin, end, value);
  return result.ec == std::errc() && result.ptr == end;
}

/// Shortest decimal text that reads back to exactly `value`.
template <typename T>
void append_number(std::string& out, T value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

}  // namespace detail
}  // namespace heatpose
