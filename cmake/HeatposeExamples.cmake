# Which examples this configuration builds: every examples/<name>.cpp, unless it needs an
# optional Debian package that is missing. Decided once, at the top level, before tests/
# (which runs some of the examples) and examples/ (which builds them) are configured:
# HEATPOSE_EXAMPLES lists the names, HEATPOSE_EXAMPLE_SOURCE_<name> the source.
find_package(nlohmann_json QUIET)  # nlohmann-json3-dev: evaluate_bop, libtorch_pose
find_package(PNG QUIET)  # libpng-dev: 16-bit depth images for evaluate_bop's VSD
find_path(HEATPOSE_STB_INCLUDE_DIR stb_easy_font.h PATH_SUFFIXES stb)  # libstb-dev: text in pictures
find_package(Torch QUIET)  # libtorch-dev: libtorch_pose (a learned network in the loop)
include("${CMAKE_CURRENT_LIST_DIR}/HeatposeCalibration.cmake")  # libyaml-cpp-dev, libtinyxml2-dev: common/calibration.hpp

set(HEATPOSE_EXAMPLES "")
file(GLOB _heatpose_example_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_LIST_DIR}/../examples/*.cpp")
foreach(_source IN LISTS _heatpose_example_sources)
  get_filename_component(_name "${_source}" NAME_WE)
  file(READ "${_source}" _text)
  if(_text MATCHES "nlohmann/json.hpp" AND NOT nlohmann_json_FOUND)
    message(STATUS "heatpose: skipping example ${_name} (needs nlohmann-json3-dev)")
  elseif(_text MATCHES "torch/script.h" AND NOT Torch_FOUND)
    message(STATUS "heatpose: skipping example ${_name} (needs libtorch-dev; scripts/network.sh installs it)")
  elseif(_text MATCHES "common/calibration\\.hpp" AND NOT TARGET heatpose_calibration)
    message(STATUS "heatpose: skipping example ${_name} (needs libyaml-cpp-dev and libtinyxml2-dev for calibration files)")
  elseif(_text MATCHES "common/(image|draw)\\.hpp" AND NOT HEATPOSE_STB_INCLUDE_DIR)
    message(STATUS "heatpose: skipping example ${_name} (needs libstb-dev for the text in its pictures)")
  else()
    list(APPEND HEATPOSE_EXAMPLES ${_name})
    get_filename_component(HEATPOSE_EXAMPLE_SOURCE_${_name} "${_source}" ABSOLUTE)
  endif()
endforeach()
