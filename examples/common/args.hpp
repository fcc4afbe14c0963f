// Example-only command-line parsing shared by every example: --help prints the usage and
// exits 0; numbers are parsed strictly (the whole word, in range) and a bad one is an error
// naming the flag; unknown flags and surplus arguments are errors (exit 2). Not part of the
// library.
//
//   heatpose_examples::Args args("demo", "Runs the pipeline on synthetic frames.");
//   int frames = 150;
//   args.option("--frames", frames, "frames per object", 1, 1000000);
//   if (const int exit_code = args.parse(argc, argv); exit_code >= 0) return exit_code;
#pragma once

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace heatpose_examples {

/// True when strtoll / strtod could read `text` whole: not empty, no leading space (they
/// would skip it), and `end` at its end.
inline bool read_whole(const std::string& text, const char* end) {
  return !text.empty() && !std::isspace(static_cast<unsigned char>(text[0])) && end == text.c_str() + text.size();
}

/// Parses all of `text` as a base-10 integer in [min, max]; false (and `why`) otherwise.
inline bool parse_integer(const std::string& text, long long min, long long max, long long& value, std::string& why) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (!read_whole(text, end)) {
    why = "'" + text + "' is not an integer";
    return false;
  }
  if (errno == ERANGE || v < min || v > max) {
    why = "'" + text + "' is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    return false;
  }
  value = v;
  return true;
}

/// Parses all of `text` as a finite number in [min, max]; false (and `why`) otherwise.
inline bool parse_real(const std::string& text, double min, double max, double& value, std::string& why) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (!read_whole(text, end)) {
    why = "'" + text + "' is not a number";
    return false;
  }
  if (!std::isfinite(v) || v < min || v > max) {
    char range[96];
    std::snprintf(range, sizeof range, "[%g, %g]", min, max);
    why = "'" + text + "' is out of range " + range;
    return false;
  }
  value = v;
  return true;
}

/// A path as the user should read it: absolute and without "." or ".." parts.
inline std::string shown_path(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  return (ec ? path : absolute).lexically_normal().string();
}

/// Creates `dir` (and its parents) for the outputs; false with a message on stderr.
inline bool make_output_dir(const char* program, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    std::fprintf(stderr, "%s: --out: cannot create the folder '%s' (%s)\n", program, dir.c_str(),
                 ec ? ec.message().c_str() : "not a folder");
    return false;
  }
  return true;
}

class Args {
 public:
  Args(std::string program, std::string description)
      : program_(std::move(program)), description_(std::move(description)) {}

  /// A switch without a value (`--no-vsd`).
  Args& flag(const char* name, bool& out, const char* help) {
    specs_.push_back({name, "", help, false, "", [&out](const std::string&, std::string&) { return out = true; }});
    return *this;
  }

  /// An integer option, parsed strictly and checked against [min, max].
  template <typename Int>
  Args& option(const char* name, Int& out, const char* help, long long min, long long max) {
    static_assert(std::is_integral<Int>::value, "integer options only");
    specs_.push_back({name, "N", help, true, std::to_string(static_cast<long long>(out)),
                      [&out, min, max](const std::string& text, std::string& why) {
                        long long v = 0;
                        if (!parse_integer(text, min, max, v, why)) return false;
                        out = static_cast<Int>(v);
                        return true;
                      }});
    return *this;
  }

  /// A real option, finite and in [min, max].
  Args& option(const char* name, double& out, const char* help, double min, double max) {
    char shown[32];
    std::snprintf(shown, sizeof shown, "%g", out);
    specs_.push_back({name, "X", help, true, shown, [&out, min, max](const std::string& text, std::string& why) {
                        return parse_real(text, min, max, out, why);
                      }});
    return *this;
  }

  /// A text option (a path, a name, a list).
  Args& option(const char* name, std::string& out, const char* help, const char* metavar = "TEXT") {
    specs_.push_back({name, metavar, help, true, out, [&out](const std::string& text, std::string& why) {
                        if (text.empty()) return why = "needs a non-empty value", false;
                        out = text;
                        return true;
                      }});
    return *this;
  }

  /// An optional positional argument, filled in order.
  Args& positional(const char* name, std::string& out, const char* help) {
    positionals_.push_back({name, name, help, true, out, [&out](const std::string& text, std::string&) {
                              out = text;
                              return true;
                            }});
    return *this;
  }

  /// -1 to go on; otherwise the exit code to return (0 after --help, 2 after a mistake,
  /// with the usage or the mistake printed).
  int parse(int argc, char** argv) {
    std::size_t next_positional = 0;
    for (int i = 1; i < argc; ++i) {
      std::string word = argv[i];
      if (word == "--help" || word == "-h") {
        print_usage(stdout);
        return 0;
      }
      if (word.size() > 1 && word[0] == '-' && !looks_like_number(word)) {
        std::string value;
        bool has_value = false;
        if (const std::size_t eq = word.find('='); eq != std::string::npos) {
          value = word.substr(eq + 1);
          word.resize(eq);
          has_value = true;
        }
        const Spec* spec = find(word);
        if (!spec) return mistake("unknown option '" + word + "'");
        if (!spec->takes_value) {
          if (has_value) return mistake(word + " takes no value");
          std::string unused;
          spec->set("", unused);
          continue;
        }
        if (!has_value) {
          if (i + 1 >= argc) return mistake(word + " needs a value");
          value = argv[++i];
        }
        std::string why;
        if (!spec->set(value, why)) return mistake(word + ": " + why);
        continue;
      }
      if (next_positional >= positionals_.size()) return mistake("unexpected argument '" + word + "'");
      const Spec& spec = positionals_[next_positional++];
      std::string why;
      if (!spec.set(word, why)) return mistake(spec.name + ": " + why);
    }
    return -1;
  }

  void print_usage(std::FILE* to) const {
    std::fprintf(to, "usage: %s", program_.c_str());
    for (const Spec& p : positionals_) std::fprintf(to, " [%s]", p.name.c_str());
    if (!specs_.empty()) std::fprintf(to, " [options]");
    std::fprintf(to, "\n\n%s\n", description_.c_str());
    auto row = [&](const Spec& s, const std::string& left) {
      std::fprintf(to, "  %-26s %s", left.c_str(), s.help.c_str());
      if (s.takes_value && !s.shown_default.empty()) std::fprintf(to, " (default: %s)", s.shown_default.c_str());
      std::fprintf(to, "\n");
    };
    if (!positionals_.empty()) std::fprintf(to, "\narguments:\n");
    for (const Spec& p : positionals_) row(p, p.name);
    std::fprintf(to, "\noptions:\n");
    for (const Spec& s : specs_) row(s, s.takes_value ? s.name + " " + s.metavar : s.name);
    std::fprintf(to, "  %-26s %s\n", "-h, --help", "print this help and exit");
  }

 private:
  struct Spec {
    std::string name, metavar, help;
    bool takes_value;
    std::string shown_default;
    std::function<bool(const std::string&, std::string&)> set;
  };

  static bool looks_like_number(const std::string& word) {
    return word.size() > 1 && (std::isdigit(static_cast<unsigned char>(word[1])) || word[1] == '.');
  }

  const Spec* find(const std::string& name) const {
    for (const Spec& s : specs_)
      if (s.name == name) return &s;
    return nullptr;
  }

  int mistake(const std::string& what) const {
    std::fprintf(stderr, "%s: %s (run with --help for the usage)\n", program_.c_str(), what.c_str());
    return 2;
  }

  std::string program_, description_;
  std::vector<Spec> specs_, positionals_;
};

}  // namespace heatpose_examples
