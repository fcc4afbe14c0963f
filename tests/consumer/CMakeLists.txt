# An outside project using heatpose, built by scripts/test.sh in three ways (the README's
# "Installing" forms):
#   -DHEATPOSE_CONSUMER_MODE=package       find_package(heatpose CONFIG REQUIRED)
#   -DHEATPOSE_CONSUMER_MODE=subdirectory  add_subdirectory(${HEATPOSE_SOURCE_DIR})
#   -DHEATPOSE_CONSUMER_MODE=fetchcontent  FetchContent from ${HEATPOSE_GIT_REPOSITORY} at
#                                          ${HEATPOSE_GIT_TAG}
cmake_minimum_required(VERSION 3.16)
project(heatpose_consumer LANGUAGES CXX)
set(HEATPOSE_CONSUMER_MODE "package" CACHE STRING "package or subdirectory")

if(HEATPOSE_CONSUMER_MODE STREQUAL "package")
  find_package(heatpose 0.1 CONFIG REQUIRED)
else()
  if(HEATPOSE_CONSUMER_MODE STREQUAL "fetchcontent")
    include(FetchContent)
    FetchContent_Declare(heatpose GIT_REPOSITORY "${HEATPOSE_GIT_REPOSITORY}" GIT_TAG "${HEATPOSE_GIT_TAG}")
    FetchContent_MakeAvailable(heatpose)
  else()
    add_subdirectory("${HEATPOSE_SOURCE_DIR}" heatpose-build)
  endif()
  foreach(target IN ITEMS heatpose_dev_flags test_core)
    if(TARGET ${target})
      message(FATAL_ERROR "add_subdirectory must not build heatpose's own targets (${target})")
    endif()
  endforeach()
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE heatpose::heatpose)
