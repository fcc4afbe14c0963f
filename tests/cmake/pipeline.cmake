# pipeline: the demo and the network-buffer example run as smoke tests (dev builds, where
# the examples exist); the demo creates its --out folder and names it absolute.
# network_output checks itself: every buffer layout must give the same pose, else it exits
# non-zero.
if("network_output" IN_LIST HEATPOSE_EXAMPLES)
  add_test(NAME test_pipeline_example:network_output COMMAND network_output)
  set_tests_properties(test_pipeline_example:network_output PROPERTIES PASS_REGULAR_EXPRESSION "all layouts agree")
endif()
if("demo" IN_LIST HEATPOSE_EXAMPLES)
  set(_demo_out "${CMAKE_CURRENT_BINARY_DIR}/demo_smoke")
  add_test(NAME test_pipeline_example:demo COMMAND demo --frames 4 --out "${_demo_out}")
  set_tests_properties(test_pipeline_example:demo PROPERTIES PASS_REGULAR_EXPRESSION
                       "wrote ${_demo_out}/: heatmaps.png, keypoints.png, pose.png, accuracy_curve.svg")
endif()
