# calibration: the examples' calibration-file reader (examples/common/calibration.hpp, the
# heatpose_calibration library of cmake/HeatposeCalibration.cmake) on the OpenCV- and
# ROS-written files in tests/data/calibration/ and on hostile ones. Skipped when yaml-cpp or
# tinyxml2 is missing (Debian: libyaml-cpp-dev, libtinyxml2-dev; scripts/test.sh installs
# them). With OpenCV's core module (Debian: libopencv-core-dev) one more case writes fresh
# files through cv::FileStorage at test time and reads them back to full precision.
include("${PROJECT_SOURCE_DIR}/cmake/HeatposeCalibration.cmake")
if(TARGET heatpose_calibration)
  heatpose_add_program(test_calibration "${CMAKE_CURRENT_SOURCE_DIR}/test_calibration.cpp")
  target_include_directories(test_calibration PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(test_calibration PRIVATE heatpose_calibration Catch2::Catch2WithMain)
  target_compile_definitions(test_calibration PRIVATE
    "HEATPOSE_CALIBRATION_DATA=\"${CMAKE_CURRENT_SOURCE_DIR}/data/calibration\"")
  find_package(OpenCV QUIET COMPONENTS core)
  if(OpenCV_FOUND)
    target_compile_definitions(test_calibration PRIVATE HEATPOSE_HAVE_OPENCV=1)
    target_include_directories(test_calibration SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
    target_link_libraries(test_calibration PRIVATE opencv_core)
  else()
    message(STATUS "heatpose: OpenCV core not found (Debian: libopencv-core-dev); test_calibration reads only the checked-in files")
  endif()
  catch_discover_tests(test_calibration TEST_PREFIX "test_calibration:" PROPERTIES TIMEOUT 600)
else()
  message(STATUS "heatpose: skipping test_calibration (needs libyaml-cpp-dev and libtinyxml2-dev)")
endif()
