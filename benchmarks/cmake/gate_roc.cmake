# gate_roc: the pose-validity gate's acceptance/rejection table (plain program, not Google
# Benchmark: it measures rates, not time). See benchmarks/README.md.
heatpose_add_program(gate_roc "${CMAKE_CURRENT_SOURCE_DIR}/gate_roc.cpp")
