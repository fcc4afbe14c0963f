// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file version.hpp
/// The single source of truth for the library version (CMake parses it).
#pragma once

#define HEATPOSE_VERSION_MAJOR 0
#define HEATPOSE_VERSION_MINOR 1
#define HEATPOSE_VERSION_PATCH 0

/// Encoded as MAJOR * 10000 + MINOR * 100 + PATCH, for preprocessor comparisons.
#define HEATPOSE_VERSION (HEATPOSE_VERSION_MAJOR * 10000 + HEATPOSE_VERSION_MINOR * 100 + HEATPOSE_VERSION_PATCH)

namespace heatpose {

struct Version {
  int major;
  int minor;
  int patch;
};

/// The version of the headers being compiled.
inline constexpr Version version() noexcept {
  return {HEATPOSE_VERSION_MAJOR, HEATPOSE_VERSION_MINOR, HEATPOSE_VERSION_PATCH};
}

#define HEATPOSE_DETAIL_STR2(x) #x
#define HEATPOSE_DETAIL_STR(x) HEATPOSE_DETAIL_STR2(x)
/// "MAJOR.MINOR.PATCH", built from the three numbers above.
#define HEATPOSE_VERSION_STRING               \
  HEATPOSE_DETAIL_STR(HEATPOSE_VERSION_MAJOR) \
  "." HEATPOSE_DETAIL_STR(HEATPOSE_VERSION_MINOR) "." HEATPOSE_DETAIL_STR(HEATPOSE_VERSION_PATCH)

/// "MAJOR.MINOR.PATCH".
inline constexpr const char* version_string() noexcept { return HEATPOSE_VERSION_STRING; }

}  // namespace heatpose
