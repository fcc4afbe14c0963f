# Every examples/<name>.cpp is one program. Shared example helpers (command lines, PNG/SVG
# output with text) live in examples/common/. Examples may use extras from Debian
# (nlohmann-json3-dev, libstb-dev, libpng-dev, libtorch-dev, and libyaml-cpp-dev +
# libtinyxml2-dev for common/calibration.hpp's reader); the library itself never
# does. Which examples are built: cmake/HeatposeExamples.cmake.
foreach(name IN LISTS HEATPOSE_EXAMPLES)
  set(source "${HEATPOSE_EXAMPLE_SOURCE_${name}}")
  file(READ "${source}" _text)
  heatpose_add_program(${name} "${source}")
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  if(_text MATCHES "common/(image|draw)\\.hpp")
    target_include_directories(${name} SYSTEM PRIVATE "${HEATPOSE_STB_INCLUDE_DIR}")
  endif()
  if(_text MATCHES "common/calibration\\.hpp")  # cmake/HeatposeCalibration.cmake
    target_link_libraries(${name} PRIVATE heatpose_calibration)
  endif()
  if(_text MATCHES "nlohmann/json.hpp")
    target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  endif()
  if(_text MATCHES "torch/script.h")
    target_link_libraries(${name} PRIVATE ${TORCH_LIBRARIES})
    target_include_directories(${name} SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  endif()
  if(_text MATCHES "HEATPOSE_HAVE_PNG" AND PNG_FOUND)
    target_compile_definitions(${name} PRIVATE HEATPOSE_HAVE_PNG=1)
    target_link_libraries(${name} PRIVATE PNG::PNG)
  endif()
endforeach()
