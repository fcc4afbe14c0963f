find_package(Catch2 REQUIRED)  # Debian's catch2 package: Catch2 v2, <catch2/catch.hpp>
include(Catch)

# Every tests/test_<area>.cpp is one Catch2 executable; its test cases are discovered into
# ctest. Shared test helpers live in tests/support/.
file(GLOB HEATPOSE_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
foreach(source IN LISTS HEATPOSE_TEST_SOURCES)
  get_filename_component(name "${source}" NAME_WE)
  heatpose_add_program(${name} "${source}")
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain)
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 600)
endforeach()

# Self-contained headers: every public header compiles alone; everything compiles without exceptions.
# Only parsing and instantiation matter here, so these objects build at -O0 without debug
# info (several times faster than the tests' flags). Off in the sanitizer build.
if(HEATPOSE_HEADER_CHECK)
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
add_test(NAME include_layering COMMAND "${CMAKE_COMMAND}" -DROOT=${PROJECT_SOURCE_DIR} -P
         "${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake")

# Area-specific extras (fuzz replays, data generators): tests/cmake/<area>.cmake.
file(GLOB HEATPOSE_TEST_EXTRAS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmake/*.cmake")
foreach(extra IN LISTS HEATPOSE_TEST_EXTRAS)
  include("${extra}")
endforeach()
