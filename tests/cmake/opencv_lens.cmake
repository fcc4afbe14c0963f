# opencv_lens: the lens models (core/opencv_camera.hpp, core/fisheye_camera.hpp) against
# OpenCV itself in the same process: cv::projectPoints and cv::fisheye::projectPoints over
# the whole image for every coefficient count, and the undistortion residual beside
# cv::undistortPoints'. Built when OpenCV's calib3d is found (Debian: libopencv-dev, which
# scripts/test.sh installs); without it the closed forms and properties of
# tests/test_camera_models.cpp still run.
find_package(OpenCV QUIET COMPONENTS core calib3d)
if(OpenCV_FOUND)
  heatpose_add_program(test_opencv_lens "${CMAKE_CURRENT_SOURCE_DIR}/opencv/test_opencv_lens.cpp")
  target_include_directories(test_opencv_lens PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_include_directories(test_opencv_lens SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(test_opencv_lens PRIVATE opencv_core opencv_calib3d Catch2::Catch2WithMain)
  catch_discover_tests(test_opencv_lens TEST_PREFIX "test_opencv_lens:" PROPERTIES TIMEOUT 600)
else()
  message(STATUS "heatpose: OpenCV calib3d not found (Debian: libopencv-dev); test_opencv_lens skipped")
endif()
