// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file config.hpp
/// Assertions for precondition violations, and per-Scalar numeric tolerances.
///
/// Two kinds of failure exist in heatpose (README, "Conventions"):
///  - a programmer's mistake (mismatched sizes, a negative sigma) is a precondition
///    violation and goes through HEATPOSE_ASSERT;
///  - a data-dependent failure (degenerate geometry, a flat heatmap, a malformed file) is
///    a return value (see core/expected.hpp), never an assertion.
///
/// HEATPOSE_ASSERT is on when NDEBUG is not defined, or when HEATPOSE_ENABLE_ASSERTS is
/// defined to 1; HEATPOSE_ENABLE_ASSERTS=0 turns it off everywhere. On failure it calls the
/// handler set by set_assert_handler() (default: print to stderr, std::abort()). Defining
/// HEATPOSE_ASSERT yourself before including any heatpose header replaces it entirely.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <limits>

/// 1 when the heatpose_compiled library (CMake HEATPOSE_COMPILED=ON) provides the common
/// instantiations: headers then declare them `extern template` (see src/).
#ifndef HEATPOSE_COMPILED_LIBRARY
#define HEATPOSE_COMPILED_LIBRARY 0
#endif

#ifndef HEATPOSE_ENABLE_ASSERTS
#ifdef NDEBUG
#define HEATPOSE_ENABLE_ASSERTS 0
#else
#define HEATPOSE_ENABLE_ASSERTS 1
#endif
#endif

/// Marks an internal function computed in plain double as a template whose one parameter
/// is unused: a template's body, with every Eigen template it uses, is compiled only in the
/// translation units that call it, while an inline function's body is compiled in every
/// translation unit that includes its header (that alone cost minutes per TU once).
#define HEATPOSE_COMPILE_ON_USE template <int heatpose_compile_on_use = 0>

namespace heatpose {

/// Called on a failed HEATPOSE_ASSERT. It may abort, log, or (in a build with exceptions)
/// throw; if it returns, execution continues after the assertion, which is undefined
/// behaviour territory for most call sites, so a returning handler is for tests only.
using AssertHandler = void (*)(const char* expression, const char* message, const char* file, int line);

namespace detail {

inline void default_assert_handler(const char* expression, const char* message, const char* file, int line) {
  std::fprintf(stderr, "heatpose: assertion '%s' failed at %s:%d: %s\n", expression, file, line, message);
  std::abort();
}

inline AssertHandler& assert_handler_slot() noexcept {
  static AssertHandler handler = &default_assert_handler;
  return handler;
}

inline void assert_fail(const char* expression, const char* message, const char* file, int line) {
  assert_handler_slot()(expression, message, file, line);
}

}  // namespace detail

/// Installs `handler` (nullptr restores the default) and returns the previous one.
/// Not thread-safe with concurrent failing assertions: set it once at start-up.
inline AssertHandler set_assert_handler(AssertHandler handler) noexcept {
  AssertHandler previous = detail::assert_handler_slot();
  detail::assert_handler_slot() = handler ? handler : &detail::default_assert_handler;
  return previous;
}

/// Numeric tolerances that scale with the precision of Scalar. A tolerance written for
/// double (1e-12) silently never passes in float, so every threshold in the library is
/// derived from these.
template <typename Scalar>
struct ScalarTraits {
  static_assert(std::numeric_limits<Scalar>::is_iec559, "Scalar must be float or double");
  /// Machine epsilon.
  static constexpr Scalar epsilon() noexcept { return std::numeric_limits<Scalar>::epsilon(); }
  /// sqrt(epsilon): the usual threshold for "numerically zero" after a few operations.
  static constexpr Scalar sqrt_epsilon() noexcept {
    return sizeof(Scalar) == sizeof(float) ? Scalar(3.4526698e-4) : Scalar(1.4901161193847656e-8);
  }
  /// A tolerance for "this geometry is degenerate" (relative): 1e-5 in float, 1e-10 in double.
  static constexpr Scalar degenerate_tolerance() noexcept {
    return sizeof(Scalar) == sizeof(float) ? Scalar(1e-5) : Scalar(1e-10);
  }
};

namespace detail {
/// T in a non-deduced context (C++20's std::type_identity_t): lets a null pointer argument
/// take the type the other arguments determine.
template <typename T>
struct NonDeduced {
  using type = T;
};
}  // namespace detail

}  // namespace heatpose

#ifndef HEATPOSE_ASSERT
#if HEATPOSE_ENABLE_ASSERTS
#define HEATPOSE_ASSERT(condition, message)            \
  (static_cast<bool>(condition) ? static_cast<void>(0) \
                                : ::heatpose::detail::assert_fail(#condition, message, __FILE__, __LINE__))
#else
#define HEATPOSE_ASSERT(condition, message) static_cast<void>(0)
#endif
#endif
