# Which examples this configuration builds: every examples/<name>.cpp, unless it needs an
# optional Debian package that is missing. Decided once, at the top level, before tests/
# (which runs some of the examples) and examples/ (which builds them) are configured:
# HEATPOSE_EXAMPLES lists the names, HEATPOSE_EXAMPLE_SOURCE_<name> the source.
find_package(nlohmann_json QUIET)  # nlohmann-json3-dev: libtorch_pose
find_path(HEATPOSE_STB_INCLUDE_DIR stb_easy_font.h PATH_SUFFIXES stb)  # libstb-dev: text in pictures
find_package(Torch QUIET)  # libtorch-dev: libtorch_pose (a learned network in the loop)
include("${CMAKE_CURRENT_LIST_DIR}/HeatposeCalibration.cmake")  # libyaml-cpp-dev, libtinyxml2-dev: common/calibration.hpp

# Every example and the optional packages it needs, declared here (a new examples/<name>.cpp
# must be added to this table: configuring fails otherwise; the command-line tools, tools/,
# have their own table in cmake/HeatposeTools.cmake):
#   json   nlohmann-json3-dev          stb   libstb-dev (text in pictures: common/image.hpp, draw.hpp)
#   torch  libtorch-dev (scripts/network.sh installs it)
#   calibration  libyaml-cpp-dev + libtinyxml2-dev (common/calibration.hpp)
set(HEATPOSE_EXAMPLE_TABLE
  "decode_heatmaps: stb"
  "demo: stb"
  "keypoint_study:"
  "libtorch_pose: json torch stb"
  "network_output:"
  "pnp_ransac:"
  "select_keypoints: stb")

set(HEATPOSE_EXAMPLES "")
foreach(_row IN LISTS HEATPOSE_EXAMPLE_TABLE)
  string(REGEX MATCH "^([a-z_0-9]+):(.*)$" _match "${_row}")
  set(_name "${CMAKE_MATCH_1}")
  string(REGEX MATCHALL "[a-z?]+" _needs "${CMAKE_MATCH_2}")
  set(HEATPOSE_EXAMPLE_NEEDS_${_name} ${_needs})
  set(_missing "")
  foreach(_need IN LISTS _needs)
    if(_need STREQUAL "json" AND NOT nlohmann_json_FOUND)
      set(_missing "nlohmann-json3-dev")
    elseif(_need STREQUAL "torch" AND NOT Torch_FOUND)
      set(_missing "libtorch-dev; scripts/network.sh installs it")
    elseif(_need STREQUAL "calibration" AND NOT TARGET heatpose_calibration)
      set(_missing "libyaml-cpp-dev and libtinyxml2-dev")
    elseif(_need STREQUAL "stb" AND NOT HEATPOSE_STB_INCLUDE_DIR)
      set(_missing "libstb-dev for the text in its pictures")
    endif()
  endforeach()
  if(_missing)
    message(STATUS "heatpose: skipping example ${_name} (needs ${_missing})")
  else()
    list(APPEND HEATPOSE_EXAMPLES ${_name})
    get_filename_component(HEATPOSE_EXAMPLE_SOURCE_${_name} "${CMAKE_CURRENT_LIST_DIR}/../examples/${_name}.cpp" ABSOLUTE)
  endif()
endforeach()
file(GLOB _heatpose_example_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_LIST_DIR}/../examples/*.cpp")
foreach(_source IN LISTS _heatpose_example_sources)
  get_filename_component(_name "${_source}" NAME_WE)
  if(NOT DEFINED HEATPOSE_EXAMPLE_NEEDS_${_name} AND NOT "${_name}:" IN_LIST HEATPOSE_EXAMPLE_TABLE)
    message(FATAL_ERROR "heatpose: examples/${_name}.cpp is not in HEATPOSE_EXAMPLE_TABLE (cmake/HeatposeExamples.cmake): "
                        "declare the optional packages it needs there")
  endif()
endforeach()
