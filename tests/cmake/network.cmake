# network: the shipped TorchScript model runs through examples/libtorch_pose (when LibTorch,
# Debian's libtorch-dev, is installed: scripts/test.sh does not install it, scripts/network.sh
# does): the model and its manifest load, and of the first two held-out frames of each
# object at least three of the four poses are within 10% of the diameter (all four here;
# one is allowed to flip with another CPU's float rounding in the network).
if("libtorch_pose" IN_LIST HEATPOSE_EXAMPLES)
  add_test(NAME test_network_example:libtorch_pose
           COMMAND libtorch_pose --model "${PROJECT_SOURCE_DIR}/models/heatnet-small" --frames 2 --threads 1
                   --out "${CMAKE_CURRENT_BINARY_DIR}/network_smoke" --require-accuracy 0.75)
  set_tests_properties(test_network_example:libtorch_pose PROPERTIES
                       PASS_REGULAR_EXPRESSION "network: heatnet-small ADD accuracy [0-9.]+% on 4 held-out frames")
  # A manifest in the layout written before the codec owned its decoder (a top-level
  # "decoding"): it still reads, with the same decoder.
  add_test(NAME test_network_example:libtorch_pose_old_manifest
           COMMAND libtorch_pose --model "${PROJECT_SOURCE_DIR}/tests/data/manifest-old-layout" --frames 2 --threads 1
                   --out "${CMAKE_CURRENT_BINARY_DIR}/network_smoke_old" --require-accuracy 0.75)
  set_tests_properties(test_network_example:libtorch_pose_old_manifest PROPERTIES
                       PASS_REGULAR_EXPRESSION "sigma 1.5, argmax decoding")
endif()
