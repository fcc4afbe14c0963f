// heatpose-bop: scores BOP-format pose estimates as bop_toolkit's eval_bop19_pose.py does
// (AR_VSD, AR_MSSD, AR_MSPD and the BOP19 AR, pooled over the dataset's targets), and per
// object the LINEMOD-style ADD(-S) < 10% d, ADD-S AUC, 2D projection and 5 cm 5 deg (the
// last two with the object's symmetries, as MSSD/MSPD); writes the ADD(-S) recall curve as
// an SVG plot (--out DIR/recall_curve.svg, or --plot FILE).
//
//   heatpose-bop --make-sample DIR           # writes a small BOP-format dataset + results
//   heatpose-bop --dataset DIR [--results FILE.csv] [--split test] [--out DIR] [--plot FILE]
//                [--dataset-name lmo] [--image-width N] [--symmetric 10,11]
//                [--visib-gt-min X] [--no-vsd]
//   heatpose-bop --help                      # every option with its default
//
// Object names in the table: models_info.json's optional "name" (a heatpose extension that
// bop_toolkit ignores), else LINEMOD's names for lm / lmo, else obj_000001 and so on.
//
// bop_toolkit's rules (include/heatpose/metrics/bop_evaluation.hpp): models from
// models_eval/ (models/ if absent); targets from test_targets_bop19.json (every instance if
// absent), each with its inst_count best-scored estimates; valid ground truths the
// inst_count most visible ones (scene_gt_info.json's visib_fract; --visib-gt-min X >= 0
// keeps those with visib_fract >= X instead); per image and object, estimates in score
// order each match the free valid ground truth with the lowest error below the threshold;
// MSPD errors scaled by 640 / the dataset's test image width (--image-width, else
// bop_toolkit's table by dataset name, the directory's name unless --dataset-name, else the
// width of the first depth image, read from its header even with --no-vsd; an error when
// none of these gives it); VSD from the depth images (<split>/<scene>/depth/<im>.png, 16-bit,
// times scene_camera's depth_scale) and the model rendered by heatpose's rasterizer.
// ADD-S objects: --symmetric, else bop_toolkit's per-dataset list (lm: 3, 7, 10, 11; lmo:
// 10, 11; ...).
//
// The Python scorer, `python3 -m heatpose.bop` (python/heatpose/bop.py), takes the same
// arguments with the same defaults and prints the same numbers (python/tests/test_bop.py
// compares the two); keep them in step.
//
// This file is the command line; the parts are in bop/: dataset.hpp (reading a BOP dataset,
// tested by tests/test_bop_dataset.cpp), sample.hpp (--make-sample), evaluate.hpp (the scoring
// and the report).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>

#include "bop/dataset.hpp"
#include "bop/evaluate.hpp"
#include "bop/sample.hpp"
#include "common/args.hpp"

namespace fs = std::filesystem;

namespace bop = heatpose_tools::bop;

namespace {

constexpr const char* kProgram = "heatpose-bop";

/// `text` as one shell word (single-quoted when it holds anything but [A-Za-z0-9_./+:=-]).
std::string shell_word(const std::string& text) {
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("_./+:=-", c) != nullptr;
  });
  if (plain) return text;
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

/// --make-sample DIR; `program` is how to run this tool again (printed in the next command).
int make_sample(const fs::path& dir, const std::string& program) {
  if (heatpose::Status s = bop::write_sample(dir); !s)
    return std::fprintf(stderr, "%s\n", s.error().message.c_str()), 1;
  const std::string shown = heatpose_examples::shown_path(dir);
  std::printf(
      "wrote a BOP-format sample to %s (2 objects, 40 images, object 1 twice in every fourth); now run\n"
      "  %s --dataset %s --symmetric 2\n",
      shown.c_str(), shell_word(program).c_str(), shell_word(shown).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string sample, dataset, results, out = ".", plot, symmetric;
  bop::Options opt;
  bool no_vsd = false;
  heatpose_examples::Args args(
      kProgram,
      "Scores BOP-format pose estimates as bop_toolkit's eval_bop19_pose.py (AR_VSD, AR_MSSD, AR_MSPD, BOP19 AR)\n"
      "and per object ADD(-S), ADD-S AUC, 2D projection and 5 cm 5 deg; writes the ADD(-S) recall curve (SVG).\n\n"
      "  heatpose-bop --make-sample DIR      writes a small BOP-format dataset and its results.csv\n"
      "  heatpose-bop --dataset DIR [--results FILE.csv] [--split test] [--out DIR] [--plot FILE]\n"
      "               [--dataset-name lmo] [--image-width N] [--symmetric 10,11] [--visib-gt-min X] [--no-vsd]");
  args.option("--make-sample", sample,
              "write a sample dataset (2 objects, 40 images) and results.csv to DIR, then stop", "DIR")
      .option("--dataset", dataset,
              "the BOP dataset to score (models_eval/ or models/, <split>/, test_targets_bop19.json)", "DIR")
      .option("--results", results, "the estimates in BOP's CSV format (default: <dataset>/results.csv)", "FILE.csv")
      .option("--split", opt.split, "the dataset's folder of test scenes", "NAME")
      .option("--out", out, "folder for recall_curve.svg, created if missing", "DIR")
      .option("--plot", plot, "write the recall curve to exactly FILE instead of <out>/recall_curve.svg", "FILE")
      .option("--dataset-name", opt.dataset_name,
              "the BOP name for bop_toolkit's tables: image width, ADD-S objects (default: the dataset folder's name)",
              "NAME")
      .option("--image-width", opt.image_width,
              "test image width N px, MSPD is scaled by 640 / N; 0 = bop_toolkit's width for the dataset, else the "
              "first depth image's (an error if neither is known)",
              0, 1000000)
      .option("--symmetric", symmetric, "objects scored with ADD-S (default: bop_toolkit's list for the dataset)",
              "ID,ID")
      .option("--visib-gt-min", opt.visib_gt_min,
              "keep ground truths with visib_fract >= X; < 0 = each target's inst_count most visible, as bop_toolkit",
              -1.0, 1.0)
      .flag("--no-vsd", no_vsd,
            "skip AR_VSD (and so the BOP19 AR): no rendering, no depth images decoded (the first one's header gives "
            "the MSPD width when the dataset table does not)");
  if (const int exit_code = args.parse(argc, argv); exit_code >= 0) return exit_code;
  auto mistake = [](const std::string& what) {
    std::fprintf(stderr, "%s: %s (run with --help for the usage)\n", kProgram, what.c_str());
    return 2;
  };
  if (!symmetric.empty()) {
    opt.symmetric_given = true;
    std::stringstream list(symmetric);
    for (std::string item; std::getline(list, item, ',');) {
      int id = 0;
      if (!bop::parse_id(item, id)) return mistake("--symmetric: '" + item + "' is not an object id");
      opt.symmetric.push_back(id);
    }
    if (symmetric.back() == ',') return mistake("--symmetric: '' is not an object id");
  }
  opt.vsd = !no_vsd;
  if (!sample.empty()) {
    // How to run this program again: its path as given (absolute) unless it came from PATH.
    const std::string self = argc > 0 && argv[0] ? argv[0] : kProgram;
    const std::string program = self.find('/') != std::string::npos ? heatpose_examples::shown_path(self) : self;
    return make_sample(sample, program);
  }
  if (dataset.empty()) return mistake("needs --dataset DIR or --make-sample DIR");
  if (!fs::is_directory(dataset))
    return mistake("--dataset: '" + heatpose_examples::shown_path(dataset) + "' is not a folder");
  if (results.empty()) results = (fs::path(dataset) / "results.csv").string();
  if (plot.empty()) {
    if (!heatpose_examples::make_output_dir(kProgram, out)) return 1;
    plot = (fs::path(out) / "recall_curve.svg").string();
  }
  opt.plot = plot;
  return bop::evaluate(dataset, results, opt);
}
