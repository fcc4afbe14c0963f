cmake_minimum_required(VERSION 3.16)

# The version lives in include/heatpose/version.hpp (single source of truth).
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/include/heatpose/version.hpp" _heatpose_version_hpp)
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "#define HEATPOSE_VERSION_${_part} ([0-9]+)" _ "${_heatpose_version_hpp}")
  set(_heatpose_version_${_part} "${CMAKE_MATCH_1}")
endforeach()

project(heatpose
  VERSION ${_heatpose_version_MAJOR}.${_heatpose_version_MINOR}.${_heatpose_version_PATCH}
  DESCRIPTION "Keypoint heatmaps to 6D object poses: sampling, decoding, PnP + RANSAC, metrics"
  LANGUAGES CXX)

# Extras only when we are the top-level project (add_subdirectory / FetchContent users build
# nothing of ours and see none of our warnings).
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(HEATPOSE_IS_TOP_LEVEL ON)
else()
  set(HEATPOSE_IS_TOP_LEVEL OFF)
endif()
option(HEATPOSE_BUILD_TESTS "Build heatpose's tests" ${HEATPOSE_IS_TOP_LEVEL})
option(HEATPOSE_BUILD_EXAMPLES "Build heatpose's examples" ${HEATPOSE_IS_TOP_LEVEL})
option(HEATPOSE_BUILD_TOOLS "Build (and install) heatpose's command-line tools: heatpose-bop (needs nlohmann-json3-dev)" ${HEATPOSE_IS_TOP_LEVEL})
option(HEATPOSE_BUILD_BENCHMARKS "Build heatpose's benchmarks (needs Google Benchmark)" ${HEATPOSE_IS_TOP_LEVEL})
option(HEATPOSE_WERROR "Treat warnings as errors in heatpose's own targets" OFF)
option(HEATPOSE_SANITIZE "Build heatpose's own targets with ASan + UBSan" OFF)
option(HEATPOSE_ASSERTS "Keep HEATPOSE_ASSERT on in heatpose's own targets in every build type" OFF)
option(HEATPOSE_TESTS_HOSTILE_ONLY "With the tests: build only the hostile-input tests and the fuzz replays (asan-release preset)" OFF)
option(HEATPOSE_HEADER_CHECK "With the tests: compile every public header alone, with and without exceptions" ON)
option(HEATPOSE_INSTALL "Generate heatpose's install rules" ON)
option(HEATPOSE_BUILD_PYTHON "Build the Python module (needs pybind11-dev, python3-dev, python3-numpy)" OFF)

option(HEATPOSE_CCACHE "Compile heatpose's own targets through ccache when it is installed" ${HEATPOSE_IS_TOP_LEVEL})
if(HEATPOSE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(HEATPOSE_CCACHE_PROGRAM ccache)
  if(HEATPOSE_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${HEATPOSE_CCACHE_PROGRAM}")
  endif()
endif()

include(GNUInstallDirs)  # before any $<INSTALL_INTERFACE:...>

find_package(Eigen3 REQUIRED NO_MODULE)  # unversioned: Debian's 3.4 config rejects ranges
if(Eigen3_VERSION VERSION_LESS 3.3)
  message(FATAL_ERROR "heatpose needs Eigen >= 3.3 (found ${Eigen3_VERSION})")
endif()

add_library(heatpose INTERFACE)
add_library(heatpose::heatpose ALIAS heatpose)
target_compile_features(heatpose INTERFACE cxx_std_17)
target_include_directories(heatpose INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(heatpose INTERFACE Eigen3::Eigen)

# Compiled mode (the fmt/spdlog pattern): the headers stay the whole library, and
# heatpose_compiled holds the float/double instantiations of every public entry point (each
# camera model where one is taken; the lists are the HEATPOSE_INSTANTIATE_* macros beside each
# template, tests/check_compiled_mode.cmake checks them) once; linking heatpose::heatpose then
# defines HEATPOSE_COMPILED_LIBRARY=1, so user translation units declare those instantiations
# `extern template` instead of compiling them. Off by default: header-only.
option(HEATPOSE_COMPILED "Build heatpose_compiled and make heatpose::heatpose use it" OFF)
if(HEATPOSE_COMPILED)
  add_library(heatpose_compiled STATIC
    src/compiled_pipeline.cpp src/compiled_pipeline_rgbd.cpp src/compiled_pnp.cpp src/compiled_model.cpp
    src/compiled_heatmap.cpp src/compiled_metrics.cpp)
  add_library(heatpose::heatpose_compiled ALIAS heatpose_compiled)
  target_compile_features(heatpose_compiled PUBLIC cxx_std_17)
  target_include_directories(heatpose_compiled PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_definitions(heatpose_compiled PUBLIC HEATPOSE_COMPILED_LIBRARY=1)
  target_link_libraries(heatpose_compiled PUBLIC Eigen3::Eigen)
  set_target_properties(heatpose_compiled PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(heatpose INTERFACE heatpose_compiled)
endif()

if(HEATPOSE_BUILD_TESTS OR HEATPOSE_BUILD_EXAMPLES OR HEATPOSE_BUILD_TOOLS OR HEATPOSE_BUILD_BENCHMARKS OR HEATPOSE_BUILD_PYTHON)
  include(cmake/HeatposeWarnings.cmake)
  if(HEATPOSE_COMPILED)  # our warnings (and sanitizers) for the library too, never exported
    target_link_libraries(heatpose_compiled PRIVATE $<BUILD_INTERFACE:heatpose_dev_flags>)
  endif()
endif()

set(HEATPOSE_EXAMPLES "")
if(HEATPOSE_BUILD_EXAMPLES)
  include(cmake/HeatposeExamples.cmake)  # HEATPOSE_EXAMPLES: what examples/ builds, tests/ runs
endif()
set(HEATPOSE_TOOLS "")
if(HEATPOSE_BUILD_TOOLS)
  include(cmake/HeatposeTools.cmake)  # HEATPOSE_TOOLS: what tools/ builds and installs
  add_subdirectory(tools)  # before tests/, which tests the tools' parts (their library targets)
endif()
if(HEATPOSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HEATPOSE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(HEATPOSE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(HEATPOSE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(HEATPOSE_INSTALL)
  include(CMakePackageConfigHelpers)
  if(HEATPOSE_COMPILED)  # a static library: arch-dependent
    set(HEATPOSE_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/heatpose")
    set(_heatpose_arch "")
  else()                 # headers only: arch-independent
    set(HEATPOSE_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/cmake/heatpose")
    set(_heatpose_arch ARCH_INDEPENDENT)
  endif()
  install(DIRECTORY include/heatpose DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
  if(HEATPOSE_COMPILED)
    install(TARGETS heatpose heatpose_compiled EXPORT heatposeTargets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
    set(HEATPOSE_PC_CFLAGS " -DHEATPOSE_COMPILED_LIBRARY=1")
    set(HEATPOSE_PC_LIBS "Libs: -L\${prefix}/${CMAKE_INSTALL_LIBDIR} -lheatpose_compiled")
  else()
    install(TARGETS heatpose EXPORT heatposeTargets)
    set(HEATPOSE_PC_CFLAGS "")
    set(HEATPOSE_PC_LIBS "")
  endif()
  install(EXPORT heatposeTargets NAMESPACE heatpose:: DESTINATION ${HEATPOSE_CMAKE_DIR})
  configure_package_config_file(cmake/heatposeConfig.cmake.in
    "${CMAKE_CURRENT_BINARY_DIR}/heatposeConfig.cmake"
    INSTALL_DESTINATION ${HEATPOSE_CMAKE_DIR})
  write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/heatposeConfigVersion.cmake"
    COMPATIBILITY SameMajorVersion ${_heatpose_arch})
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/heatposeConfig.cmake"
                "${CMAKE_CURRENT_BINARY_DIR}/heatposeConfigVersion.cmake"
          DESTINATION ${HEATPOSE_CMAKE_DIR})
  configure_file(cmake/heatpose.pc.in "${CMAKE_CURRENT_BINARY_DIR}/heatpose.pc" @ONLY)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/heatpose.pc" DESTINATION ${CMAKE_INSTALL_DATADIR}/pkgconfig)
  install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
  if(HEATPOSE_TOOLS)  # the commands (heatpose-bop), when their packages were found
    install(TARGETS ${HEATPOSE_TOOLS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()
