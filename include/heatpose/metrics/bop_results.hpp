// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/bop_results.hpp
/// Reading and writing pose estimates in the BOP Challenge results format (bop_toolkit
/// `inout.load_bop_results` / `save_bop_results`): a CSV file with the header
///
///     scene_id,im_id,obj_id,score,R,t,time
///
/// and one estimate per line; R is 9 numbers (row-major, separated by spaces), t is 3
/// numbers in millimetres (x_cam = R x_obj + t), time is the per-image run time in seconds
/// (-1 when unknown). Malformed input is a ParseError whose message starts with
/// "<file>:<line>:"; empty lines are skipped, CRLF line ends accepted.
#pragma once

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/detail/numbers.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"

namespace heatpose {

template <typename Scalar>
struct BopEstimate {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  Scalar score = 1;
  Pose<Scalar> pose;  ///< cam_T_obj, R as stored (not re-orthonormalised), t in mm
  Scalar time = -1;   ///< seconds, -1 if unknown
};

namespace detail {
namespace metrics {

inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(s);
  while (std::getline(in, field, sep)) out.push_back(field);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

/// The field without leading and trailing spaces or tabs.
inline std::string_view trim(const std::string& text) {
  std::size_t b = 0, e = text.size();
  while (b < e && (text[b] == ' ' || text[b] == '\t')) ++b;
  while (e > b && (text[e - 1] == ' ' || text[e - 1] == '\t')) --e;
  return std::string_view(text).substr(b, e - b);
}

/// Parses a whole field as a finite double (leading/trailing spaces allowed), whatever the
/// process's locale (std::from_chars).
inline bool parse_double(const std::string& text, double& value) {
  return detail::parse_double(metrics::trim(text), value) && std::isfinite(value);
}

inline bool parse_int(const std::string& text, int& value) {
  std::int64_t v = 0;
  if (!parse_int64(metrics::trim(text), v) || v < std::numeric_limits<int>::min() ||
      v > std::numeric_limits<int>::max())
    return false;
  value = static_cast<int>(v);
  return true;
}

/// Parses `count` space-separated finite numbers.
inline bool parse_numbers(const std::string& text, int count, double* out) {
  std::istringstream in(text);
  std::string token;
  int n = 0;
  while (in >> token) {
    if (n == count || !metrics::parse_double(token, out[n])) return false;
    ++n;
  }
  return n == count;
}

}  // namespace metrics
}  // namespace detail

/// Parses BOP results CSV text; `source` names the file in error messages.
template <typename Scalar = double>
Expected<std::vector<BopEstimate<Scalar>>> parse_bop_results_csv(const std::string& text,
                                                                 const std::string& source = "<buffer>") {
  std::vector<BopEstimate<Scalar>> out;
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  bool header_seen = false;
  auto fail = [&](const std::string& what) {
    return Error{ErrorCode::ParseError, source + ":" + std::to_string(line_number) + ": " + what};
  };
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (!header_seen) {
      if (line != "scene_id,im_id,obj_id,score,R,t,time")
        return fail("expected the header 'scene_id,im_id,obj_id,score,R,t,time', got '" + line + "'");
      header_seen = true;
      continue;
    }
    const std::vector<std::string> f = detail::metrics::split(line, ',');
    if (f.size() != 7) return fail("expected 7 comma-separated fields, got " + std::to_string(f.size()));
    BopEstimate<Scalar> e;
    if (!detail::metrics::parse_int(f[0], e.scene_id) || e.scene_id < 0)
      return fail("scene_id '" + f[0] + "' is not a non-negative integer");
    if (!detail::metrics::parse_int(f[1], e.im_id) || e.im_id < 0)
      return fail("im_id '" + f[1] + "' is not a non-negative integer");
    if (!detail::metrics::parse_int(f[2], e.obj_id) || e.obj_id < 0)
      return fail("obj_id '" + f[2] + "' is not a non-negative integer");
    double score = 0, time = 0, r[9], t[3];
    if (!detail::metrics::parse_double(f[3], score)) return fail("score '" + f[3] + "' is not a finite number");
    if (!detail::metrics::parse_numbers(f[4], 9, r)) return fail("R must be 9 finite numbers separated by spaces");
    if (!detail::metrics::parse_numbers(f[5], 3, t)) return fail("t must be 3 finite numbers separated by spaces");
    if (!detail::metrics::parse_double(f[6], time)) return fail("time '" + f[6] + "' is not a finite number");
    Eigen::Matrix3d R;
    R << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
    const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (off > 1e-3 || R.determinant() <= 0)
      return fail("R is not a rotation matrix (max |R^T R - I| = " + std::to_string(off) + ")");
    e.score = static_cast<Scalar>(score);
    e.time = static_cast<Scalar>(time);
    e.pose = Pose<Scalar>(R.cast<Scalar>(), Eigen::Vector3d(t[0], t[1], t[2]).cast<Scalar>());
    out.push_back(e);
  }
  if (!header_seen) return Error{ErrorCode::ParseError, source + ":1: empty file (no header)"};
  return out;
}

/// Reads a BOP results CSV file. Errors: IoError when it cannot be read, else as parse.
template <typename Scalar = double>
Expected<std::vector<BopEstimate<Scalar>>> read_bop_results_csv(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return Error{ErrorCode::IoError, path + ": cannot open the file"};
  std::ostringstream content;
  content << file.rdbuf();
  if (file.bad()) return Error{ErrorCode::IoError, path + ": read error"};
  return parse_bop_results_csv<Scalar>(content.str(), path);
}

/// BOP results CSV text for `estimates`: each number in the shortest form that reads back
/// exactly (std::to_chars: parse(format(x)) == x), with '.' whatever the process's locale.
template <typename Scalar>
std::string format_bop_results_csv(const std::vector<BopEstimate<Scalar>>& estimates) {
  std::string out = "scene_id,im_id,obj_id,score,R,t,time\n";
  for (const BopEstimate<Scalar>& e : estimates) {
    out += std::to_string(e.scene_id) + "," + std::to_string(e.im_id) + "," + std::to_string(e.obj_id) + ",";
    detail::append_number(out, static_cast<double>(e.score));
    out += ',';
    for (int k = 0; k < 9; ++k) {
      detail::append_number(out, static_cast<double>(e.pose.R(k / 3, k % 3)));
      out += k < 8 ? ' ' : ',';
    }
    for (int k = 0; k < 3; ++k) {
      detail::append_number(out, static_cast<double>(e.pose.t(k)));
      out += k < 2 ? ' ' : ',';
    }
    detail::append_number(out, static_cast<double>(e.time));
    out += '\n';
  }
  return out;
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_BOP_RESULTS(EXTERN, S)                                                                    \
  EXTERN template Expected<std::vector<BopEstimate<S>>> parse_bop_results_csv(const std::string&, const std::string&); \
  EXTERN template Expected<std::vector<BopEstimate<S>>> read_bop_results_csv(const std::string&);                      \
  EXTERN template std::string format_bop_results_csv(const std::vector<BopEstimate<S>>&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_BOP_RESULTS(extern, float)
HEATPOSE_INSTANTIATE_BOP_RESULTS(extern, double)
#endif

}  // namespace heatpose
