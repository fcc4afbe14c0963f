# examples: every example's command line behaves the same (examples/common/args.hpp):
# --help prints the usage and exits 0, an unknown flag and a bad number exit 2 with a
# message naming the flag, outputs go to --out and are reported with absolute paths.
if(HEATPOSE_EXAMPLES)
  # The command-line checks below cover these; others have their own files (network.cmake:
  # libtorch_pose; the tool heatpose-bop, tools/: metrics.cmake).
  set(_examples_programs "")
  foreach(program IN ITEMS demo select_keypoints decode_heatmaps keypoint_study pnp_ransac network_output)
    if(program IN_LIST HEATPOSE_EXAMPLES)
      list(APPEND _examples_programs ${program})
    endif()
  endforeach()
  set(_examples_expect "${CMAKE_CURRENT_SOURCE_DIR}/cmake/scripts/expect_exit.cmake")
  set(_examples_out "${CMAKE_CURRENT_BINARY_DIR}/examples_out")
  # _example_cli(<program> <test name> <exit code> <regex> <"|"-separated arguments>)
  function(_example_cli program name exit_code expect args)
    if(program IN_LIST _examples_programs)
      add_test(NAME test_examples_cli:${program}:${name}
               COMMAND "${CMAKE_COMMAND}" -DPROGRAM=$<TARGET_FILE:${program}> "-DARGS=${args}" -DEXIT=${exit_code}
                       "-DEXPECT=${expect}" -P "${_examples_expect}")
    endif()
  endfunction()
  foreach(program IN LISTS _examples_programs)
    _example_cli(${program} help 0 "^usage: ${program}.*options:.*--help" "--help")
    _example_cli(${program} unknown_flag 2 "${program}: unknown option '--bogus'" "--bogus")
  endforeach()
  _example_cli(demo bad_number 2 "demo: --frames: 'abc' is not an integer" "--frames|abc")
  _example_cli(demo negative 2 "demo: --frames: '-3' is out of range" "--frames|-3")
  _example_cli(demo junk 2 "demo: --noise: '2x' is not a number" "--noise|2x")
  _example_cli(demo missing_value 2 "demo: --seed needs a value" "--seed")
  _example_cli(keypoint_study zero 2 "keypoint_study: --frames: '0' is out of range" "--frames|0")
  _example_cli(decode_heatmaps bad_number 2 "decode_heatmaps: --noise: 'abc' is not a number" "--noise|abc")
  _example_cli(decode_heatmaps out 0 "wrote ${_examples_out}/decode/decode_heatmaps.png"
               "--out|${_examples_out}/decode")
  _example_cli(select_keypoints bad_k 2 "select_keypoints: K: 'abc' is not an integer" "--demo|abc")
  _example_cli(select_keypoints surplus 2 "select_keypoints: unexpected argument '6'" "model.ply|5|6")
  _example_cli(select_keypoints demo 0 "written to ${_examples_out}/select/demo_object.ply.*wrote ${_examples_out}/select/keypoints_fps.txt"
               "--demo|12|--out|${_examples_out}/select")
  if("select_keypoints" IN_LIST _examples_programs)
    set_tests_properties(test_examples_cli:select_keypoints:demo PROPERTIES FIXTURES_SETUP examples_select)
    _example_cli(select_keypoints model 0 "K = 8.*wrote ${_examples_out}/select/from_model_fps.txt"
                 "${_examples_out}/select/demo_object.ply|8|--out|${_examples_out}/select|--prefix|from_model")
    set_tests_properties(test_examples_cli:select_keypoints:model PROPERTIES FIXTURES_REQUIRED examples_select)
  endif()
endif()
