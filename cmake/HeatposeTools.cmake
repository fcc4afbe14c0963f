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

include("${CMAKE_CURRENT_LIST_DIR}/HeatposePrograms.cmake")
heatpose_select_programs(tool "${CMAKE_CURRENT_LIST_DIR}/../tools" HEATPOSE_TOOL_TABLE HEATPOSE_TOOLS)
