// Uses the value of a failed result, as a program that skips the check would. The test
// (tests/cmake/core.cmake) requires the process to abort with the stored error on stderr, in
// every build mode (the asan-release preset builds it with assertions off).
#include <cstdio>
#include <cstring>

#include "heatpose/io/mesh.hpp"

int main(int argc, char** argv) {
  const char* how = argc > 1 ? argv[1] : "deref";
  const auto mesh = heatpose::read_mesh<double>("/nonexistent/heatpose/model.ply");
  if (std::strcmp(how, "arrow") == 0) std::printf("%ld vertices\n", static_cast<long>(mesh->num_vertices()));
  if (std::strcmp(how, "value") == 0) std::printf("%ld faces\n", static_cast<long>(mesh.value().num_faces()));
  std::printf("%ld\n", static_cast<long>((*mesh).vertices.cols()));
  return 0;  // not reached
}
