# heatpose's command-line tools: every tools/<name>.cpp is one installed command, <name> with
# '-' for '_' (heatpose_bop -> build/<preset>/tools/heatpose-bop, installed into bin/ when
# HEATPOSE_INSTALL is on). A tool's parts live in tools/<area>/, those that tests/ tests alone
# as small static libraries. Tools may use extras from Debian (nlohmann-json3-dev,
# libpng-dev); the library itself never does. Which tools are built, and what each needs:
# cmake/HeatposeTools.cmake. Examples (examples/) are something else: small programs, one
# feature each, not installed; tools share only the examples' command-line and plot helpers
# (examples/common/args.hpp, svg_plot.hpp).

# heatpose_tool_needs(<target> <tool>): the optional packages HEATPOSE_TOOL_TABLE declares for
# <tool>, on one of its targets (imported targets: their headers are SYSTEM, our warnings stay ours).
function(heatpose_tool_needs target tool)
  set(needs ${HEATPOSE_TOOL_NEEDS_${tool}})
  if("json" IN_LIST needs)
    target_link_libraries(${target} PRIVATE nlohmann_json::nlohmann_json)
  endif()
  if("png?" IN_LIST needs AND PNG_FOUND)
    target_compile_definitions(${target} PRIVATE HEATPOSE_HAVE_PNG=1)
    target_link_libraries(${target} PRIVATE PNG::PNG)
  endif()
endfunction()

foreach(name IN LISTS HEATPOSE_TOOLS)
  heatpose_add_program(${name} "${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp")
  string(REPLACE "_" "-" command "${name}")
  set_target_properties(${name} PROPERTIES OUTPUT_NAME "${command}")
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/examples")
  heatpose_tool_needs(${name} ${name})
endforeach()

# heatpose-bop's parts (tools/bop/): the BOP dataset reader (tests/test_bop_dataset.cpp tests
# it), the --make-sample writer, and the evaluation, compiled into the command.
if("heatpose_bop" IN_LIST HEATPOSE_TOOLS)
  foreach(part IN ITEMS dataset sample)
    add_library(heatpose_bop_${part} STATIC "${CMAKE_CURRENT_SOURCE_DIR}/bop/${part}.cpp")
    target_include_directories(heatpose_bop_${part} PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
    target_link_libraries(heatpose_bop_${part} PUBLIC heatpose::heatpose PRIVATE heatpose_dev_flags)
    heatpose_tool_needs(heatpose_bop_${part} heatpose_bop)
  endforeach()
  target_link_libraries(heatpose_bop_sample PUBLIC heatpose_bop_dataset)
  target_sources(heatpose_bop PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/bop/evaluate.cpp")
  target_link_libraries(heatpose_bop PRIVATE heatpose_bop_dataset heatpose_bop_sample)
endif()
