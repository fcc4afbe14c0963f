// Hostile environment: a process whose C locale writes decimal commas ("0,5"). heatpose's
// number parsing and formatting (mesh I/O, BOP results CSV) must not follow it. Hidden
// ([.]): ctest runs it with LOCPATH pointing at a de_DE.UTF-8 locale built by localedef
// (tests/CMakeLists.txt), and there the locale must exist, so the test cannot pass vacuously.
#include <catch2/catch.hpp>

#include <heatpose/io/obj.hpp>
#include <heatpose/io/ply.hpp>
#include <heatpose/metrics/bop_results.hpp>

#include <clocale>
#include <cstdio>
#include <string>

using namespace heatpose;

TEST_CASE("hostile locale: a decimal-comma C locale changes nothing", "[.][locale]") {
  REQUIRE(std::setlocale(LC_ALL, "de_DE.UTF-8") != nullptr);
  char printed[32];
  std::snprintf(printed, sizeof printed, "%.1f", 0.5);
  REQUIRE(std::string(printed) == "0,5");  // the trap is armed

  const std::string csv = "scene_id,im_id,obj_id,score,R,t,time\n1,2,3,0.5,1 0 0 0 1 0 0 0 1,0.25 -1.5 500.125,0.75\n";
  const auto parsed = parse_bop_results_csv<double>(csv);
  REQUIRE(parsed);
  REQUIRE(parsed->size() == 1);
  CHECK((*parsed)[0].score == 0.5);
  CHECK((*parsed)[0].pose.t.x() == 0.25);
  CHECK((*parsed)[0].pose.t.z() == 500.125);
  const std::string written = format_bop_results_csv(*parsed);
  CHECK(written.find("0,5") == std::string::npos);
  CHECK(written.find("500.125") != std::string::npos);
  const auto again = parse_bop_results_csv<double>(written);
  REQUIRE(again);
  CHECK((*again)[0].pose.t == (*parsed)[0].pose.t);

  const std::string obj = "v 0.5 0 0\nv 1 0.25 0\nv 0 1 0.125\nf 1 2 3\n";
  const auto mesh = read_obj_from_buffer<double>(obj.data(), obj.size());
  REQUIRE(mesh);
  CHECK(mesh->vertices(0, 0) == 0.5);
  CHECK(mesh->vertices(2, 2) == 0.125);
  const auto ply = write_ply_to_buffer(*mesh, PlyFormat::Ascii);
  REQUIRE(ply);
  CHECK(ply->find("0,5") == std::string::npos);
  const auto back = read_ply_from_buffer<double>(ply->data(), ply->size());
  REQUIRE(back);
  CHECK(back->vertices == mesh->vertices);
  std::setlocale(LC_ALL, "C");
}
