find_package(Catch2 REQUIRED)  # Debian's catch2 package: Catch2 v2, <catch2/catch.hpp>
include(Catch)

# Every tests/test_<area>.cpp holds one area's test cases; shared test helpers live in
# tests/support/. HEATPOSE_TESTS_HOSTILE_ONLY (the asan-release preset) builds only the
# hostile-input tests and the fuzz replays.
if(HEATPOSE_TESTS_HOSTILE_ONLY)
  set(HEATPOSE_TEST_SOURCES "")
else()
  file(GLOB HEATPOSE_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
  # Need optional packages: built by tests/cmake/calibration.cmake and tests/cmake/metrics.cmake
  # (test_bop_dataset: heatpose-bop's dataset reader, tools/bop/) when they are found.
  list(FILTER HEATPOSE_TEST_SOURCES EXCLUDE REGEX "/test_(calibration|bop_dataset)\\.cpp$")
endif()
# The areas of one group share most of their instantiations (the pipeline, the solvers, the
# metrics), so each group is one executable, tests_<group>, compiled as unity sources of
# HEATPOSE_TEST_UNITY_<group> files each: GCC -O1 compiles test_pnp, test_ransac,
# test_pipeline and test_pose_uncertainty as one source in 50 s against 87 s as four. Every
# area keeps its own ctest names (test_pnp:<case>), discovered through Catch's filename tags:
# `tests_pose -# "[#test_pnp]"` runs one area by hand. A file in no group is its own
# executable, as test_alloc must be (it replaces the global operator new), and test_core is
# (the longest compile alone).
set(HEATPOSE_TEST_GROUPS geometry pose heatmap)
set(HEATPOSE_TEST_GROUP_geometry test_sampling test_spatial test_metrics test_heatmap_decode)
set(HEATPOSE_TEST_UNITY_geometry 2)
set(HEATPOSE_TEST_GROUP_pose test_pnp test_ransac test_pipeline test_pose_uncertainty test_rigid test_camera_models
                             test_parallel)
set(HEATPOSE_TEST_UNITY_pose 4)
set(HEATPOSE_TEST_GROUP_heatmap test_heatmap test_vsd test_synth test_synth_training test_mesh_io test_bop_evaluation)
set(HEATPOSE_TEST_UNITY_heatmap 6)
# HEATPOSE_TEST_QUICK_FLAGS: compile options for every test program but those holding the
# areas whose run time is the suite's (HEATPOSE_RUNTIME_HEAVY_TESTS, measured under ASan at
# -O0: together 360 s of the 440 s the whole suite's tests take). The asan preset sets -O0:
# under ASan a test object at -O0 compiles in about half the time of -O1 (test_core 32 s
# against 80 s) and these programs' tests run in seconds either way.
set(HEATPOSE_TEST_QUICK_FLAGS "" CACHE STRING "Compile options for the test programs that run quickly (asan preset: -O0)")
set(HEATPOSE_RUNTIME_HEAVY_TESTS test_sampling test_metrics test_spatial test_heatmap_decode)
set(_grouped "")
set(_programs "")
foreach(group IN LISTS HEATPOSE_TEST_GROUPS)
  list(APPEND _grouped ${HEATPOSE_TEST_GROUP_${group}})
endforeach()
foreach(source IN LISTS HEATPOSE_TEST_SOURCES)
  get_filename_component(name "${source}" NAME_WE)
  if(NOT name IN_LIST _grouped)
    heatpose_add_program(${name} "${source}")
    list(APPEND _programs ${name})
    set(_areas_${name} ${name})
  endif()
endforeach()
foreach(group IN LISTS HEATPOSE_TEST_GROUPS)
  set(_sources "")
  set(_areas "")
  foreach(name IN LISTS HEATPOSE_TEST_GROUP_${group})
    if("${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp" IN_LIST HEATPOSE_TEST_SOURCES)
      list(APPEND _sources "${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp")
      list(APPEND _areas ${name})
    elseif(NOT HEATPOSE_TESTS_HOSTILE_ONLY)
      message(FATAL_ERROR "HEATPOSE_TEST_GROUP_${group} lists ${name}, which is not a tests/test_*.cpp file")
    endif()
  endforeach()
  if(_sources)
    heatpose_add_program(tests_${group} ${_sources})
    set_target_properties(tests_${group} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${HEATPOSE_TEST_UNITY_${group}})
    list(APPEND _programs tests_${group})
    set(_areas_tests_${group} ${_areas})
  endif()
endforeach()
foreach(program IN LISTS _programs)
  set(_heavy OFF)
  foreach(area IN LISTS _areas_${program})
    if(area IN_LIST HEATPOSE_RUNTIME_HEAVY_TESTS)
      set(_heavy ON)
    endif()
  endforeach()
  if(HEATPOSE_TEST_QUICK_FLAGS AND NOT _heavy)
    separate_arguments(_quick_flags UNIX_COMMAND "${HEATPOSE_TEST_QUICK_FLAGS}")
    target_compile_options(${program} PRIVATE ${_quick_flags})
  endif()
  target_include_directories(${program} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(${program} PRIVATE Catch2::Catch2WithMain)
  if(program MATCHES "^tests_")
    foreach(area IN LISTS _areas_${program})
      catch_discover_tests(${program} TEST_SPEC "-#" "[#${area}]" TEST_PREFIX "${area}:" PROPERTIES TIMEOUT 600)
    endforeach()
  else()
    catch_discover_tests(${program} TEST_PREFIX "${program}:" PROPERTIES TIMEOUT 600)
  endif()
endforeach()

# Hostile input, one file per module (tests/hostile/<module>.cpp), in one executable: what a
# caller's data or options can get wrong must be an error in release builds too, so these
# also run with asserts off under ASan + UBSan (the asan-release preset).
file(GLOB HEATPOSE_HOSTILE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/hostile/*.cpp")
heatpose_add_program(test_hostile ${HEATPOSE_HOSTILE_SOURCES})
# The files share the pipeline's instantiations: compiled as two unity sources (one per core)
# they cost about half of eleven separate ones (GCC, ASan: 153 s against 281 s).
set_target_properties(test_hostile PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
target_include_directories(test_hostile PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(test_hostile PRIVATE Catch2::Catch2WithMain)
catch_discover_tests(test_hostile TEST_PREFIX "test_hostile:" PROPERTIES TIMEOUT 600)
# A decimal-comma locale for the hidden [locale] case, built without root by localedef into
# the build tree (Debian: the locales package provides the de_DE source).
find_program(HEATPOSE_LOCALEDEF localedef)
if(HEATPOSE_LOCALEDEF AND EXISTS "/usr/share/i18n/locales/de_DE")
  set(_locales "${CMAKE_CURRENT_BINARY_DIR}/locales")
  file(MAKE_DIRECTORY "${_locales}")
  add_test(NAME test_hostile_locale:make COMMAND "${HEATPOSE_LOCALEDEF}" -i de_DE -f UTF-8 "${_locales}/de_DE.UTF-8")
  set_tests_properties(test_hostile_locale:make PROPERTIES FIXTURES_SETUP heatpose_locale)
  add_test(NAME test_hostile_locale:decimal_comma COMMAND test_hostile "[locale]")
  set_tests_properties(test_hostile_locale:decimal_comma PROPERTIES FIXTURES_REQUIRED heatpose_locale
                       ENVIRONMENT "LOCPATH=${_locales}")
else()
  message(STATUS "heatpose: localedef or the de_DE locale source missing (Debian: locales); locale test skipped")
endif()

# Self-contained headers: every public header compiles alone; everything compiles without exceptions.
# Only parsing and instantiation matter here, so these objects build at -O0 without debug
# info (several times faster than the tests' flags). Off in the sanitizer build.
if(HEATPOSE_HEADER_CHECK AND NOT HEATPOSE_TESTS_HOSTILE_ONLY)
  file(GLOB_RECURSE HEATPOSE_PUBLIC_HEADERS CONFIGURE_DEPENDS
    RELATIVE "${PROJECT_SOURCE_DIR}/include" "${PROJECT_SOURCE_DIR}/include/heatpose/*.hpp")
  set(_header_check_sources "")
  foreach(header IN LISTS HEATPOSE_PUBLIC_HEADERS)
    string(MAKE_C_IDENTIFIER "${header}" stem)
    set(cpp "${CMAKE_CURRENT_BINARY_DIR}/header_check/${stem}.cpp")
    set(content "#include <${header}>\n#include <${header}>  // include guard / pragma once\n")
    if(EXISTS "${cpp}")
      file(READ "${cpp}" old)
    else()
      set(old "")
    endif()
    if(NOT old STREQUAL content)
      file(WRITE "${cpp}" "${content}")
    endif()
    list(APPEND _header_check_sources "${cpp}")
  endforeach()
  add_library(heatpose_header_check OBJECT ${_header_check_sources})
  # Without exceptions, the two umbrella headers (every public header at once) are enough: the
  # one-by-one pass above already proves each header self-contained.
  add_library(heatpose_header_check_noexcept OBJECT "${CMAKE_CURRENT_BINARY_DIR}/header_check/heatpose_heatpose_hpp.cpp"
                                                   "${CMAKE_CURRENT_BINARY_DIR}/header_check/heatpose_synth_hpp.cpp")
  target_compile_options(heatpose_header_check_noexcept PRIVATE -fno-exceptions)
  foreach(target IN ITEMS heatpose_header_check heatpose_header_check_noexcept)
    target_link_libraries(${target} PRIVATE heatpose::heatpose heatpose_dev_flags)
    target_compile_options(${target} PRIVATE -O0 -g0)
  endforeach()
endif()

# The architecture rule: every include in include/heatpose points down the layers.
if(NOT HEATPOSE_TESTS_HOSTILE_ONLY)
  add_test(NAME include_layering COMMAND "${CMAKE_COMMAND}" -DROOT=${PROJECT_SOURCE_DIR} -P
           "${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake")
endif()

# Area-specific extras (fuzz replays, data generators): tests/cmake/<area>.cmake.
if(HEATPOSE_TESTS_HOSTILE_ONLY)
  set(HEATPOSE_TEST_EXTRAS "${CMAKE_CURRENT_SOURCE_DIR}/cmake/fuzz.cmake" "${CMAKE_CURRENT_SOURCE_DIR}/cmake/core.cmake")
else()
  file(GLOB HEATPOSE_TEST_EXTRAS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmake/*.cmake")
endif()
foreach(extra IN LISTS HEATPOSE_TEST_EXTRAS)
  include("${extra}")
endforeach()
