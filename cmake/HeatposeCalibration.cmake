# heatpose_calibration: the examples' calibration-file reader (examples/common/calibration.hpp:
# OpenCV FileStorage YAML/XML and ROS camera_info), a small static library so that yaml-cpp
# and tinyxml2 (Debian: libyaml-cpp-dev, libtinyxml2-dev) stay out of every translation unit
# that includes the header. Not part of heatpose. Defined only when both are found: test for
# `if(TARGET heatpose_calibration)`. Included by the examples and the tests, whichever first.
include_guard(GLOBAL)

find_package(yaml-cpp QUIET)
find_package(tinyxml2 QUIET)
find_package(PkgConfig QUIET)
if(TARGET yaml-cpp::yaml-cpp)      # yaml-cpp >= 0.8
  set(_heatpose_yaml_cpp yaml-cpp::yaml-cpp)
elseif(TARGET yaml-cpp)            # yaml-cpp 0.7 (Debian 12)
  set(_heatpose_yaml_cpp yaml-cpp)
elseif(PKG_CONFIG_FOUND)
  pkg_check_modules(HEATPOSE_YAML_CPP QUIET IMPORTED_TARGET yaml-cpp)
  if(HEATPOSE_YAML_CPP_FOUND)
    set(_heatpose_yaml_cpp PkgConfig::HEATPOSE_YAML_CPP)
  endif()
endif()
if(TARGET tinyxml2::tinyxml2)
  set(_heatpose_tinyxml2 tinyxml2::tinyxml2)
elseif(PKG_CONFIG_FOUND)
  pkg_check_modules(HEATPOSE_TINYXML2 QUIET IMPORTED_TARGET tinyxml2)
  if(HEATPOSE_TINYXML2_FOUND)
    set(_heatpose_tinyxml2 PkgConfig::HEATPOSE_TINYXML2)
  endif()
endif()

if(_heatpose_yaml_cpp AND _heatpose_tinyxml2)
  add_library(heatpose_calibration STATIC "${PROJECT_SOURCE_DIR}/examples/common/calibration.cpp")
  target_include_directories(heatpose_calibration PUBLIC "${PROJECT_SOURCE_DIR}/examples")
  target_link_libraries(heatpose_calibration PUBLIC heatpose::heatpose PRIVATE heatpose_dev_flags)
  # Imported targets: their include directories are SYSTEM, so our warnings stay ours.
  target_link_libraries(heatpose_calibration PRIVATE ${_heatpose_yaml_cpp} ${_heatpose_tinyxml2})
else()
  message(STATUS "heatpose: calibration-file reader not built (needs libyaml-cpp-dev and libtinyxml2-dev)")
endif()
