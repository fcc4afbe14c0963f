# Fuzz-corpus replay: the libFuzzer targets in tests/fuzz/ built with the plain compiler
# and a small driver, run over the checked-in corpus as ordinary tests (under ASan/UBSan in
# the asan preset). Live fuzzing with clang's libFuzzer: scripts/fuzz.sh.
# Targets: the PLY and OBJ readers; view_from_dlpack + decode_heatmaps (decode); and
# estimate_pose, RGB and RGB-D, over fuzzed options, cameras, crops, keypoints and maps.
foreach(target ply obj decode estimate_pose)
  heatpose_add_program(fuzz_replay_${target}
    "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_${target}.cpp" "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_main.cpp")
  add_test(NAME fuzz_replay_${target}
    COMMAND fuzz_replay_${target} "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target}")
  set_tests_properties(fuzz_replay_${target} PROPERTIES TIMEOUT 300)
endforeach()
