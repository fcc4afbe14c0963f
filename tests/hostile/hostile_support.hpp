// Shared by the hostile-input tests (tests/hostile/<module>.cpp): one demo object and a
// message matcher. These tests also run with asserts off under ASan + UBSan (the
// asan-release preset): every check here must hold in what users ship.
#pragma once

#include <string>

#include <heatpose/synth/demo_setup.hpp>

namespace heatpose_hostile {

inline const heatpose::synth::DemoSetup<double>& demo() {
  static const heatpose::synth::DemoSetup<double> d = *heatpose::synth::make_demo_setup<double>(20, 4000, 11);
  return d;
}

inline bool contains(const std::string& text, const char* part) { return text.find(part) != std::string::npos; }

}  // namespace heatpose_hostile
