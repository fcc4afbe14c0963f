// The examples' calibration-file reader (examples/common/calibration.hpp): files written by
// OpenCV's cv::FileStorage (YAML, XML) and in ROS camera_calibration_parsers' layout, checked
// against the values that were written (the literals below are the generator's inputs: both
// writers print 17 significant digits, so every double comes back exactly); hostile files;
// and, with OpenCV, fresh random files written at test time.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "common/calibration.hpp"

#if defined(HEATPOSE_HAVE_OPENCV) && HEATPOSE_HAVE_OPENCV
#include <opencv2/core.hpp>
#endif

namespace {

using heatpose::ErrorCode;
using heatpose_examples::Calibration;
using heatpose_examples::parse_calibration;
using heatpose_examples::read_calibration;

std::string data_path(const std::string& file) { return std::string(HEATPOSE_CALIBRATION_DATA) + "/" + file; }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

struct Truth {
  int width, height;
  std::string model;
  double fx, fy, cx, cy;
  std::vector<double> coefficients;
};

// The values the fixtures were generated from.
const Truth kFive{
    640,
    480,
    "opencv",
    612.3456789012345,
    611.9876543210987,
    319.7531975319753,
    241.1357913579135,
    {-0.2871234567890123, 0.0912345678901234, 0.0012345678901234, -0.0009876543210987, -0.0123456789012345}};
const Truth kEight{1920,
                   1080,
                   "opencv",
                   1402.718281828459,
                   1401.314159265359,
                   963.4142135623731,
                   541.7320508075689,
                   {0.4123456789012345, -0.0234567890123456, 0.0003456789012345, -0.0004567890123456,
                    -0.0056789012345678, 0.7890123456789012, 0.0678901234567890, -0.0089012345678901}};
const Truth kFourteen{
    1280,
    720,
    "opencv",
    905.1234567890123,
    904.9876543210987,
    655.5555555555555,
    365.4444444444444,
    {-0.1012345678901234, 0.0212345678901234, 0.0003123456789012, 0.0002987654321098, -0.0011234567890123,
     0.0101234567890123, -0.0021234567890123, 0.0003234567890123, 0.0001111111111111, -0.0000222222222222,
     0.0000333333333333, -0.0000444444444444, 0.0012345678901234, -0.0023456789012345}};
const Truth kFisheye{848,
                     800,
                     "fisheye",
                     285.7182818284590,
                     285.9141592653590,
                     424.1421356237310,
                     400.2718281828459,
                     {-0.0123456789012345, 0.0543210987654321, -0.0456789012345678, 0.0087654321098765}};

void check(const Calibration& c, const Truth& e) {
  CHECK(c.width == e.width);
  CHECK(c.height == e.height);
  CHECK(c.model == e.model);
  CHECK(c.pinhole.fx == e.fx);
  CHECK(c.pinhole.fy == e.fy);
  CHECK(c.pinhole.cx == e.cx);
  CHECK(c.pinhole.cy == e.cy);
  CHECK(c.coefficients == e.coefficients);
  CHECK(c.pinhole.validate());
  // The camera the file describes validates, and carries the same numbers.
  const bool ok = c.visit([&](const auto& camera) {
    const auto& k = camera.pinhole();
    return static_cast<bool>(camera.validate()) && k.fx == e.fx && k.fy == e.fy && k.cx == e.cx && k.cy == e.cy;
  });
  CHECK(ok);
  if (e.model == "opencv") {
    const auto camera = c.opencv_camera();
    REQUIRE(camera);
    CHECK(camera->validate());
    REQUIRE(camera->num_coefficients() == static_cast<int>(e.coefficients.size()));
    for (std::size_t i = 0; i < e.coefficients.size(); ++i) CHECK(camera->coefficients()[i] == e.coefficients[i]);
    CHECK_FALSE(c.fisheye_camera());
  } else {
    const auto camera = c.fisheye_camera();
    REQUIRE(camera);
    CHECK(camera->validate());
    for (std::size_t i = 0; i < 4; ++i) CHECK(camera->coefficients()[i] == e.coefficients[i]);
    CHECK_FALSE(c.opencv_camera());
  }
}

Calibration read_ok(const std::string& file) {
  INFO(file);
  const auto c = read_calibration(data_path(file));
  if (!c) FAIL(c.error().message);
  return *c;
}

/// A ParseError whose message names the file and contains `what` (the key, the value).
void check_parse_error(const std::string& text, const std::string& what) {
  INFO("input:\n" << text);
  const auto c = parse_calibration(text, "bad.yml");
  REQUIRE_FALSE(c);
  INFO(c.error().message);
  CHECK(c.error().code == ErrorCode::ParseError);
  CHECK(c.error().message.rfind("bad.yml: ", 0) == 0);
  CHECK(c.error().message.find(what) != std::string::npos);
}

const char* kRos =
    "image_width: 640\n"
    "image_height: 480\n"
    "camera_name: cam\n"
    "camera_matrix:\n"
    "  rows: 3\n"
    "  cols: 3\n"
    "  data: [500, 0, 320, 0, 501, 240, 0, 0, 1]\n"
    "distortion_model: plumb_bob\n"
    "distortion_coefficients:\n"
    "  rows: 1\n"
    "  cols: 5\n"
    "  data: [-0.1, 0.01, 0.001, -0.002, 0.0001]\n";

}  // namespace

TEST_CASE("calibration: OpenCV FileStorage YAML and XML, 5, 8 and 14 coefficients and fisheye", "[calibration]") {
  for (const char* ext : {"yml", "xml"}) {
    SECTION(std::string("format ") + ext) {
      const std::string format = std::string("opencv-") + (std::string(ext) == "yml" ? "yaml" : "xml");
      for (const auto& [file, expected] : {std::pair<std::string, const Truth*>{"opencv_5", &kFive},
                                           {"opencv_8", &kEight},  // 1x8, fisheye_model: 0
                                           {"opencv_14", &kFourteen},
                                           {"opencv_fisheye", &kFisheye}}) {  // fisheye_model: 1
        const Calibration c = read_ok(file + "." + ext);
        INFO(file << "." << ext);
        CHECK(c.format == format);
        CHECK(c.camera_name.empty());
        CHECK(c.rectification.empty());
        CHECK(c.projection.empty());
        check(c, *expected);
      }
    }
  }
}

TEST_CASE("calibration: OpenCV's other key names (cameraMatrix/distCoeffs, K/D as a plain sequence)", "[calibration]") {
  Truth five = kFive;
  five.width = five.height = 0;  // these files do not say
  for (const char* file : {"opencv_cameraMatrix_distCoeffs.xml", "opencv_K_D_vector.yml", "opencv_K_D_vector.xml"}) {
    INFO(file);
    check(read_ok(file), five);
  }
}

TEST_CASE("calibration: ROS camera_info YAML: plumb_bob, rational_polynomial, equidistant", "[calibration]") {
  const Calibration plumb = read_ok("ros_plumb_bob.yaml");
  check(plumb, kFive);
  CHECK(plumb.format == "ros-yaml");
  CHECK(plumb.camera_name == "narrow_stereo");
  CHECK(plumb.rectification == std::vector<double>{1, 0, 0, 0, 1, 0, 0, 0, 1});
  CHECK(plumb.projection ==
        std::vector<double>{598.123456789, 0, 318.987654321, 0, 0, 600.246813579, 240.135791357, 0, 0, 0, 1, 0});

  const Calibration rational = read_ok("ros_rational_polynomial.yaml");
  check(rational, kEight);
  CHECK(rational.camera_name == "wide_camera");
  CHECK(rational.rectification == std::vector<double>{0.9999876543210987, 0.0012345678901234, -0.0045678901234567,
                                                      -0.0012456789012345, 0.9999765432109876, -0.0067890123456789,
                                                      0.0045599999999999, 0.0067949999999999, 0.9999666666666666});
  CHECK(rational.projection == std::vector<double>{1380.5, 0, 960.25, -75.125, 0, 1380.5, 540.75, 0, 0, 0, 1, 0});

  const Calibration equidistant = read_ok("ros_equidistant.yaml");
  check(equidistant, kFisheye);
  CHECK(equidistant.camera_name == "fisheye_left");
}

TEST_CASE("calibration: models from the file's distortion", "[calibration]") {
  SECTION("no distortion_model: plumb_bob, as ROS assumes") {
    const auto c = parse_calibration(replace(kRos, "distortion_model: plumb_bob\n", ""), "x.yaml");
    REQUIRE(c);
    CHECK(c->model == "opencv");
    CHECK(c->coefficients == std::vector<double>{-0.1, 0.01, 0.001, -0.002, 0.0001});
    CHECK(c->camera_name == "cam");
  }
  SECTION("ROS's empty D (1x0): pinhole") {
    const auto c = parse_calibration(
        replace(replace(kRos, "cols: 5", "cols: 0"), "[-0.1, 0.01, 0.001, -0.002, 0.0001]", "[]"), "x.yaml");
    REQUIRE(c);
    CHECK(c->model == "pinhole");
    CHECK(c->coefficients.empty());
    CHECK(c->distortion_free());
    const bool pinhole = c->visit([](const auto& camera) { return !std::decay_t<decltype(camera)>::is_distorted; });
    CHECK(pinhole);
    const auto opencv = c->opencv_camera();  // four zeros
    REQUIRE(opencv);
    CHECK(opencv->num_coefficients() == 4);
  }
  SECTION("no distortion key at all: pinhole") {
    const std::string text = kRos;
    const auto c = parse_calibration(text.substr(0, text.find("distortion_model")), "x.yaml");
    REQUIRE(c);
    CHECK(c->model == "pinhole");
    CHECK(c->pinhole.fx == 500);
    CHECK(c->pinhole.fy == 501);
    CHECK(c->pinhole.cx == 320);
    CHECK(c->pinhole.cy == 240);
  }
  SECTION("all-zero distortion: the file's model, with zeros") {
    const auto c = parse_calibration(replace(kRos, "[-0.1, 0.01, 0.001, -0.002, 0.0001]", "[0, 0, 0, 0, 0]"), "x.yaml");
    REQUIRE(c);
    CHECK(c->model == "opencv");
    CHECK(c->distortion_free());
    CHECK(c->coefficients.size() == 5);
  }
  SECTION("fisheye alias, and equidistant with zeros stays fisheye") {
    std::string text = replace(replace(kRos, "plumb_bob", "fisheye"), "cols: 5", "cols: 4");
    text = replace(text, "[-0.1, 0.01, 0.001, -0.002, 0.0001]", "[0, 0, 0, 0]");
    const auto c = parse_calibration(text, "x.yaml");
    REQUIRE(c);
    CHECK(c->model == "fisheye");
    CHECK(c->fisheye_camera());
  }
  SECTION("OpenCV's 4 coefficients without fisheye_model: k1 k2 p1 p2") {
    const auto c = parse_calibration(
        replace(replace(replace(kRos, "distortion_model: plumb_bob\n", ""), "cols: 5", "cols: 4"), ", 0.0001]", "]"),
        "x.yaml");
    REQUIRE(c);
    CHECK(c->model == "opencv");
    CHECK(c->coefficients == std::vector<double>{-0.1, 0.01, 0.001, -0.002});
  }
  SECTION("a UTF-8 byte-order mark, CRLF line ends") {
    std::string text = "\xEF\xBB\xBF";
    for (char ch : std::string(kRos)) text += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
    const auto c = parse_calibration(text, "x.yaml");
    REQUIRE(c);
    CHECK(c->model == "opencv");
    CHECK(c->width == 640);
  }
}

TEST_CASE("calibration: unreadable files are IoError", "[calibration][hostile]") {
  const auto missing = read_calibration(data_path("does_not_exist.yml"));
  REQUIRE_FALSE(missing);
  CHECK(missing.error().code == ErrorCode::IoError);
  CHECK(missing.error().message.find("does_not_exist.yml") != std::string::npos);
  const auto directory = read_calibration(HEATPOSE_CALIBRATION_DATA);
  REQUIRE_FALSE(directory);
  CHECK(directory.error().code == ErrorCode::IoError);
}

TEST_CASE("calibration: malformed content is a ParseError naming the file and the key", "[calibration][hostile]") {
  const std::string opencv_yaml = slurp(data_path("opencv_5.yml"));
  const std::string opencv_xml = slurp(data_path("opencv_5.xml"));
  REQUIRE(!opencv_yaml.empty());
  REQUIRE(!opencv_xml.empty());

  SECTION("empty file, on disk") {
    const std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("heatpose_empty_" + std::to_string(std::random_device{}()) + ".yml");
    { std::ofstream(path.string()) << ""; }
    const auto c = read_calibration(path.string());
    std::filesystem::remove(path);
    REQUIRE_FALSE(c);
    CHECK(c.error().code == ErrorCode::ParseError);
    CHECK(c.error().message.find("empty file") != std::string::npos);
  }
  SECTION("empty and blank text") {
    check_parse_error("", "empty file");
    check_parse_error(" \n\t\n", "empty file");
  }
  SECTION("truncated YAML and XML") {
    check_parse_error(opencv_yaml.substr(0, opencv_yaml.find("3.1975319753197527e+02")), "malformed YAML");
    check_parse_error(opencv_yaml.substr(0, opencv_yaml.find("   cols: 3")), "camera_matrix.cols");
    check_parse_error(opencv_xml.substr(0, opencv_xml.size() / 2), "malformed XML");
  }
  SECTION("not a map, not OpenCV's XML") {
    check_parse_error("- 1\n- 2\n", "not a map");
    check_parse_error("just some words\n", "not a map");
    check_parse_error("<?xml version=\"1.0\"?>\n<html><body/></html>\n", "<opencv_storage>");
  }
  SECTION("missing camera matrix") {
    check_parse_error("image_width: 640\nimage_height: 480\n", "camera_matrix: missing");
    check_parse_error("<?xml version=\"1.0\"?>\n<opencv_storage><image_width>640</image_width></opencv_storage>\n",
                      "camera_matrix: missing");
  }
  SECTION("wrong matrix shapes") {
    check_parse_error(replace(replace(kRos, "rows: 3", "rows: 2"), "0, 0, 1]", "]"), "camera_matrix: expected a 3x3");
    check_parse_error(replace(kRos, "rows: 3", "rows: 2"), "camera_matrix: 2x3 needs 6 values, data has 9");
    check_parse_error(replace(kRos, "0, 0, 1]", "0, 0]"), "camera_matrix: 3x3 needs 9 values, data has 8");
    check_parse_error(replace(kRos, "rows: 1\n  cols: 5", "rows: 5\n  cols: 2"), "distortion_coefficients: 5x2");
    check_parse_error(replace(replace(kRos, "rows: 1\n  cols: 5", "rows: 2\n  cols: 3"), "0.0001]", "0.0001, 0]"),
                      "distortion_coefficients: expected a 1xN or Nx1 matrix, got 2x3");
    check_parse_error(replace(opencv_xml, "<rows>3</rows>", "<rows>4</rows>"), "camera_matrix: 4x3 needs 12 values");
    check_parse_error(replace(opencv_yaml, "   rows: 3\n", ""), "camera_matrix.rows: missing");
    check_parse_error(replace(opencv_xml, "<cols>3</cols>", ""), "camera_matrix.cols: missing");
    check_parse_error(replace(kRos, "rows: 3", "rows: three"), "camera_matrix.rows: 'three' is not an integer");
    check_parse_error(replace(kRos, "rows: 3", "rows: -3"), "out of range");
    check_parse_error(replace(kRos, "rows: 3", "rows: 99999999999"), "camera_matrix.rows");
    check_parse_error(replace(opencv_yaml, "dt: d", "dt: 3d"), "camera_matrix.dt");
    check_parse_error(std::string(kRos) + "projection_matrix:\n  rows: 3\n  cols: 3\n  data: [1,0,0,0,1,0,0,0,1]\n",
                      "projection_matrix: expected a 3x4");
    check_parse_error("camera_matrix: 5\n", "camera_matrix: expected a matrix");
    check_parse_error("K: [1, 0, 0, 0, 1, 0, 0, 1]\n", "K: expected 9 values");
  }
  SECTION("text, non-finite numbers in data") {
    check_parse_error(replace(kRos, "501", "abc"), "camera_matrix.data[4]: 'abc' is not a number");
    check_parse_error(replace(kRos, "501", "501px"), "camera_matrix.data[4]: '501px' is not a number");
    check_parse_error(replace(kRos, "0.001,", "[0.001],"), "distortion_coefficients.data[2]: expected a number");
    check_parse_error(replace(kRos, "0.001,", ".nan,"), "distortion_coefficients.data[2]");
    check_parse_error(replace(kRos, "0.001,", "inf,"), "is not a finite number");
    check_parse_error(replace(opencv_xml, "6.1198765432109872e+02", "6,1198765432109872e+02"),
                      "camera_matrix.data[4]: '6,1198765432109872e+02' is not a number");
    check_parse_error(replace(opencv_yaml, "1.2345678901233999e-03", "1.2345678901233999e-03x"),
                      "distortion_coefficients.data[2]");
    check_parse_error(replace(kRos, "image_width: 640", "image_width: wide"), "image_width: 'wide' is not an integer");
    check_parse_error(replace(kRos, "image_width: 640", "image_width: -640"), "image_width: must not be negative");
  }
  SECTION("not a pinhole camera matrix") {
    check_parse_error(replace(kRos, "[500, 0, 320", "[500, 0.5, 320"), "camera_matrix: skew");
    check_parse_error(replace(kRos, "0, 0, 1]", "0, 0, 2]"), "K(2,2) = 2");
    check_parse_error(replace(kRos, "0, 0, 1]", "0, 1, 1]"), "K(2,1) must be 0");
    check_parse_error(replace(kRos, "[500,", "[-500,"), "focal lengths must be positive");
  }
  SECTION("distortion counts and models") {
    check_parse_error(replace(replace(kRos, "cols: 5", "cols: 6"), "0.0001]", "0.0001, 0]"),
                      "distortion_coefficients: 6 coefficients; OpenCV's models take 4, 5, 8, 12 or 14");
    check_parse_error(replace(replace(kRos, "cols: 5", "cols: 3"), ", -0.002, 0.0001]", "]"), "3 coefficients");
    check_parse_error(replace(kRos, "plumb_bob", "kannala_brandt"), "distortion_model: unknown model 'kannala_brandt'");
    check_parse_error(replace(kRos, "plumb_bob", "equidistant"), "takes 4 coefficients k1 k2 k3 k4, got 5");
    check_parse_error(replace(opencv_yaml, "flags: 6144", "flags: 6144\nfisheye_model: 1"),
                      "distortion_coefficients: the fisheye (equidistant) model takes 4 coefficients");
    check_parse_error(replace(opencv_yaml, "flags: 6144", "fisheye_model: yes"), "fisheye_model: 'yes'");
    // A lens the camera model rejects (folds over at the centre).
    check_parse_error(replace(kRos, "[-0.1, 0.01,", "[-1e9, 0.01,"), "distortion_coefficients: OpenCvCamera");
  }
}

TEST_CASE("calibration: deeply nested and huge inputs fail cleanly", "[calibration][hostile]") {
  const auto nested =
      parse_calibration("camera_matrix: " + std::string(5000, '[') + std::string(5000, ']'), "deep.yml");
  REQUIRE_FALSE(nested);
  CHECK(nested.error().code == ErrorCode::ParseError);
  std::string xml = "<?xml version=\"1.0\"?>\n<opencv_storage>";
  for (int i = 0; i < 5000; ++i) xml += "<a>";
  const auto deep_xml = parse_calibration(xml, "deep.xml");
  REQUIRE_FALSE(deep_xml);
  CHECK(deep_xml.error().code == ErrorCode::ParseError);
}

#if defined(HEATPOSE_HAVE_OPENCV) && HEATPOSE_HAVE_OPENCV
TEST_CASE("calibration: fresh files written by cv::FileStorage come back to full precision", "[calibration][opencv]") {
  namespace fs = std::filesystem;
  std::mt19937_64 rng(20240201);
  std::uniform_real_distribution<double> focal(200.0, 3000.0), centre(100.0, 1000.0), small(-0.05, 0.05),
      tiny(-1e-3, 1e-3);
  const fs::path dir = fs::temp_directory_path() / ("heatpose_calibration_" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  const int counts[] = {4, 5, 8, 12, 14};
  int written = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const bool fisheye = trial % 5 == 4;
    const int n = fisheye ? 4 : counts[trial % 5];
    const double fx = focal(rng), fy = focal(rng), cx = centre(rng), cy = centre(rng);
    const cv::Mat K = (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1);
    cv::Mat D(trial % 2 ? 1 : n, trial % 2 ? n : 1, CV_64F);  // 1xN and Nx1, as OpenCV returns either
    for (int i = 0; i < n; ++i) D.at<double>(i) = i >= 12 ? tiny(rng) : small(rng);
    const int width = 64 + trial * 17, height = 48 + trial * 13;
    for (const char* ext : {".yml", ".yaml", ".xml"}) {
      const std::string path = (dir / ("cam" + std::to_string(trial) + ext)).string();
      {
        cv::FileStorage out(path, cv::FileStorage::WRITE);
        REQUIRE(out.isOpened());
        out << "image_width" << width << "image_height" << height;
        if (fisheye) out << "fisheye_model" << 1;
        out << "camera_matrix" << K << "distortion_coefficients" << D;
      }
      INFO(path << "\n" << slurp(path));
      const auto c = read_calibration(path);
      if (!c) FAIL(c.error().message);
      ++written;
      CHECK(c->format == (std::string(ext) == ".xml" ? "opencv-xml" : "opencv-yaml"));
      CHECK(c->model == (fisheye ? "fisheye" : "opencv"));
      CHECK(c->width == width);
      CHECK(c->height == height);
      CHECK(c->pinhole.fx == fx);
      CHECK(c->pinhole.fy == fy);
      CHECK(c->pinhole.cx == cx);
      CHECK(c->pinhole.cy == cy);
      REQUIRE(c->coefficients.size() == static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) CHECK(c->coefficients[static_cast<std::size_t>(i)] == D.at<double>(i));
      const bool valid = c->visit([](const auto& camera) { return static_cast<bool>(camera.validate()); });
      CHECK(valid);
      // And OpenCV reads back what we read.
      cv::FileStorage in(path, cv::FileStorage::READ);
      cv::Mat K2;
      in["camera_matrix"] >> K2;
      CHECK(K2.at<double>(0, 0) == c->pinhole.fx);
      CHECK(K2.at<double>(1, 2) == c->pinhole.cy);
    }
  }
  CHECK(written == 120);

  SECTION("a single-precision matrix (dt: f) gives the floats back") {
    const cv::Mat Kf = (cv::Mat_<float>(3, 3) << 523.4567f, 0, 311.12345f, 0, 524.98765f, 233.3333f, 0, 0, 1);
    const cv::Mat Df = (cv::Mat_<float>(1, 5) << -0.123456f, 0.0234567f, 0.00045678f, -0.00056789f, 0.0067891f);
    for (const char* ext : {".yml", ".xml"}) {
      const std::string path = (dir / (std::string("float") + ext)).string();
      {
        cv::FileStorage out(path, cv::FileStorage::WRITE);
        out << "camera_matrix" << Kf << "distortion_coefficients" << Df;
      }
      const auto c = read_calibration(path);
      if (!c) FAIL(c.error().message);
      CHECK(static_cast<float>(c->pinhole.fx) == Kf.at<float>(0, 0));
      CHECK(static_cast<float>(c->pinhole.fy) == Kf.at<float>(1, 1));
      CHECK(static_cast<float>(c->pinhole.cx) == Kf.at<float>(0, 2));
      CHECK(static_cast<float>(c->pinhole.cy) == Kf.at<float>(1, 2));
      for (int i = 0; i < 5; ++i)
        CHECK(static_cast<float>(c->coefficients[static_cast<std::size_t>(i)]) == Df.at<float>(i));
    }
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
}
#else
TEST_CASE("calibration: OpenCV round trip skipped (OpenCV core not found at configure time)", "[calibration][opencv]") {
  WARN("OpenCV (libopencv-core-dev) not found: the cv::FileStorage round trip did not run");
}
#endif
