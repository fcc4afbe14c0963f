# Every examples/<name>.cpp is one program, a small one showing one feature (the command-line
# tools are in tools/). Shared example helpers (command lines, PNG/SVG output with text) live
# in examples/common/. Examples may use extras from Debian (nlohmann-json3-dev, libstb-dev,
# libtorch-dev, and libyaml-cpp-dev + libtinyxml2-dev for common/calibration.hpp's reader);
# the library itself never does. Which examples are built: cmake/HeatposeExamples.cmake.
foreach(name IN LISTS HEATPOSE_EXAMPLES)
  set(needs ${HEATPOSE_EXAMPLE_NEEDS_${name}})  # declared in cmake/HeatposeExamples.cmake
  heatpose_add_program(${name} "${HEATPOSE_EXAMPLE_SOURCE_${name}}")
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  if("stb" IN_LIST needs)
    target_include_directories(${name} SYSTEM PRIVATE "${HEATPOSE_STB_INCLUDE_DIR}")
  endif()
  if("calibration" IN_LIST needs)  # cmake/HeatposeCalibration.cmake
    target_link_libraries(${name} PRIVATE heatpose_calibration)
  endif()
  if("json" IN_LIST needs)
    target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  endif()
  if("torch" IN_LIST needs)
    target_link_libraries(${name} PRIVATE ${TORCH_LIBRARIES})
    target_include_directories(${name} SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  endif()
endforeach()
