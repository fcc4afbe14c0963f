# Compiled mode covers every public entry point. Three checks, each failing with the names:
#  1. every public function template (namespace heatpose, outside detail/ and synth/, found by
#     scanning the headers) is called by benchmarks/compile_cost/whole_application.cpp, the
#     whole-application translation unit, unless listed in `exempt` below with its reason;
#  2. that TU, compiled with HEATPOSE_COMPILED_LIBRARY=1 at -O0 (where every function it uses is
#     either emitted or left undefined, none inlined away), defines none of them nor any
#     out-of-class member of a public class template: each one is an `extern template` whose
#     body lives in the library;
#  3. it links against the library (LIBRARY): every declared instantiation is defined there.
# So a new entry point without an instantiation fails 1 (not called) or 2 (called, compiled in
# the user's TU); an instantiation declared but not compiled into the library fails 3.
# Run: cmake -DROOT=<repo> -DCXX=<compiler> -DLIBRARY=<libheatpose_compiled.a>
#            -DFLAGS="<include flags>" -DWORK=<scratch dir> -P tests/check_compiled_mode.cmake
foreach(var ROOT CXX LIBRARY WORK)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_compiled_mode.cmake: -D${var}=... is required")
  endif()
endforeach()
cmake_policy(SET CMP0007 NEW)  # list(FILTER) keeps empty elements out of the way
separate_arguments(flags UNIX_COMMAND "${FLAGS}")

# One list element per line of `text`: CMake lists split at ';' and treat brackets specially,
# so those become ',' and parentheses first (no pattern below looks for them).
function(split_lines text out)
  string(REPLACE ";" "," text "${text}")
  string(REPLACE "[" "(" text "${text}")
  string(REPLACE "]" ")" text "${text}")
  string(REPLACE "\n" ";" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

# Generic over the caller's types, so no instantiation can be prebuilt for them:
set(exempt
  view_from_dlpack  # needs dlpack.h's DLTensor (an optional dependency)
  nchw_view nhwc_view chw_view hwc_view float16_view bfloat16_view validate_view  # views of any element type
  linemod_camera  # returns constants
  # generic over the caller's estimator; the shipped ones run inside solve_pnp_ransac / solve_rigid_ransac:
  ransac ransac_scored ransac_accept ransac_inliers ransac_ranking)

# 1. The scan: a line `template <...>` at namespace heatpose scope, then the first line at column 0
#    naming `name(` or `Class<...>::name(`. Namespaces open as `namespace x {` and close as
#    `}  // namespace x` (clang-format), so their depth is tracked line by line.
file(GLOB_RECURSE headers "${ROOT}/include/heatpose/*.hpp")
list(FILTER headers EXCLUDE REGEX "/(detail|synth)/|/synth\\.hpp$")
set(functions "")
set(members "")
foreach(header IN LISTS headers)
  file(READ "${header}" text)
  split_lines("${text}" lines)
  set(depth 0)
  set(in_heatpose 0)
  set(pending 0)
  foreach(line IN LISTS lines)
    if(line MATCHES "^namespace ([a-z_]+) {")
      if(depth EQUAL 0 AND CMAKE_MATCH_1 STREQUAL "heatpose")
        set(in_heatpose 1)
      endif()
      math(EXPR depth "${depth} + 1")
      continue()
    elseif(line MATCHES "^}  // namespace")
      math(EXPR depth "${depth} - 1")
      continue()
    endif()
    if(NOT depth EQUAL 1 OR NOT in_heatpose)
      continue()
    endif()
    if(line MATCHES "^template <")
      set(pending 1)
    elseif(pending AND line MATCHES "^(struct|class|using|inline constexpr|constexpr) ")
      set(pending 0)
    elseif(pending AND line MATCHES "^[A-Za-z].*[ *&]([A-Za-z_0-9]+)<[^:]*>::([a-z_0-9]+)\\(")
      list(APPEND members "${CMAKE_MATCH_1}::${CMAKE_MATCH_2}")
      set(pending 0)
    elseif(pending AND line MATCHES "^[A-Za-z].*[ *&:]([a-z_0-9]+)\\(")
      list(APPEND functions "${CMAKE_MATCH_1}")
      set(pending 0)
    elseif(pending AND NOT line MATCHES "^ ")
      set(pending 0)
    endif()
  endforeach()
endforeach()
list(REMOVE_DUPLICATES functions)
list(REMOVE_DUPLICATES members)
list(REMOVE_ITEM functions ${exempt})
list(LENGTH functions n_functions)
list(LENGTH members n_members)
if(n_functions LESS 60)  # the scan itself must not break silently
  message(FATAL_ERROR "check_compiled_mode.cmake: the header scan found only ${n_functions} entry points")
endif()

set(app "${ROOT}/benchmarks/compile_cost/whole_application.cpp")
file(READ "${app}" app_text)
set(missing "")
foreach(name IN LISTS functions)
  if(NOT app_text MATCHES "[^a-z_0-9]${name}[<(]")
    list(APPEND missing "${name}")
  endif()
endforeach()
if(missing)
  message(FATAL_ERROR "check_compiled_mode.cmake: public entry points the whole-application TU does not call "
                      "(call them in ${app} and give them compiled-mode instantiations, or exempt them here "
                      "with the reason): ${missing}")
endif()

# 2. Compile at -O0 and read the object's definitions.
file(MAKE_DIRECTORY "${WORK}")
execute_process(COMMAND "${CXX}" -std=c++17 -DHEATPOSE_COMPILED_LIBRARY=1 -O0 -g0 ${flags} -I${ROOT}/include
                        -c "${app}" -o "${WORK}/whole_application.o"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_compiled_mode.cmake: whole_application.cpp does not compile in compiled mode:\n${err}")
endif()
execute_process(COMMAND nm -C --defined-only "${WORK}/whole_application.o" OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_compiled_mode.cmake: nm failed on whole_application.o")
endif()
split_lines("${symbols}" symbols)
list(FILTER symbols INCLUDE REGEX "^[0-9a-f]+ [TW] .*heatpose::")
set(compiled_here "")
foreach(name IN LISTS functions)
  if(symbols MATCHES "heatpose::${name}[<(]")
    list(APPEND compiled_here "${name}")
  endif()
endforeach()
foreach(member IN LISTS members)
  string(REPLACE "::" ";" parts "${member}")
  list(GET parts 0 class)
  list(GET parts 1 name)
  if(symbols MATCHES "heatpose::${class}<[^;,]*>::${name}\\(")
    list(APPEND compiled_here "${member}")
  endif()
endforeach()
if(compiled_here)
  message(FATAL_ERROR "check_compiled_mode.cmake: compiled in the user's translation unit although compiled "
                      "mode should provide them (no HEATPOSE_INSTANTIATE_* line declares the instantiation "
                      "whole_application.cpp uses): ${compiled_here}")
endif()

# 3. Link: the library defines what the TU left undefined.
file(WRITE "${WORK}/main.cpp" "int main() { return 0; }\n")
execute_process(COMMAND "${CXX}" "${WORK}/whole_application.o" "${WORK}/main.cpp" "${LIBRARY}" -pthread
                        -o "${WORK}/whole_application"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_compiled_mode.cmake: declared instantiations missing from ${LIBRARY}:\n${err}")
endif()
message(STATUS "compiled mode covers ${n_functions} public function templates and ${n_members} out-of-class members")
