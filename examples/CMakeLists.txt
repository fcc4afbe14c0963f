# Every examples/<name>.cpp is one program. Shared example helpers (PNG/SVG output, demo
# meshes) live in examples/common/. Examples may use header-only extras from Debian
# (nlohmann-json3-dev); the library itself never does.
find_package(nlohmann_json QUIET)
find_package(PNG QUIET)  # libpng-dev: 16-bit depth images for evaluate_bop's VSD
file(GLOB HEATPOSE_EXAMPLE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(source IN LISTS HEATPOSE_EXAMPLE_SOURCES)
  get_filename_component(name "${source}" NAME_WE)
  file(READ "${source}" _text)
  if(_text MATCHES "nlohmann/json.hpp" AND NOT nlohmann_json_FOUND)
    message(STATUS "heatpose: skipping example ${name} (needs nlohmann-json3-dev)")
    continue()
  endif()
  heatpose_add_program(${name} "${source}")
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  if(_text MATCHES "nlohmann/json.hpp")
    target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  endif()
  if(_text MATCHES "HEATPOSE_HAVE_PNG" AND PNG_FOUND)
    target_compile_definitions(${name} PRIVATE HEATPOSE_HAVE_PNG=1)
    target_link_libraries(${name} PRIVATE PNG::PNG)
  endif()
endforeach()
