// Benchmarks for include/heatpose/metrics: ADD and ADD-S per pose on a 5k- and a 40k-point
// model; ADD-S with the ObjectModel's reused kd-tree vs a tree rebuilt per pose
// (adds_error, bop_toolkit's per-call cKDTree) vs O(N^2) brute force; Open3D's
// KDTreeFlann (same reuse scheme) and ComputePointCloudDistance (rebuild per pose) as peers
// when installed (HEATPOSE_HAVE_OPEN3D), and nanoflann's kd-tree both ways
// (HEATPOSE_HAVE_NANOFLANN, Debian's libnanoflann-dev). Each row reports the ADD-S of its first pose
// beside the time; a summary of median-time ratios and the accuracy check vs brute force
// is printed after the run.
//
//   bench_metrics --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "heatpose/metrics/add.hpp"
#include "heatpose/metrics/adds.hpp"
#include "heatpose/metrics/bop.hpp"
#include "heatpose/metrics/bop_evaluation.hpp"
#include "heatpose/metrics/vsd.hpp"
#include "heatpose/metrics/object_model.hpp"
#include "support/test_support.hpp"

#if defined(HEATPOSE_HAVE_NANOFLANN)
#include "nanoflann_peer.hpp"
#endif
#if defined(HEATPOSE_HAVE_OPEN3D)
#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#endif

namespace {

using heatpose::PoseD;

/// Mesh-like vertices: points on an ellipsoid surface (semi-axes 60, 40, 30 mm), with a
/// little radial noise so no two are equidistant by construction.
Eigen::Matrix3Xd model_points(Eigen::Index n) {
  std::mt19937 rng(static_cast<unsigned>(n));
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix3Xd p(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * (1.0 + 0.01 * g(rng));
    p.col(i) = Eigen::Vector3d(60 * d.x(), 40 * d.y(), 30 * d.z());
  }
  return p;
}

struct PosePair {
  PoseD estimate, truth;
};

/// Estimates a few degrees and millimetres off the truth (the regime where ADD-S decides).
std::vector<PosePair> pose_pairs() {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<PosePair> pairs;
  for (int k = 0; k < 64; ++k) {
    const PoseD truth = heatpose_test::random_pose<double>(rng);
    const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const PoseD estimate(Eigen::AngleAxisd(0.1 * std::abs(g(rng)), axis).toRotationMatrix() * truth.R,
                         truth.t + 5.0 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
    pairs.push_back({estimate, truth});
  }
  return pairs;
}

const std::vector<PosePair>& pairs() {
  static const std::vector<PosePair> p = pose_pairs();
  return p;
}

const Eigen::Matrix3Xd& points(Eigen::Index n) {
  static std::map<Eigen::Index, Eigen::Matrix3Xd> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, model_points(n)).first;
  return it->second;
}

const heatpose::ObjectModelD& model(Eigen::Index n) {
  static std::map<Eigen::Index, heatpose::ObjectModelD> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, *heatpose::ObjectModelD::create(points(n))).first;
  return it->second;
}

double brute_force_adds(const Eigen::Matrix3Xd& p, const PoseD& estimate, const PoseD& truth) {
  const Eigen::Matrix3Xd pe = estimate.apply(p), pg = truth.apply(p);
  double sum = 0;
  for (Eigen::Index i = 0; i < pg.cols(); ++i)
    sum += std::sqrt((pe.colwise() - pg.col(i)).colwise().squaredNorm().minCoeff());
  return sum / static_cast<double>(p.cols());
}

/// Reference ADD-S of pair 0 (brute force, computed once per size).
double reference_adds(Eigen::Index n) {
  static std::map<Eigen::Index, double> cache;
  auto it = cache.find(n);
  if (it == cache.end())
    it = cache.emplace(n, brute_force_adds(points(n), pairs()[0].estimate, pairs()[0].truth)).first;
  return it->second;
}

void report(benchmark::State& state, double first_value, Eigen::Index n) {
  state.counters["adds_mm"] = first_value;
  state.counters["abs_err_vs_brute"] = std::abs(first_value - reference_adds(n));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

/// A peer's ADD-S (`adds(pose pair)`) over the pose pairs in turn, then report() on pair 0.
template <typename Adds>
void time_adds(benchmark::State& state, Eigen::Index n, const Adds& adds) {
  std::size_t k = 0;
  for (auto _ : state) {
    const double e = adds(pairs()[k++ % pairs().size()]);
    benchmark::DoNotOptimize(e);
  }
  report(state, adds(pairs()[0]), n);
}

#if defined(HEATPOSE_HAVE_OPEN3D) || defined(HEATPOSE_HAVE_NANOFLANN)
/// The points of the n-point model in a heatpose KdTree's leaf order (leaf size 32, as
/// ObjectModel's): the query order the peers' tree-reuse rows are asked in, as ours.
Eigen::Matrix3Xd leaf_ordered_points(Eigen::Index n) {
  const heatpose::KdTreeD ordering(points(n), 32);
  Eigen::Matrix3Xd data(3, n);
  for (Eigen::Index i = 0; i < n; ++i) data.col(i) = points(n).col(ordering.leaf_order()[static_cast<std::size_t>(i)]);
  return data;
}
#endif

void BM_ADD(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const auto& m = model(n);
  std::size_t k = 0;
  double first = 0;
  for (auto _ : state) {
    const PosePair& p = pairs()[k++ % pairs().size()];
    const double e = *m.add(p.estimate, p.truth);
    benchmark::DoNotOptimize(e);
  }
  first = *m.add(pairs()[0].estimate, pairs()[0].truth);
  state.counters["add_mm"] = first;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_ADDS_tree_reuse(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const auto& m = model(n);
  std::size_t k = 0;
  for (auto _ : state) {
    const PosePair& p = pairs()[k++ % pairs().size()];
    const double e = *m.adds(p.estimate, p.truth);
    benchmark::DoNotOptimize(e);
  }
  report(state, *m.adds(pairs()[0].estimate, pairs()[0].truth), n);
}

void BM_ADDS_rebuild_per_pose(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const auto& p3 = points(n);
  std::size_t k = 0;
  for (auto _ : state) {
    const PosePair& p = pairs()[k++ % pairs().size()];
    const double e = *heatpose::adds_error(p3, p.estimate, p.truth);
    benchmark::DoNotOptimize(e);
  }
  report(state, *heatpose::adds_error(p3, pairs()[0].estimate, pairs()[0].truth), n);
}

void BM_ADDS_brute_force(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const auto& p3 = points(n);
  std::size_t k = 0;
  for (auto _ : state) {
    const PosePair& p = pairs()[k++ % pairs().size()];
    const double e = brute_force_adds(p3, p.estimate, p.truth);
    benchmark::DoNotOptimize(e);
  }
  report(state, reference_adds(n), n);
}

void BM_MSSD_continuous_symmetry(benchmark::State& state) {
  // One continuous symmetry, BOP's default step: 315 candidate transformations.
  const Eigen::Index n = state.range(0);
  const auto syms = *heatpose::symmetry_transformations<double>({}, {heatpose::ContinuousSymmetry<double>{}});
  heatpose::ObjectModelOptions<double> options;
  options.symmetries = syms;
  const auto m = *heatpose::ObjectModelD::create(points(n), options);
  std::size_t k = 0;
  for (auto _ : state) {
    const PosePair& p = pairs()[k++ % pairs().size()];
    const double e = *m.mssd(p.estimate, p.truth);
    benchmark::DoNotOptimize(e);
  }
  state.counters["mssd_mm"] = *m.mssd(pairs()[0].estimate, pairs()[0].truth);
  state.counters["symmetries"] = static_cast<double>(syms.size());
}

#if defined(HEATPOSE_HAVE_OPEN3D)
/// Open3D with the same scheme as ObjectModel: one KDTreeFlann over the object-frame points,
/// queries moved into the estimate's frame and asked in the same order (our tree's leaf order).
void BM_Open3D_ADDS_tree_reuse(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const Eigen::MatrixXd data = leaf_ordered_points(n);
  const open3d::geometry::KDTreeFlann tree(data);
  std::vector<int> index(1);
  std::vector<double> d2(1);
  auto adds = [&](const PosePair& p) {
    const Eigen::Matrix3d M = p.estimate.R.transpose() * p.truth.R;
    const Eigen::Vector3d c = p.estimate.R.transpose() * (p.truth.t - p.estimate.t);
    double sum = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d q = M * data.col(i) + c;
      tree.SearchKNN(q, 1, index, d2);
      sum += std::sqrt(d2[0]);
    }
    return sum / static_cast<double>(n);
  };
  time_adds(state, n, adds);
}

/// Open3D's ComputePointCloudDistance: builds a tree over the estimate-posed cloud per pose
/// (what bop_toolkit's adi does with scipy's cKDTree).
void BM_Open3D_ADDS_rebuild_per_pose(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const Eigen::Matrix3Xd& p3 = points(n);
  auto adds = [&](const PosePair& p) {
    open3d::geometry::PointCloud est, gt;
    const Eigen::Matrix3Xd pe = p.estimate.apply(p3), pg = p.truth.apply(p3);
    est.points_.resize(static_cast<std::size_t>(n));
    gt.points_.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      est.points_[static_cast<std::size_t>(i)] = pe.col(i);
      gt.points_[static_cast<std::size_t>(i)] = pg.col(i);
    }
    const std::vector<double> d = gt.ComputePointCloudDistance(est);
    double sum = 0;
    for (double v : d) sum += v;
    return sum / static_cast<double>(n);
  };
  time_adds(state, n, adds);
}
#endif

#if defined(HEATPOSE_HAVE_NANOFLANN)
using heatpose_bench::NanoflannCloud;
using heatpose_bench::NanoflannTree;

/// nanoflann with ObjectModel's scheme: one tree over the object-frame points (in our tree's
/// leaf order, as the Open3D row), queries moved into the estimate's frame.
void BM_Nanoflann_ADDS_tree_reuse(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const Eigen::Matrix3Xd data = leaf_ordered_points(n);
  const NanoflannCloud cloud{data};
  const NanoflannTree tree(3, cloud);
  auto adds = [&](const PosePair& p) {
    const Eigen::Matrix3d M = p.estimate.R.transpose() * p.truth.R;
    const Eigen::Vector3d c = p.estimate.R.transpose() * (p.truth.t - p.estimate.t);
    double sum = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d q = M * data.col(i) + c;
      std::uint32_t index = 0;
      double d2 = 0;
      tree.knnSearch(q.data(), 1, &index, &d2);
      sum += std::sqrt(d2);
    }
    return sum / static_cast<double>(n);
  };
  time_adds(state, n, adds);
}

/// nanoflann rebuilt per pose over the estimate-posed cloud, queried with the truth-posed
/// points (bop_toolkit's adi with scipy's cKDTree, in C++).
void BM_Nanoflann_ADDS_rebuild_per_pose(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const Eigen::Matrix3Xd& p3 = points(n);
  auto adds = [&](const PosePair& p) {
    const Eigen::Matrix3Xd pe = p.estimate.apply(p3), pg = p.truth.apply(p3);
    const NanoflannCloud cloud{pe};
    const NanoflannTree tree(3, cloud);
    double sum = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      std::uint32_t index = 0;
      double d2 = 0;
      tree.knnSearch(pg.col(i).data(), 1, &index, &d2);
      sum += std::sqrt(d2);
    }
    return sum / static_cast<double>(n);
  };
  time_adds(state, n, adds);
}
#endif

/// Console output plus the median (or single-run) CPU time per benchmark, for the ratios.
/// Everything here is single-threaded (run Open3D with OMP_NUM_THREADS=1), so CPU time is
/// the work done and is far less disturbed than wall time on a shared machine.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const std::string name = r.run_name.function_name + "/" + r.run_name.args;
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median")
        times_[name] = r.GetAdjustedCPUTime() * unit_ms(r);
      if (r.run_type == Run::RT_Iteration && !times_.count(name)) times_[name] = r.GetAdjustedCPUTime() * unit_ms(r);
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void print_ratios() const {
    std::printf("\nMedian CPU time per pose (ms) and ratios:\n");
    for (const char* n : {"5000", "40000"}) {
      const double reuse = get("BM_ADDS_tree_reuse", n);
      std::printf("  N=%s: ADD %.4f | ADD-S reuse %.4f | rebuild %.4f | brute %.2f", n, get("BM_ADD", n), reuse,
                  get("BM_ADDS_rebuild_per_pose", n), get("BM_ADDS_brute_force", n));
      std::printf(" | brute/reuse %.0fx | rebuild/reuse %.2fx", get("BM_ADDS_brute_force", n) / reuse,
                  get("BM_ADDS_rebuild_per_pose", n) / reuse);
      const double o3d_reuse = get("BM_Open3D_ADDS_tree_reuse", n),
                   o3d_rebuild = get("BM_Open3D_ADDS_rebuild_per_pose", n);
      if (o3d_reuse > 0)
        std::printf(" | Open3D KDTreeFlann reuse / ours %.2fx | Open3D ComputePointCloudDistance / ours %.2fx",
                    o3d_reuse / reuse, o3d_rebuild / reuse);
      const double nf_reuse = get("BM_Nanoflann_ADDS_tree_reuse", n),
                   nf_rebuild = get("BM_Nanoflann_ADDS_rebuild_per_pose", n);
      if (nf_reuse > 0)
        std::printf(" | ours / nanoflann reuse %.2fx | ours rebuild / nanoflann rebuild %.2fx", reuse / nf_reuse,
                    get("BM_ADDS_rebuild_per_pose", n) / nf_rebuild);
      std::printf("\n");
    }
  }

 private:
  static double unit_ms(const Run& r) {
    switch (r.time_unit) {
      case benchmark::kNanosecond: return 1e-6;
      case benchmark::kMicrosecond: return 1e-3;
      case benchmark::kMillisecond: return 1.0;
      case benchmark::kSecond: return 1e3;
    }
    return 1.0;
  }
  double get(const std::string& fn, const std::string& n) const {
    const auto it = times_.find(fn + "/" + n);
    return it == times_.end() ? -1.0 : it->second;
  }
  std::map<std::string, double> times_;
};

}  // namespace

namespace {

// Dataset-level BOP19 scoring of an LM-O-sized test set: 200 images x 8 objects, one
// instance each, one estimate per target, 10 thresholds (bop_toolkit's eval_calc_scores
// part; the per-pose errors are benchmarked above).
void BM_BopRecalls_lmo_sized(benchmark::State& state) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 0.6);
  std::vector<heatpose::BopTarget> targets;
  heatpose::BopGroundTruths gts;
  std::vector<heatpose::BopErrorRecord> records;
  for (int im = 0; im < 200; ++im)
    for (int obj = 1; obj <= 8; ++obj) {
      targets.push_back({2, im, obj, 1});
      gts[{2, im}].push_back({obj, 0.8});
      heatpose::BopErrorRecord r;
      r.scene_id = 2, r.im_id = im, r.obj_id = obj, r.score = u(rng);
      r.errors.push_back({obj - 1, {u(rng)}});
      records.push_back(r);
    }
  const std::vector<double> th = heatpose::bop19_correct_thresholds();
  double ar = 0;
  for (auto _ : state) {
    auto r = heatpose::bop_recalls(targets, gts, records, th, 1);
    ar = r->average_recall;
    benchmark::DoNotOptimize(ar);
  }
  state.counters["AR"] = ar;
}

// VSD of one estimate on a 640x480 image (depth images given; rendering is separate).
void BM_VsdError_640x480(benchmark::State& state) {
  const heatpose::PinholeCameraD cam{572.4, 573.6, 325.3, 242.0};
  std::vector<float> test(640 * 480, 0.f), gt(640 * 480, 0.f), est(640 * 480, 0.f);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const double dx = x - 320.0, dy = y - 240.0;
      const auto i = static_cast<std::size_t>(y * 640 + x);
      if (dx * dx + dy * dy < 80.0 * 80.0) gt[i] = static_cast<float>(700 + 0.01 * (dx * dx + dy * dy) / 80);
      if ((dx - 8) * (dx - 8) + dy * dy < 80.0 * 80.0)
        est[i] = static_cast<float>(705 + 0.01 * ((dx - 8) * (dx - 8) + dy * dy) / 80);
      test[i] = gt[i] > 0 ? gt[i] : 1200.f;
    }
  const heatpose::TensorView<const float, 2> t(test.data(), {480, 640}), g(gt.data(), {480, 640}),
      e(est.data(), {480, 640});
  double first = 0;
  for (auto _ : state) {
    auto v = heatpose::vsd_error(t, e, g, cam, 100.0);
    first = (*v)[0];
    benchmark::DoNotOptimize(first);
  }
  state.counters["vsd_tau0.05"] = first;
}

}  // namespace

BENCHMARK(BM_BopRecalls_lmo_sized)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VsdError_640x480)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ADD)->Arg(5000)->Arg(40000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ADDS_tree_reuse)->Arg(5000)->Arg(40000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ADDS_rebuild_per_pose)->Arg(5000)->Arg(40000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ADDS_brute_force)->Arg(5000)->Arg(40000)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_MSSD_continuous_symmetry)->Arg(5000)->Unit(benchmark::kMillisecond);
#if defined(HEATPOSE_HAVE_NANOFLANN)
BENCHMARK(BM_Nanoflann_ADDS_tree_reuse)->Arg(5000)->Arg(40000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Nanoflann_ADDS_rebuild_per_pose)->Arg(5000)->Arg(40000)->Unit(benchmark::kMillisecond);
#endif
#if defined(HEATPOSE_HAVE_OPEN3D)
BENCHMARK(BM_Open3D_ADDS_tree_reuse)->Arg(5000)->Arg(40000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Open3D_ADDS_rebuild_per_pose)->Arg(5000)->Arg(40000)->Unit(benchmark::kMillisecond);
#endif

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  benchmark::Shutdown();
  return 0;
}
