#!/usr/bin/env bash
# The whole check, as CI runs it: installs what it needs (Debian), then
#  0. the C++ style: scripts/format.sh --check (clang-format, .clang-format);
#  1. dev preset (without debug info): warnings as errors, asserts on, compiled mode
#     (HEATPOSE_COMPILED=ON: the tests, examples and tools link heatpose_compiled, GCC's run
#     of the suite), the header self-containment check (with and without exceptions), ctest;
#  2. asan preset: the whole suite again under AddressSanitizer + UBSan, built with Clang: the
#     tests then compile warning-free with both supported compilers, and Clang builds them in
#     about 0.7x GCC's CPU time (892 s against 1290 s for this step's objects, at half the
#     memory). The test programs that run quickly build at -O0 (half the compile time under
#     ASan); the four whose tests take the suite's run time stay at -O1 (tests/CMakeLists.txt).
#     Header-only: in compiled mode the library TUs cost more under ASan than the tests save
#     (462 s vs 410 s), and this is the suite's header-only run;
#  2b. asan-release preset: the hostile-input tests (tests/hostile/) and the fuzz-corpus
#     replays once more, as users ship them (-O2 -DNDEBUG, HEATPOSE_ASSERT off), under ASan +
#     UBSan (Clang): every caller-violable precondition must be a checked error, not an assert;
#  2c. the thread pool's and parallel batches' test under ThreadSanitizer (built in the
#     background beside step 3's one-object consumer builds);
#  3. installs the header-only package to a staging prefix and builds tests/consumer against it with
#     find_package(heatpose CONFIG REQUIRED) (with GCC and with Clang) and with pkg-config,
#     then through add_subdirectory and FetchContent, each under -Wall -Wextra -Wpedantic
#     -Werror;
#  4. compiled mode: checks that step 1's heatpose_compiled holds every public entry point
#     (tests/check_compiled_mode.cmake), installs step 1's build (library and tools), and
#     builds the consumer against it through find_package and pkg-config;
#  5. scripts/python.sh: the Python module, its pytest suite (the BOP scorer checked against
#     step 1's heatpose-bop, build/dev/tools/heatpose-bop), its install into a staging prefix.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$PWD
source scripts/deps.sh
# libclang-rt-dev: Clang's sanitizer runtimes (the asan presets), only recommended by clang.
heatpose_ensure_packages cmake g++ make pkg-config libeigen3-dev catch2 nlohmann-json3-dev libpng-dev libstb-dev libyaml-cpp-dev libtinyxml2-dev libopencv-dev locales clang libclang-rt-dev clang-format git time

# Each step's elapsed time is printed at the end (the goal: the whole script <= 900 s on the
# 2-core machine from a fresh clone).
step_names=()
step_starts=()
script_start=$SECONDS
step() {
  step_names+=("$*")
  step_starts+=("$SECONDS")
  printf '\n==== %s ====\n' "$*"
}
report_times() {
  local i end
  printf '\n==== elapsed time per step ====\n'
  for i in "${!step_names[@]}"; do
    if [ $((i + 1)) -lt ${#step_names[@]} ]; then end=${step_starts[$((i + 1))]}; else end=$SECONDS; fi
    printf '%6d s  %s\n' $((end - step_starts[i])) "${step_names[$i]}"
  done
  printf '%6d s  total\n' $((SECONDS - script_start))
}
trap report_times EXIT

step "format: every C++ file as .clang-format says"
scripts/format.sh --check

step "dev: build + ctest (the dev preset without debug info)"
# Debug info changes no code and no test, and costs about 14% of each object's compile
# time with GCC (test_pipeline 15.5 s at -O1 -g1, 13.4 s at -O1 -g0).
# The preset builds in compiled mode: 8% less than header-only for this step (the tests'
# common instantiations compiled once), and step 4 installs this build instead of building
# the library again.
cmake --preset dev -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g0 -DNDEBUG"
cmake --build --preset dev
ctest --preset dev

step "asan: build + ctest under ASan + UBSan"
cmake --workflow --preset asan

step "asan-release: hostile tests + fuzz replays, -DNDEBUG, asserts off, ASan + UBSan"
cmake --workflow --preset asan-release

step "tsan: the thread pool and the parallel batches under ThreadSanitizer (built beside the consumers)"
# One object on one core, so it builds in the background while the consumer steps below
# (one object each, one after another) use the other core; its result is awaited before
# the compiled-mode step. Catch's main comes prebuilt (Debian's libCatch2WithMain.a).
mkdir -p build/tsan
g++ -std=c++17 -O1 -g -fsanitize=thread -Werror -Wall -Wextra -Iinclude -Itests -isystem /usr/include/eigen3 \
  tests/test_parallel.cpp -o build/tsan/test_parallel -pthread -lCatch2WithMain > build/tsan/build.log 2>&1 &
tsan_build=$!

step "install the header-only package to a staging prefix"
stage="$root/build/stage"
rm -rf "$stage"
cmake -S . -B build/header-only -DHEATPOSE_BUILD_TESTS=OFF -DHEATPOSE_BUILD_EXAMPLES=OFF -DHEATPOSE_BUILD_TOOLS=OFF \
  -DHEATPOSE_BUILD_BENCHMARKS=OFF > /dev/null
cmake --install build/header-only --prefix "$stage"

consumer_flags="-Wall -Wextra -Wpedantic -Werror"
# The supported compilers (README "Supported compilers"): the same consumer with each, its
# compile time and peak memory printed.
for cxx in g++ clang++; do
  step "consumer via find_package, $cxx"
  cmake -S tests/consumer -B "build/consumer-package-$cxx" -DCMAKE_PREFIX_PATH="$stage" -DCMAKE_CXX_COMPILER="$cxx" \
    -DCMAKE_CXX_FLAGS="$consumer_flags" -DHEATPOSE_CONSUMER_MODE=package
  /usr/bin/time -f "consumer with $cxx: %e s, %M KB peak" cmake --build "build/consumer-package-$cxx"
  "build/consumer-package-$cxx/consumer"
done

step "consumer via pkg-config"
PKG_CONFIG_PATH="$stage/share/pkgconfig" pkg-config --exists --print-errors heatpose
# shellcheck disable=SC2046
g++ -std=c++17 $consumer_flags $(PKG_CONFIG_PATH="$stage/share/pkgconfig" pkg-config --cflags heatpose) \
  tests/consumer/main.cpp -o build/consumer-pkgconfig
build/consumer-pkgconfig

step "consumer via add_subdirectory"
cmake -S tests/consumer -B build/consumer-subdir -DCMAKE_CXX_FLAGS="$consumer_flags" \
  -DHEATPOSE_CONSUMER_MODE=subdirectory -DHEATPOSE_SOURCE_DIR="$root"
cmake --build build/consumer-subdir
build/consumer-subdir/consumer

step "consumer via FetchContent (this clone's HEAD)"
cmake -S tests/consumer -B build/consumer-fetch -DCMAKE_CXX_FLAGS="$consumer_flags" -DHEATPOSE_CONSUMER_MODE=fetchcontent \
  -DHEATPOSE_GIT_REPOSITORY="$root" -DHEATPOSE_GIT_TAG="$(git rev-parse HEAD)"
cmake --build build/consumer-fetch
build/consumer-fetch/consumer

step "tsan: run (its build started before the consumers)"
if ! wait "$tsan_build"; then
  cat build/tsan/build.log
  exit 1
fi
cat build/tsan/build.log
TSAN_OPTIONS=halt_on_error=1 build/tsan/test_parallel

step "compiled mode: the dev build's heatpose_compiled covers every entry point; install, consumers via find_package and pkg-config"
stage_compiled="$root/build/stage-compiled"
rm -rf "$stage_compiled"
# Every public entry point has its instantiation in the library (tests/check_compiled_mode.cmake:
# the whole-application TU calls each one, defines none of them in compiled mode, and links).
cmake -DROOT="$root" -DCXX=g++ -DLIBRARY="$root/build/dev/libheatpose_compiled.a" \
  -DFLAGS="$consumer_flags -Wshadow $(pkg-config --cflags eigen3)" -DWORK="$root/build/dev/compiled-coverage" \
  -P tests/check_compiled_mode.cmake
cmake --install build/dev --prefix "$stage_compiled"
"$stage_compiled/bin/heatpose-bop" --help > /dev/null  # the installed command (tools/)
cmake -S tests/consumer -B build/consumer-compiled -DCMAKE_PREFIX_PATH="$stage_compiled" \
  -DCMAKE_CXX_FLAGS="$consumer_flags" -DHEATPOSE_CONSUMER_MODE=package
cmake --build build/consumer-compiled
build/consumer-compiled/consumer
PKG_CONFIG_PATH="$stage_compiled/share/pkgconfig" pkg-config --cflags heatpose | grep -q HEATPOSE_COMPILED_LIBRARY=1
# shellcheck disable=SC2046
g++ -std=c++17 $consumer_flags $(PKG_CONFIG_PATH="$stage_compiled/share/pkgconfig" pkg-config --cflags heatpose) \
  tests/consumer/main.cpp -o build/consumer-compiled-pkgconfig \
  $(PKG_CONFIG_PATH="$stage_compiled/share/pkgconfig" pkg-config --libs heatpose)
build/consumer-compiled-pkgconfig

step "python: the module (pybind11), its pytest suite, its install"
bash scripts/python.sh

step "all checks passed"
