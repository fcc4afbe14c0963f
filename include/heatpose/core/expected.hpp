// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/expected.hpp
/// `Expected<T>`: a value or the reason there is none. Used for every data-dependent
/// failure (degenerate geometry, no consensus, flat heatmap, malformed file): heatpose never
/// throws and never hands out a NaN pose (README, "Conventions").
///
///   auto pose = heatpose::epnp(points, image_points, camera);
///   if (!pose) std::cerr << pose.error().message << "\n";
///   else use(pose->R, pose->t);
#pragma once

#include <cstdlib>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

#include "heatpose/config.hpp"

namespace heatpose {

/// Why a call failed. The message says more (names the file, the index, the value).
enum class ErrorCode {
  InvalidArgument,  ///< input the function cannot use: empty, wrong shape, non-finite
  Degenerate,       ///< geometry without a unique answer: collinear, coincident, planar where not allowed
  NoConsensus,      ///< robust estimation found no model with enough support
  NotConverged,     ///< an iterative method stopped without meeting its criterion
  IoError,          ///< a file could not be opened or read
  ParseError,       ///< a file's content is malformed
  Unsupported,      ///< valid input of a kind this build does not handle
};

inline constexpr const char* to_string(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::InvalidArgument: return "invalid argument";
    case ErrorCode::Degenerate: return "degenerate";
    case ErrorCode::NoConsensus: return "no consensus";
    case ErrorCode::NotConverged: return "not converged";
    case ErrorCode::IoError: return "I/O error";
    case ErrorCode::ParseError: return "parse error";
    case ErrorCode::Unsupported: return "unsupported";
  }
  return "unknown";
}

struct Error {
  ErrorCode code = ErrorCode::InvalidArgument;
  std::string message;
};

namespace detail {

/// Reading the value of a failed Expected: there is no value, and going on would compute
/// with garbage and report a misleading error later. So, in every build mode (not only with
/// HEATPOSE_ASSERTS), the assert handler gets a message with the stored error; the default
/// handler prints it and aborts, and if an installed handler returns, this aborts. Out of
/// line and cold, so an access costs one predictable branch.
#if defined(__GNUC__)
[[noreturn]] __attribute__((noinline, cold))
#else
[[noreturn]]
#endif
inline void
expected_value_of_error(const Error& error) {
  const std::string message = std::string("the value of a failed result was used; its error: ") +
                              to_string(error.code) + ": " + error.message +
                              " (check it first: if (!result) ... result.error().message)";
  assert_fail("has_value()", message.c_str(), __FILE__, __LINE__);
  std::abort();
}

}  // namespace detail

/// Either a T or an Error. Contextually convertible to bool (true = has a value).
/// Using the value of a failed result (`*`, `->`, `value()`) prints the stored error and
/// aborts, in every build mode: check it first (`if (!r) return r.error();`).
template <typename T>
class [[nodiscard]] Expected {
  static_assert(!std::is_reference<T>::value, "Expected<T&> is not supported");

 public:
  using value_type = T;

  Expected(const T& value) : value_(value) {}          // NOLINT: implicit by design
  Expected(T&& value) : value_(std::move(value)) {}    // NOLINT: implicit by design
  Expected(Error error) : error_(std::move(error)) {}  // NOLINT: implicit by design
  Expected(ErrorCode code, std::string message) : error_{code, std::move(message)} {}

  bool has_value() const noexcept { return value_.has_value(); }
  explicit operator bool() const noexcept { return has_value(); }

  T& operator*() & {
    if (!has_value()) detail::expected_value_of_error(error_);
    return *value_;
  }
  const T& operator*() const& {
    if (!has_value()) detail::expected_value_of_error(error_);
    return *value_;
  }
  T&& operator*() && {
    if (!has_value()) detail::expected_value_of_error(error_);
    return std::move(*value_);
  }
  T* operator->() {
    if (!has_value()) detail::expected_value_of_error(error_);
    return &*value_;
  }
  const T* operator->() const {
    if (!has_value()) detail::expected_value_of_error(error_);
    return &*value_;
  }
  T& value() & { return **this; }
  const T& value() const& { return **this; }
  T&& value() && { return std::move(**this); }

  template <typename U>
  T value_or(U&& fallback) const& {
    return has_value() ? *value_ : static_cast<T>(std::forward<U>(fallback));
  }

  /// The error; meaningful only when !has_value().
  const Error& error() const noexcept { return error_; }

 private:
  std::optional<T> value_;
  Error error_;
};

/// Success or an Error, for calls that return nothing else.
class [[nodiscard]] Status {
 public:
  Status() = default;                                            ///< success
  Status(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT: implicit by design
  Status(ErrorCode code, std::string message) : error_{code, std::move(message)}, ok_(false) {}

  static Status ok() { return Status(); }

  bool has_value() const noexcept { return ok_; }
  explicit operator bool() const noexcept { return ok_; }
  const Error& error() const noexcept { return error_; }

 private:
  Error error_;
  bool ok_ = true;
};

namespace detail {

/// A nested options struct's failure, its field path extended: "who: x must..." becomes
/// "who: field.x must..." (the nested validate() was called with `who`; strings are built
/// only on failure, so a valid call allocates nothing).
inline Status status_in_field(Status status, const char* who, const char* field) {
  if (status) return status;
  const std::string head = std::string(who) + ": ";
  const std::string& message = status.error().message;
  if (message.compare(0, head.size(), head) != 0) return status;
  return Status(status.error().code, head + field + "." + message.substr(head.size()));
}

}  // namespace detail

}  // namespace heatpose
