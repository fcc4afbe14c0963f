# core: using the value of a failed Expected aborts with the stored error, in every build
# mode (dev, asan, and asan-release with assertions off).
heatpose_add_program(expected_abort "${CMAKE_CURRENT_SOURCE_DIR}/expected_abort.cpp")
foreach(_how deref arrow value)
  add_test(NAME core:expected_value_of_error:${_how}
           COMMAND "${CMAKE_COMMAND}" -DPROGRAM=$<TARGET_FILE:expected_abort> -DHOW=${_how}
                   -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake/scripts/expect_abort.cmake")
endforeach()
