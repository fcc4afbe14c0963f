# Runs PROGRAM HOW; passes when it fails (a non-zero exit or a signal) and stderr names the
# stored error.
execute_process(COMMAND "${PROGRAM}" "${HOW}" RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(result EQUAL 0)
  message(FATAL_ERROR "expected_abort ${HOW}: exited 0 (stdout: ${out})")
endif()
if(NOT err MATCHES "the value of a failed result was used; its error: I/O error: /nonexistent/heatpose/model.ply: cannot open file")
  message(FATAL_ERROR "expected_abort ${HOW}: stderr lacks the stored error: ${err}")
endif()
if(out MATCHES "vertices|faces")
  message(FATAL_ERROR "expected_abort ${HOW}: computed with the missing value: ${out}")
endif()
