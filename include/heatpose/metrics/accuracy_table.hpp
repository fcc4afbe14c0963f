// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/accuracy_table.hpp
/// `AccuracyTable`: per-object counts of correct poses and the mean over objects, the shape
/// of the LINEMOD tables (one row per object, "ADD(-S) < 0.1 d" in percent, then the mean).
///
/// The mean is over OBJECTS (each object weighs the same, as in the HeatNet paper, PVNet
/// and the BOP per-dataset scores); `overall_accuracy()` is the instance-weighted
/// alternative. A missing estimate must still be added (as an infinite error) or it
/// silently raises the accuracy.
#pragma once

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace heatpose {

struct AccuracyRow {
  int object_id = 0;
  std::string name;    ///< "" when not set
  std::string metric;  ///< e.g. "ADD" or "ADD-S"; "" when not set
  std::size_t count = 0;
  std::size_t correct = 0;
  double error_sum = 0;  ///< of the finite errors
  std::size_t finite = 0;

  double accuracy() const { return count ? static_cast<double>(correct) / static_cast<double>(count) : 0.0; }
  /// Mean of the finite errors (NaN when there are none).
  double mean_error() const { return finite ? error_sum / static_cast<double>(finite) : std::nan(""); }
};

class AccuracyTable {
 public:
  /// Records one instance: correct when error < threshold (strict; NaN is wrong).
  void add(int object_id, double error, double threshold) {
    AccuracyRow& row = row_for(object_id);
    ++row.count;
    row.correct += error < threshold ? 1u : 0u;
    if (std::isfinite(error)) {
      row.error_sum += error;
      ++row.finite;
    }
  }
  void set_name(int object_id, std::string name) { row_for(object_id).name = std::move(name); }
  void set_metric(int object_id, std::string metric) { row_for(object_id).metric = std::move(metric); }

  /// Rows sorted by object id.
  std::vector<AccuracyRow> rows() const {
    std::vector<AccuracyRow> out;
    for (const auto& kv : rows_) out.push_back(kv.second);
    return out;
  }
  bool empty() const { return rows_.empty(); }

  /// Mean of the per-object accuracies over objects with at least one instance (0 if none).
  double mean_accuracy() const {
    double sum = 0;
    std::size_t objects = 0;
    for (const auto& kv : rows_)
      if (kv.second.count) {
        sum += kv.second.accuracy();
        ++objects;
      }
    return objects ? sum / static_cast<double>(objects) : 0.0;
  }

  /// Correct instances over all instances (0 if none).
  double overall_accuracy() const {
    std::size_t count = 0, correct = 0;
    for (const auto& kv : rows_) {
      count += kv.second.count;
      correct += kv.second.correct;
    }
    return count ? static_cast<double>(correct) / static_cast<double>(count) : 0.0;
  }

  /// A Markdown table: id | object | metric | instances | accuracy % | mean error, then the
  /// mean over objects. `what` names the criterion in the header (e.g. "ADD(-S) < 0.1d").
  std::string to_markdown(const std::string& what = "accuracy") const {
    std::string out =
        "| id | object | metric | instances | " + what + " (%) | mean error |\n|---|---|---|---|---|---|\n";
    char buf[256];
    for (const auto& kv : rows_) {
      const AccuracyRow& r = kv.second;
      std::snprintf(buf, sizeof buf, "| %d | %s | %s | %zu | %.2f | %.4g |\n", r.object_id, r.name.c_str(),
                    r.metric.c_str(), r.count, 100.0 * r.accuracy(), r.mean_error());
      out += buf;
    }
    std::snprintf(buf, sizeof buf, "| | **mean over objects** | | | **%.2f** | |\n", 100.0 * mean_accuracy());
    out += buf;
    return out;
  }

 private:
  AccuracyRow& row_for(int object_id) {
    AccuracyRow& row = rows_[object_id];
    row.object_id = object_id;
    return row;
  }
  std::map<int, AccuracyRow> rows_;
};

}  // namespace heatpose
