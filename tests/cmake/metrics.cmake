# metrics: the command-line tool heatpose-bop (tools/heatpose_bop.cpp; built when
# nlohmann-json3-dev is found and HEATPOSE_BUILD_TOOLS is on): its BOP dataset reader
# (tools/bop/dataset.hpp) by tests/test_bop_dataset.cpp, on the sample the tool writes and on
# malformed files; the tool end to end on that sample; its command line (--help, a bad number,
# an unknown flag).
if("heatpose_bop" IN_LIST HEATPOSE_TOOLS)
  heatpose_add_program(test_bop_dataset "${CMAKE_CURRENT_SOURCE_DIR}/test_bop_dataset.cpp")
  target_include_directories(test_bop_dataset PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  # Without libpng (libpng-dev) the depth-image cases check the reader's Unsupported errors instead.
  target_link_libraries(test_bop_dataset PRIVATE heatpose_bop_dataset heatpose_bop_sample Catch2::Catch2WithMain)
  catch_discover_tests(test_bop_dataset TEST_PREFIX "test_bop_dataset:" PROPERTIES TIMEOUT 600)

  set(_bop_sample "${CMAKE_CURRENT_BINARY_DIR}/bop_tool_sample")
  add_test(NAME test_bop_tool:make_sample COMMAND heatpose_bop --make-sample "${_bop_sample}")
  set_tests_properties(test_bop_tool:make_sample PROPERTIES FIXTURES_SETUP bop_tool_sample)
  # PASS_REGULAR_EXPRESSION passes when any one of its regexes matches, so the checks are
  # one regex in the order of the output (CMake's "." matches newlines too).
  add_test(NAME test_bop_tool:evaluate
           COMMAND heatpose_bop --dataset "${_bop_sample}" --symmetric 2 --plot "${_bop_sample}/curve.svg")
  set_tests_properties(test_bop_tool:evaluate PROPERTIES FIXTURES_REQUIRED bop_tool_sample
                       PASS_REGULAR_EXPRESSION "AR_MSSD.*AR_MSPD.*\\| box with nose \\|.*\\| cylinder \\|.*recall curve written")
  add_test(NAME test_bop_tool:missing_dataset
           COMMAND heatpose_bop --dataset "${_bop_sample}/does-not-exist")
  set_tests_properties(test_bop_tool:missing_dataset PROPERTIES WILL_FAIL TRUE)

  # Command-line checks: exit code and message (tests/cmake/scripts/expect_exit.cmake).
  function(_bop_tool_cli name exit_code expect args)
    add_test(NAME test_bop_tool:${name}
             COMMAND "${CMAKE_COMMAND}" -DPROGRAM=$<TARGET_FILE:heatpose_bop> "-DARGS=${args}" -DEXIT=${exit_code}
                     "-DEXPECT=${expect}" -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake/scripts/expect_exit.cmake")
  endfunction()
  _bop_tool_cli(help 0 "usage: heatpose-bop.*--make-sample DIR.*--dataset DIR.*--out DIR" "--help")
  _bop_tool_cli(bad_number 2 "heatpose-bop: --image-width: 'abc' is not an integer" "--image-width|abc")
  _bop_tool_cli(unknown_flag 2 "heatpose-bop: unknown option '--bogus'" "--bogus")
  _bop_tool_cli(no_dataset 2 "needs --dataset DIR or --make-sample DIR" "--no-vsd")
else()
  message(STATUS "heatpose: skipping heatpose-bop's tests (needs the tool: nlohmann-json3-dev, HEATPOSE_BUILD_TOOLS)")
endif()
