# metrics: run examples/evaluate_bop end to end on the BOP-format sample it generates
# (dev builds only: the example needs nlohmann-json3-dev and HEATPOSE_BUILD_EXAMPLES).
if(HEATPOSE_BUILD_EXAMPLES)
  find_package(nlohmann_json QUIET)
  if(nlohmann_json_FOUND)
    set(_metrics_sample "${CMAKE_CURRENT_BINARY_DIR}/metrics_bop_sample")
    add_test(NAME test_metrics_example:make_sample
             COMMAND evaluate_bop --make-sample "${_metrics_sample}")
    set_tests_properties(test_metrics_example:make_sample PROPERTIES FIXTURES_SETUP metrics_bop_sample)
    add_test(NAME test_metrics_example:evaluate
             COMMAND evaluate_bop --dataset "${_metrics_sample}" --symmetric 2 --plot "${_metrics_sample}/curve.svg")
    set_tests_properties(test_metrics_example:evaluate PROPERTIES FIXTURES_REQUIRED metrics_bop_sample
                         PASS_REGULAR_EXPRESSION "AR_MSSD.*AR_MSPD.*recall curve written")
    add_test(NAME test_metrics_example:missing_dataset
             COMMAND evaluate_bop --dataset "${_metrics_sample}/does-not-exist")
    set_tests_properties(test_metrics_example:missing_dataset PROPERTIES WILL_FAIL TRUE)
  endif()
endif()
