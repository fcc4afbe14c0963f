# metrics: run examples/evaluate_bop end to end on the BOP-format sample it generates
# (when it is built: dev builds with nlohmann-json3-dev), and check its command line:
# --help, a bad number, an unknown flag.
if("evaluate_bop" IN_LIST HEATPOSE_EXAMPLES)
  set(_metrics_sample "${CMAKE_CURRENT_BINARY_DIR}/metrics_bop_sample")
  add_test(NAME test_metrics_example:make_sample
           COMMAND evaluate_bop --make-sample "${_metrics_sample}")
  set_tests_properties(test_metrics_example:make_sample PROPERTIES FIXTURES_SETUP metrics_bop_sample)
  # PASS_REGULAR_EXPRESSION passes when any one of its regexes matches, so the checks are
  # one regex in the order of the output (CMake's "." matches newlines too).
  add_test(NAME test_metrics_example:evaluate
           COMMAND evaluate_bop --dataset "${_metrics_sample}" --symmetric 2 --plot "${_metrics_sample}/curve.svg")
  set_tests_properties(test_metrics_example:evaluate PROPERTIES FIXTURES_REQUIRED metrics_bop_sample
                       PASS_REGULAR_EXPRESSION "AR_MSSD.*AR_MSPD.*\\| box with nose \\|.*\\| cylinder \\|.*recall curve written")
  add_test(NAME test_metrics_example:missing_dataset
           COMMAND evaluate_bop --dataset "${_metrics_sample}/does-not-exist")
  set_tests_properties(test_metrics_example:missing_dataset PROPERTIES WILL_FAIL TRUE)

  # Command-line checks: exit code and message (tests/cmake/scripts/expect_exit.cmake).
  function(_metrics_cli name exit_code expect args)
    add_test(NAME test_metrics_example:${name}
             COMMAND "${CMAKE_COMMAND}" -DPROGRAM=$<TARGET_FILE:evaluate_bop> "-DARGS=${args}" -DEXIT=${exit_code}
                     "-DEXPECT=${expect}" -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake/scripts/expect_exit.cmake")
  endfunction()
  _metrics_cli(help 0 "usage: evaluate_bop.*--make-sample DIR.*--dataset DIR.*--out DIR" "--help")
  _metrics_cli(bad_number 2 "--image-width: 'abc' is not an integer" "--image-width|abc")
  _metrics_cli(unknown_flag 2 "unknown option '--bogus'" "--bogus")
  _metrics_cli(no_dataset 2 "needs --dataset DIR or --make-sample DIR" "--no-vsd")
endif()
