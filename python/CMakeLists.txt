# The Python module `heatpose` (pybind11 from Debian: pybind11-dev, python3-dev, python3-numpy).
# Built into HEATPOSE_PYTHON_OUTPUT_DIR/heatpose (the package: __init__.py, the extension,
# type stubs), so that PYTHONPATH=<that dir> python3 -c "import heatpose" works; installed
# into HEATPOSE_PYTHON_INSTALL_DIR (relative to the prefix) by cmake --install.
find_package(pybind11 CONFIG REQUIRED)

set(HEATPOSE_PYTHON_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}" CACHE PATH
    "Where the built package directory heatpose/ goes")
set(HEATPOSE_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Install destination of the package, relative to the prefix (Debian's layout: /usr/lib/python3/dist-packages), or absolute")

# One source file per area, compiled as two unity sources (one per core of the two-core
# build): the areas share pybind11's and the pipeline's instantiations, so two sources cost
# less than eight (measured: 131 s of CPU against 180 s).
# NO_EXTRAS: no LTO (a serial link of ~1 min here for no measured gain in these thin wrappers).
pybind11_add_module(heatpose_python MODULE NO_EXTRAS
  src/module.cpp src/bind_camera.cpp src/bind_geometry.cpp src/bind_heatmap.cpp src/bind_pose.cpp src/bind_pose_types.cpp src/bind_metrics.cpp src/bind_synth.cpp)
set_target_properties(heatpose_python PROPERTIES
  OUTPUT_NAME _heatpose
  LIBRARY_OUTPUT_DIRECTORY "${HEATPOSE_PYTHON_OUTPUT_DIR}/heatpose"
  UNITY_BUILD ON
  UNITY_BUILD_MODE GROUP)
# Balanced by the separate objects' compile times (g++ -O3: pose 33 s, pose_types 24,
# heatmap 20, module 8 | geometry 37, metrics 28, synth 18, camera 12).
set_source_files_properties(src/bind_pose.cpp src/bind_pose_types.cpp src/bind_heatmap.cpp src/module.cpp
                            PROPERTIES UNITY_GROUP pose)
set_source_files_properties(src/bind_geometry.cpp src/bind_metrics.cpp src/bind_synth.cpp src/bind_camera.cpp
                            PROPERTIES UNITY_GROUP geometry)
target_link_libraries(heatpose_python PRIVATE heatpose::heatpose)
# Hot loops at 32-byte boundaries: the decoder's peak scan ran 1.6x slower in this large module than
# in a small one from the same code, its loop's branch straddling a 32-byte fetch block (AMD EPYC;
# benchmarks/README.md, "Python per-call overhead"); aligned, it runs as in C++.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-falign-loops=64 HEATPOSE_HAVE_ALIGN_LOOPS)
if(HEATPOSE_HAVE_ALIGN_LOOPS)
  target_compile_options(heatpose_python PRIVATE -falign-loops=64)
endif()
if(TARGET heatpose_dev_flags)
  target_link_libraries(heatpose_python PRIVATE heatpose_dev_flags)
endif()

set(_heatpose_python_files __init__.py __init__.pyi synth.pyi bop.py py.typed)
foreach(_file IN LISTS _heatpose_python_files)
  configure_file(heatpose/${_file} "${HEATPOSE_PYTHON_OUTPUT_DIR}/heatpose/${_file}" COPYONLY)
endforeach()

install(TARGETS heatpose_python LIBRARY DESTINATION "${HEATPOSE_PYTHON_INSTALL_DIR}/heatpose")
list(TRANSFORM _heatpose_python_files PREPEND heatpose/)
install(FILES ${_heatpose_python_files} DESTINATION "${HEATPOSE_PYTHON_INSTALL_DIR}/heatpose")
