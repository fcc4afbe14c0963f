# cmake -DPROGRAM=... -DARGS="a|b|c" -DEXIT=N -DEXPECT=regex [-DWORKDIR=dir] -P expect_exit.cmake
# Runs PROGRAM with ARGS ("|"-separated); passes when it exits EXIT and its stdout + stderr
# match EXPECT (CTest's PASS_REGULAR_EXPRESSION alone ignores the exit code).
string(REPLACE "|" ";" args "${ARGS}")
if(NOT WORKDIR)
  set(WORKDIR ".")
endif()
execute_process(COMMAND "${PROGRAM}" ${args} WORKING_DIRECTORY "${WORKDIR}"
                RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT result STREQUAL "${EXIT}")
  message(FATAL_ERROR "${PROGRAM} ${args}: exit ${result}, expected ${EXIT}\nstdout: ${out}\nstderr: ${err}")
endif()
if(NOT "${out}${err}" MATCHES "${EXPECT}")
  message(FATAL_ERROR "${PROGRAM} ${args}: the output does not match '${EXPECT}'\nstdout: ${out}\nstderr: ${err}")
endif()
