# Which command-line tools this configuration builds and installs: every tools/<name>.cpp,
# installed as <name> with '-' for '_' (heatpose_bop -> heatpose-bop), unless it needs an
# optional Debian package that is missing. Decided once, at the top level, before tools/
# (which builds them) and tests/ (which runs them and tests their components):
# HEATPOSE_TOOLS lists the names, HEATPOSE_TOOL_NEEDS_<name> what each needs.
find_package(nlohmann_json QUIET)  # nlohmann-json3-dev: heatpose_bop
find_package(PNG QUIET)  # libpng-dev: 16-bit depth images for heatpose_bop's VSD

# Every tool and the optional packages it and its components (tools/<area>/) need, declared
# here (a new tools/<name>.cpp must be added to this table: configuring fails otherwise):
#   json   nlohmann-json3-dev          png   libpng-dev (16-bit depth images)
set(HEATPOSE_TOOL_TABLE
  "heatpose_bop: json png?")
# (png? : used when found, the tool builds without it.)

set(HEATPOSE_TOOLS "")
foreach(_row IN LISTS HEATPOSE_TOOL_TABLE)
  string(REGEX MATCH "^([a-z_0-9]+):(.*)$" _match "${_row}")
  set(_name "${CMAKE_MATCH_1}")
  string(REGEX MATCHALL "[a-z?]+" _needs "${CMAKE_MATCH_2}")
  set(HEATPOSE_TOOL_NEEDS_${_name} ${_needs})
  set(_missing "")
  foreach(_need IN LISTS _needs)
    if(_need STREQUAL "json" AND NOT nlohmann_json_FOUND)
      set(_missing "nlohmann-json3-dev")
    endif()
  endforeach()
  if(_missing)
    message(STATUS "heatpose: skipping tool ${_name} (needs ${_missing})")
  else()
    list(APPEND HEATPOSE_TOOLS ${_name})
  endif()
endforeach()
file(GLOB _heatpose_tool_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_LIST_DIR}/../tools/*.cpp")
foreach(_source IN LISTS _heatpose_tool_sources)
  get_filename_component(_name "${_source}" NAME_WE)
  if(NOT DEFINED HEATPOSE_TOOL_NEEDS_${_name} AND NOT "${_name}:" IN_LIST HEATPOSE_TOOL_TABLE)
    message(FATAL_ERROR "heatpose: tools/${_name}.cpp is not in HEATPOSE_TOOL_TABLE (cmake/HeatposeTools.cmake): "
                        "declare the optional packages it needs there")
  endif()
endforeach()
