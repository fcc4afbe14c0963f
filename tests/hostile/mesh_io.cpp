// Hostile input to the mesh readers: directories, missing and empty files, truncated and
// oversized headers, indices out of range, BOMs, overflowing numbers.
#include <catch2/catch.hpp>

#include <heatpose/io/mesh.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "hostile/hostile_support.hpp"

using namespace heatpose;
using heatpose_hostile::contains;

TEST_CASE("hostile mesh I/O: directories named like meshes are errors", "[io][errors]") {
  // Directories named like meshes: they open, report a size of ~LONG_MAX and fail to read.
  const auto base = std::filesystem::temp_directory_path() / "heatpose_test_directory";
  std::filesystem::create_directories(base / "mesh.ply");
  std::filesystem::create_directories(base / "mesh.obj");
  const std::string ply_dir = (base / "mesh.ply").string(), obj_dir = (base / "mesh.obj").string();
  const Expected<MeshD> from_dir[4] = {read_mesh<double>(ply_dir), read_mesh<double>(obj_dir),
                                       read_ply<double>(ply_dir), read_obj<double>(obj_dir)};
  for (const auto& result : from_dir) {
    REQUIRE_FALSE(result);
    CHECK(result.error().code == ErrorCode::IoError);
  }
}

TEST_CASE("hostile mesh I/O: OBJ with a BOM keeps its first line; float overflow is not finite", "[io][errors]") {
  const std::string bom_obj = "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const auto mesh = read_obj_from_buffer<double>(bom_obj.data(), bom_obj.size());
  REQUIRE(mesh);
  CHECK(mesh->vertices.cols() == 3);
  CHECK(mesh->faces.cols() == 1);
  const std::string big = "v 1e300 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  CHECK(read_obj_from_buffer<double>(big.data(), big.size()));  // finite in double
  const auto as_float = read_obj_from_buffer<float>(big.data(), big.size());
  REQUIRE_FALSE(as_float);  // inf in float, and require_finite is the default
  CHECK(contains(as_float.error().message, "non-finite"));
}

TEST_CASE("hostile mesh I/O: OBJ index INT64_MIN is an invalid index", "[io][errors]") {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9223372036854775808\n";
  const auto mesh = read_obj_from_buffer<double>(obj.data(), obj.size());
  REQUIRE_FALSE(mesh);  // an invalid index, not an overflow
  CHECK(mesh.error().code == ErrorCode::ParseError);
}

TEST_CASE("hostile mesh I/O: missing, empty, unknown and lying files are errors naming the file", "[io][errors]") {
  const auto dir = std::filesystem::temp_directory_path() / "heatpose_hostile_io";
  std::filesystem::create_directories(dir);
  const std::string missing = (dir / "missing.ply").string();
  const auto none = read_mesh<double>(missing);
  REQUIRE_FALSE(none);
  CHECK(none.error().code == ErrorCode::IoError);
  CHECK(contains(none.error().message, "missing.ply"));
  const std::string empty = (dir / "empty.obj").string();
  { std::ofstream(empty).flush(); }
  const auto from_empty = read_mesh<double>(empty);
  if (from_empty) CHECK(from_empty->vertices.cols() == 0);  // an empty OBJ is an empty mesh, or an error
  const auto unknown = read_mesh<double>((dir / "mesh.stl").string());
  REQUIRE_FALSE(unknown);
  CHECK(contains(unknown.error().message, "extension"));

  struct Case {
    const char* what;
    std::string text;
  };
  const Case ply_cases[] = {
      {"no end_header", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"},
      {"a count far beyond the body",
       "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000000000\n"
       "property float x\nproperty float y\nproperty float z\nend_header\n"},
      {"negative count",
       "ply\nformat ascii 1.0\nelement vertex -5\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n"},
      {"face index out of range",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
       "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"},
      {"NaN vertex",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "end_header\nnan 0 0\n1 0 0\n0 1 0\n"},
      {"truncated binary body", std::string("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                                            "property float y\nproperty float z\nend_header\n") +
                                    std::string(20, '\0')},
      {"unknown format", "ply\nformat binary_middle_endian 1.0\nend_header\n"},
      {"not a PLY", "solid cube\nfacet normal 0 0 1\n"},
  };
  for (const Case& c : ply_cases) {
    CAPTURE(c.what);
    const auto mesh = read_ply_from_buffer<double>(c.text.data(), c.text.size(), "hostile.ply");
    REQUIRE_FALSE(mesh);
    CHECK(mesh.error().code == ErrorCode::ParseError);
    CHECK(contains(mesh.error().message, "hostile.ply"));
  }
  const Case obj_cases[] = {
      {"index 0", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"},
      {"index beyond the vertices", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"},
      {"relative index before the first vertex", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n"},
      {"a face of two vertices", "v 0 0 0\nv 1 0 0\nf 1 2\n"},
      {"a vertex with two coordinates", "v 0 0\n"},
      {"garbage coordinates", "v 0 abc 0\n"},
      {"index overflowing int", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n"},
  };
  for (const Case& c : obj_cases) {
    CAPTURE(c.what);
    const auto mesh = read_obj_from_buffer<double>(c.text.data(), c.text.size(), "hostile.obj");
    REQUIRE_FALSE(mesh);
    CHECK(mesh.error().code == ErrorCode::ParseError);
    CHECK(contains(mesh.error().message, "hostile.obj"));
  }
  // A null buffer of size 0 is an empty input, not a crash.
  CHECK_FALSE(read_ply_from_buffer<double>(nullptr, 0, "null.ply"));
}
