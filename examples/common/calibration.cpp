// Example-only helper: the calibration-file reader declared in calibration.hpp (formats,
// models, errors: there). yaml-cpp and tinyxml2 parse; this file only looks the keys up,
// checks shapes and numbers, and builds the camera. Not part of the library.
#include "common/calibration.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <exception>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <tuple>
#include <utility>
#include <vector>

#include <tinyxml2.h>
#include <yaml-cpp/yaml.h>

namespace heatpose_examples {
namespace {

using heatpose::Error;
using heatpose::ErrorCode;
using heatpose::Expected;

constexpr std::size_t kMaxFileBytes = std::size_t(64) << 20;  // calibration files are kilobytes

Error parse_error(const std::string& name, const std::string& key, const std::string& what) {
  return Error{ErrorCode::ParseError, name + ": " + (key.empty() ? std::string() : key + ": ") + what};
}

std::string_view trim(std::string_view s) {
  const char* space = " \t\r\n\f\v";
  const std::size_t first = s.find_first_not_of(space);
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(space) - first + 1);
}

std::string quote(std::string_view s) {
  std::string out = "'";
  out.append(s.substr(0, 40));
  if (s.size() > 40) out += "...";
  return out + "'";
}

/// A finite double from the whole of `text` (locale-independent: std::from_chars), an
/// optional leading '+' allowed (OpenCV and ROS never write one, people do).
std::optional<std::string> to_double(std::string_view text, double& out) {
  std::string_view t = trim(text);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), out, std::chars_format::general);
  if (t.empty() || ec != std::errc() || end != t.data() + t.size()) return quote(trim(text)) + " is not a number";
  if (!std::isfinite(out)) return quote(trim(text)) + " is not a finite number";
  return std::nullopt;
}

std::optional<std::string> to_int(std::string_view text, int& out) {
  const std::string_view t = trim(text);
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
  if (t.empty() || ec != std::errc() || end != t.data() + t.size()) return quote(t) + " is not an integer";
  return std::nullopt;
}

/// A matrix as a file states it: rows x cols values, row-major, or a plain sequence.
struct RawMatrix {
  std::string key;  // the key it was found under; empty: absent
  bool sequence = false;
  int rows = 0, cols = 0;
  std::vector<double> data;
};

/// rows, cols, dt (optional) and the data's tokens -> a checked RawMatrix.
Expected<RawMatrix> make_matrix(const std::string& name, const std::string& key, std::string_view rows_text,
                                std::string_view cols_text, const std::optional<std::string>& dt,
                                const std::vector<std::string>& tokens) {
  RawMatrix m;
  m.key = key;
  if (auto e = to_int(rows_text, m.rows)) return parse_error(name, key + ".rows", *e);
  if (auto e = to_int(cols_text, m.cols)) return parse_error(name, key + ".cols", *e);
  if (m.rows < 0 || m.cols < 0 || m.rows > 100000 || m.cols > 100000)
    return parse_error(name, key,
                       "rows x cols " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + " is out of range");
  if (dt) {  // OpenCV's element type: [channels]type, e.g. "d", "f", "3d"
    const std::string_view t = trim(*dt);
    std::size_t digits = 0;
    while (digits < t.size() && t[digits] >= '0' && t[digits] <= '9') ++digits;
    if (digits == t.size() || (digits > 0 && t.substr(0, digits) != "1"))
      return parse_error(name, key + ".dt", quote(t) + ": only single-channel matrices describe a camera");
  }
  const long long expected = static_cast<long long>(m.rows) * m.cols;
  if (static_cast<long long>(tokens.size()) != expected)
    return parse_error(name, key,
                       std::to_string(m.rows) + "x" + std::to_string(m.cols) + " needs " + std::to_string(expected) +
                           " values, data has " + std::to_string(tokens.size()));
  m.data.resize(tokens.size());
  for (std::size_t i = 0; i < tokens.size(); ++i)
    if (auto e = to_double(tokens[i], m.data[i]))
      return parse_error(name, key + ".data[" + std::to_string(i) + "]", *e);
  return m;
}

Expected<RawMatrix> make_sequence(const std::string& name, const std::string& key,
                                  const std::vector<std::string>& tokens) {
  RawMatrix m;
  m.key = key;
  m.sequence = true;
  m.rows = 1;
  m.cols = static_cast<int>(tokens.size());
  m.data.resize(tokens.size());
  for (std::size_t i = 0; i < tokens.size(); ++i)
    if (auto e = to_double(tokens[i], m.data[i])) return parse_error(name, key + "[" + std::to_string(i) + "]", *e);
  return m;
}

// ---- YAML (OpenCV FileStorage, ROS camera_info) through yaml-cpp ----

class YamlSource {
 public:
  YamlSource(YAML::Node root, std::string name) : root_(std::move(root)), name_(std::move(name)) {}

  YAML::Node find(const char* key) const {
    const YAML::Node& root = root_;
    return root[key];
  }

  /// The scalar under `key`: nullopt when absent, an error when it is not a scalar.
  Expected<std::optional<std::string>> scalar(const char* key) const {
    const YAML::Node node = find(key);
    if (!node.IsDefined() || node.IsNull()) return std::optional<std::string>();
    if (!node.IsScalar()) return parse_error(name_, key, "expected a single value");
    return std::optional<std::string>(node.Scalar());
  }

  Expected<RawMatrix> matrix(const char* key) const {
    const YAML::Node node = find(key);
    if (!node.IsDefined()) return RawMatrix{};
    if (node.IsSequence()) {
      std::vector<std::string> tokens;
      if (auto e = tokens_of(node, key, tokens)) return *e;
      return make_sequence(name_, key, tokens);
    }
    if (!node.IsMap()) return parse_error(name_, key, "expected a matrix {rows, cols, data} or a sequence of numbers");
    const YAML::Node rows = node["rows"], cols = node["cols"], data = node["data"], dt = node["dt"];
    for (const auto& [what, part] : {std::pair<const char*, const YAML::Node*>{"rows", &rows}, {"cols", &cols}})
      if (!part->IsDefined() || !part->IsScalar()) return parse_error(name_, std::string(key) + "." + what, "missing");
    if (!data.IsDefined() || !data.IsSequence())
      return parse_error(name_, std::string(key) + ".data", "missing (expected a sequence of numbers)");
    std::optional<std::string> dt_text;
    if (dt.IsDefined()) {
      if (!dt.IsScalar()) return parse_error(name_, std::string(key) + ".dt", "expected a type such as d");
      dt_text = dt.Scalar();
    }
    std::vector<std::string> tokens;
    if (auto e = tokens_of(data, std::string(key) + ".data", tokens)) return *e;
    return make_matrix(name_, key, rows.Scalar(), cols.Scalar(), dt_text, tokens);
  }

 private:
  std::optional<Error> tokens_of(const YAML::Node& seq, const std::string& key,
                                 std::vector<std::string>& tokens) const {
    tokens.reserve(seq.size());
    for (const YAML::Node& item : seq) {
      if (!item.IsScalar())
        return parse_error(name_, key + "[" + std::to_string(tokens.size()) + "]", "expected a number");
      tokens.push_back(item.Scalar());
    }
    return std::nullopt;
  }

  YAML::Node root_;
  std::string name_;
};

// ---- XML (OpenCV FileStorage) through tinyxml2 ----

std::vector<std::string> split_whitespace(std::string_view text) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && std::string_view(" \t\r\n\f\v").find(text[i]) != std::string_view::npos) ++i;
    std::size_t j = i;
    while (j < text.size() && std::string_view(" \t\r\n\f\v").find(text[j]) == std::string_view::npos) ++j;
    if (j > i) out.emplace_back(text.substr(i, j - i));
    i = j;
  }
  return out;
}

class XmlSource {
 public:
  XmlSource(const tinyxml2::XMLElement* root, std::string name) : root_(root), name_(std::move(name)) {}

  const tinyxml2::XMLElement* find(const char* key) const { return root_->FirstChildElement(key); }

  Expected<std::optional<std::string>> scalar(const char* key) const {
    const tinyxml2::XMLElement* element = find(key);
    if (!element) return std::optional<std::string>();
    if (element->FirstChildElement()) return parse_error(name_, key, "expected a single value");
    std::string_view text = trim(element->GetText() ? element->GetText() : "");
    if (text.size() >= 2 && text.front() == '"' && text.back() == '"') text = text.substr(1, text.size() - 2);
    return std::optional<std::string>(std::string(text));
  }

  Expected<RawMatrix> matrix(const char* key) const {
    const tinyxml2::XMLElement* element = find(key);
    if (!element) return RawMatrix{};
    if (!element->FirstChildElement())  // a plain sequence: the numbers as the element's text
      return make_sequence(name_, key, split_whitespace(element->GetText() ? element->GetText() : ""));
    const tinyxml2::XMLElement* rows = element->FirstChildElement("rows");
    const tinyxml2::XMLElement* cols = element->FirstChildElement("cols");
    const tinyxml2::XMLElement* data = element->FirstChildElement("data");
    const tinyxml2::XMLElement* dt = element->FirstChildElement("dt");
    for (const auto& [what, part] :
         {std::pair<const char*, const tinyxml2::XMLElement*>{"rows", rows}, {"cols", cols}, {"data", data}})
      if (!part) return parse_error(name_, std::string(key) + "." + what, "missing");
    std::optional<std::string> dt_text;
    if (dt) dt_text = dt->GetText() ? dt->GetText() : "";
    return make_matrix(name_, key, rows->GetText() ? rows->GetText() : "", cols->GetText() ? cols->GetText() : "",
                       dt_text, split_whitespace(data->GetText() ? data->GetText() : ""));
  }

 private:
  const tinyxml2::XMLElement* root_;
  std::string name_;
};

// ---- the common part: keys, shapes, models ----

template <typename Source>
Expected<RawMatrix> first_matrix(const Source& source, std::initializer_list<const char*> keys) {
  for (const char* key : keys) {
    Expected<RawMatrix> m = source.matrix(key);
    if (!m || !m->key.empty()) return m;
  }
  return RawMatrix{};
}

template <typename Source>
Expected<std::optional<std::string>> first_scalar(const Source& source, std::initializer_list<const char*> keys,
                                                  std::string& found) {
  for (const char* key : keys) {
    Expected<std::optional<std::string>> s = source.scalar(key);
    if (!s || *s) {
      found = key;
      return s;
    }
  }
  return std::optional<std::string>();
}

template <typename Source>
std::optional<Error> read_size(const Source& source, const std::string& name, std::initializer_list<const char*> keys,
                               int& out) {
  std::string key;
  Expected<std::optional<std::string>> text = first_scalar(source, keys, key);
  if (!text) return text.error();
  if (!*text) return std::nullopt;
  if (auto e = to_int(**text, out)) return parse_error(name, key, *e);
  if (out < 0) return parse_error(name, key, "must not be negative, got " + std::to_string(out));
  return std::nullopt;
}

template <typename Source>
Expected<Calibration> build(const Source& source, const std::string& name, std::string format) {
  Calibration c;
  c.format = std::move(format);
  if (auto e = read_size(source, name, {"image_width", "image_Width"}, c.width)) return *e;
  if (auto e = read_size(source, name, {"image_height", "image_Height"}, c.height)) return *e;
  std::string key;
  Expected<std::optional<std::string>> camera_name = first_scalar(source, {"camera_name"}, key);
  if (!camera_name) return camera_name.error();
  if (*camera_name) c.camera_name = **camera_name;

  // K: 3x3 (a sequence of 9 values is read row-major), [fx 0 cx; 0 fy cy; 0 0 1].
  Expected<RawMatrix> k = first_matrix(source, {"camera_matrix", "cameraMatrix", "Camera_Matrix", "K"});
  if (!k) return k.error();
  if (k->key.empty())
    return parse_error(name, "camera_matrix", "missing (no camera_matrix, cameraMatrix, Camera_Matrix or K)");
  if (k->sequence ? k->data.size() != 9 : k->rows != 3 || k->cols != 3)
    return parse_error(name, k->key,
                       k->sequence
                           ? "expected 9 values (3x3), got " + std::to_string(k->data.size())
                           : "expected a 3x3 matrix, got " + std::to_string(k->rows) + "x" + std::to_string(k->cols));
  const std::vector<double>& K = k->data;
  const double scale = std::max({std::abs(K[0]), std::abs(K[4]), 1.0});
  if (std::abs(K[1]) > 1e-12 * scale)
    return parse_error(name, k->key, "skew K(0,1) = " + std::to_string(K[1]) + ": heatpose's cameras have none");
  if (std::abs(K[3]) > 1e-12 * scale || std::abs(K[6]) > 1e-12 * scale || std::abs(K[7]) > 1e-12 * scale)
    return parse_error(name, k->key, "not a camera matrix: K(1,0), K(2,0) and K(2,1) must be 0");
  if (std::abs(K[8] - 1) > 1e-12)
    return parse_error(name, k->key, "not a camera matrix: K(2,2) = " + std::to_string(K[8]) + ", must be 1");
  c.pinhole = heatpose::PinholeCameraD{K[0], K[4], K[2], K[5]};
  if (heatpose::Status s = c.pinhole.validate(); !s) return parse_error(name, k->key, s.error().message);

  // D: 1xN or Nx1 (or a sequence).
  Expected<RawMatrix> d =
      first_matrix(source, {"distortion_coefficients", "distCoeffs", "Distortion_Coefficients", "D"});
  if (!d) return d.error();
  if (!d->key.empty()) {
    if (d->rows != 1 && d->cols != 1 && d->rows * d->cols != 0)
      return parse_error(
          name, d->key, "expected a 1xN or Nx1 matrix, got " + std::to_string(d->rows) + "x" + std::to_string(d->cols));
    c.coefficients = d->data;
  }
  const std::string d_key = d->key.empty() ? std::string("distortion_coefficients") : d->key;

  // R and P (ROS): shapes only.
  for (const auto& [rkey, rows, cols, out] :
       {std::tuple<const char*, int, int, std::vector<double>*>{"rectification_matrix", 3, 3, &c.rectification},
        {"projection_matrix", 3, 4, &c.projection}}) {
    Expected<RawMatrix> m = source.matrix(rkey);
    if (!m) return m.error();
    if (m->key.empty()) continue;
    if (m->sequence ? static_cast<int>(m->data.size()) != rows * cols : m->rows != rows || m->cols != cols)
      return parse_error(name, rkey, "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix");
    *out = m->data;
  }

  // The model: ROS's distortion_model, else the OpenCV tutorial's fisheye_model flag.
  Expected<std::optional<std::string>> model = first_scalar(source, {"distortion_model"}, key);
  if (!model) return model.error();
  bool fisheye = false;
  if (*model) {
    const std::string& m = **model;
    if (m == "equidistant" || m == "fisheye") {
      fisheye = true;
    } else if (m != "plumb_bob" && m != "rational_polynomial") {
      return parse_error(name, "distortion_model",
                         "unknown model " + quote(m) + " (known: plumb_bob, rational_polynomial, equidistant)");
    }
  } else {
    Expected<std::optional<std::string>> flag = first_scalar(source, {"fisheye_model"}, key);
    if (!flag) return flag.error();
    if (*flag) {
      int value = 0;
      if (auto e = to_int(**flag, value)) return parse_error(name, "fisheye_model", *e);
      fisheye = value != 0;
    }
  }
  const std::size_t n = c.coefficients.size();
  if (fisheye) {
    if (n != 4)
      return parse_error(name, d_key,
                         "the fisheye (equidistant) model takes 4 coefficients k1 k2 k3 k4, got " + std::to_string(n));
    c.model = "fisheye";
    if (heatpose::Status s = heatpose::FisheyeCameraD(c.pinhole, c.coefficients).validate(); !s)
      return parse_error(name, d_key, s.error().message);
  } else if (n == 0) {
    c.model = "pinhole";
  } else {
    if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
      return parse_error(name, d_key,
                         std::to_string(n) +
                             " coefficients; OpenCV's models take 4, 5, 8, 12 or 14 "
                             "(k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [taux tauy]]]])");
    c.model = "opencv";
    if (heatpose::Status s = heatpose::OpenCvCameraD(c.pinhole, c.coefficients).validate(); !s)
      return parse_error(name, d_key, s.error().message);
  }
  return c;
}

Expected<Calibration> parse_yaml(std::string text, const std::string& name) {
  // OpenCV writes the YAML 1.0 directive as "%YAML:1.0", not valid YAML (yaml-cpp 0.7 happens
  // to skip it as an unknown directive; stricter parsers reject it). It changes nothing here,
  // so it becomes a comment, whatever the yaml-cpp version (the line numbers stay).
  bool opencv = false;
  if (text.compare(0, 6, "%YAML:") == 0) {
    text.insert(0, "# ");
    opencv = true;
  }
  const YAML::Node root = YAML::Load(text);
  if (!root.IsMap()) return parse_error(name, "", "not a calibration: the YAML document is not a map of keys");
  if (!opencv) opencv = text.find("!!opencv-matrix") != std::string::npos;
  return build(YamlSource(root, name), name, opencv ? "opencv-yaml" : "ros-yaml");
}

Expected<Calibration> parse_xml(const std::string& text, const std::string& name) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
    return parse_error(name, "", std::string("malformed XML: ") + (doc.ErrorStr() ? doc.ErrorStr() : "unknown error"));
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "opencv_storage")
    return parse_error(name, "",
                       std::string("not an OpenCV FileStorage XML file (root element <") + (root ? root->Name() : "") +
                           ">, expected <opencv_storage>)");
  return build(XmlSource(root, name), name, "opencv-xml");
}

}  // namespace

heatpose::Expected<Calibration> parse_calibration(const std::string& text, const std::string& name) {
  try {
    std::string_view body = text;
    if (body.compare(0, 3, "\xEF\xBB\xBF") == 0) body.remove_prefix(3);  // a UTF-8 byte-order mark
    const std::string_view content = trim(body);
    if (content.empty()) return parse_error(name, "", "empty file");
    if (content.front() == '<') return parse_xml(std::string(content), name);
    return parse_yaml(std::string(body), name);
  } catch (const YAML::Exception& e) {
    return parse_error(name, "", std::string("malformed YAML: ") + e.what());
  } catch (const std::exception& e) {
    return parse_error(name, "", std::string("cannot parse: ") + e.what());
  }
}

heatpose::Expected<Calibration> read_calibration(const std::string& path) {
  try {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status))
      return Error{ErrorCode::IoError, path + ": cannot open: " + (ec ? ec.message() : std::string("no such file"))};
    if (std::filesystem::is_directory(status)) return Error{ErrorCode::IoError, path + ": cannot read: is a directory"};
    std::ifstream in(path, std::ios::binary);
    if (!in) return Error{ErrorCode::IoError, path + ": cannot open"};
    std::string text;
    char buffer[1 << 16];
    while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
      text.append(buffer, static_cast<std::size_t>(in.gcount()));
      if (text.size() > kMaxFileBytes) return parse_error(path, "", "larger than 64 MiB: not a calibration file");
    }
    if (in.bad()) return Error{ErrorCode::IoError, path + ": read error"};
    return parse_calibration(text, path);
  } catch (const std::exception& e) {
    return Error{ErrorCode::IoError, path + ": cannot read: " + e.what()};
  }
}

}  // namespace heatpose_examples
