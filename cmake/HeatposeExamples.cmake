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

include("${CMAKE_CURRENT_LIST_DIR}/HeatposePrograms.cmake")
heatpose_select_programs(example "${CMAKE_CURRENT_LIST_DIR}/../examples" HEATPOSE_EXAMPLE_TABLE HEATPOSE_EXAMPLES)
