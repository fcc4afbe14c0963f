// heatpose-bop's evaluation: bop_toolkit's eval_calc_errors + eval_calc_scores +
// eval_bop19_pose on a BOP-format dataset, and per object the LINEMOD-style scores; prints the
// report (python/heatpose/bop.py prints the same text: keep them in step). Part of tools/.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace heatpose_tools::bop {

/// heatpose-bop's options (its --help gives each one's meaning).
struct Options {
  std::string split = "test", plot, dataset_name;
  std::vector<int> symmetric;  // --symmetric's ids
  bool symmetric_given = false;
  int image_width = 0;
  double visib_gt_min = -1;
  bool vsd = true;
};

/// Scores `results_path` against the dataset, prints the report on stdout and writes the recall
/// curve to opt.plot. Returns the exit code: 0, or 1 after "error: ..." on stderr.
int evaluate(const std::filesystem::path& dataset, const std::string& results_path, Options opt);

}  // namespace heatpose_tools::bop
