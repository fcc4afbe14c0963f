// Benchmarks for keypoint selection: FPS, curvature, kd-tree, diameter and PLY reading, with
// Open3D and nanoflann (when installed) on the same inputs in the same process, one thread
// (OMP_NUM_THREADS=1). After the runs a table prints our/Open3D median time ratios; the
// kd-tree rows against nanoflann time both in pairs and report the ratio as a counter.
//
//   build/<dir>/benchmarks/bench_sampling --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "heatpose/io/mesh.hpp"
#include "heatpose/sampling/cps.hpp"
#include "heatpose/sampling/curvature.hpp"
#include "heatpose/sampling/fps.hpp"
#include "heatpose/sampling/surface.hpp"
#include "heatpose/spatial/kdtree.hpp"
#include "heatpose/spatial/points.hpp"
#include "heatpose/synth/shapes.hpp"

#if defined(HEATPOSE_HAVE_OPEN3D)
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
#pragma GCC diagnostic ignored "-Woverloaded-virtual"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wundef"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif
#include <Eigen/Eigenvalues>
#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/io/TriangleMeshIO.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
#endif

#if defined(HEATPOSE_HAVE_NANOFLANN)
#include "nanoflann_peer.hpp"
#endif

namespace {

using Matrix3Xd = Eigen::Matrix3Xd;

// Dense surface points of the demo drill (the realistic input: PVNet samples the surface).
const Matrix3Xd& surface_points(Eigen::Index n) {
  static std::map<Eigen::Index, Matrix3Xd> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    static const auto object = heatpose::synth::demo_object<double>();
    auto s = heatpose::sample_surface(object, n, {static_cast<std::uint64_t>(n)});
    it = cache.emplace(n, std::move(s->points)).first;
  }
  return it->second;
}

#if defined(HEATPOSE_HAVE_OPEN3D)
open3d::geometry::PointCloud to_open3d(const Matrix3Xd& p) {
  open3d::geometry::PointCloud cloud;
  cloud.points_.resize(static_cast<std::size_t>(p.cols()));
  for (Eigen::Index i = 0; i < p.cols(); ++i) cloud.points_[static_cast<std::size_t>(i)] = p.col(i);
  return cloud;
}
#endif

double min_pairwise(const Matrix3Xd& p, const std::vector<Eigen::Index>& picks) {
  double best = INFINITY;
  for (std::size_t a = 0; a < picks.size(); ++a)
    for (std::size_t b = a + 1; b < picks.size(); ++b)
      best = std::min(best, (p.col(picks[a]) - p.col(picks[b])).norm());
  return best;
}

constexpr int kKeypoints = 50;

void fps_ours(benchmark::State& state, Eigen::Index n) {
  const Matrix3Xd& p = surface_points(n);
  heatpose::FpsOptions o;
  o.start_index = 0;  // Open3D's start, so the picks are comparable
  std::vector<Eigen::Index> picks;
  for (auto _ : state) {
    auto r = heatpose::farthest_point_sampling(p, kKeypoints, o);
    picks = std::move(*r);
    benchmark::DoNotOptimize(picks.data());
  }
  state.counters["min_sep_mm"] = min_pairwise(p, picks);
#if defined(HEATPOSE_HAVE_OPEN3D)
  // Same algorithm and start: the picks must match Open3D's. Open3D returns them in index
  // order (SelectByIndex), so compare as sets of positions.
  const auto cloud = to_open3d(p);
  const auto theirs = cloud.FarthestPointDownSample(kKeypoints);
  int same = 0;
  for (const Eigen::Index j : picks)
    for (const auto& q : theirs->points_) same += (p.col(j) - q).norm() == 0.0;
  state.counters["same_as_open3d"] = same / double(kKeypoints);
#endif
}

void fps_ours_workspace(benchmark::State& state, Eigen::Index n) {
  const Matrix3Xd& p = surface_points(n);
  heatpose::FpsOptions o;
  o.start_index = 0;
  heatpose::FpsWorkspace<double> workspace;
  for (auto _ : state) {
    auto r = heatpose::farthest_point_sampling(p, kKeypoints, o, workspace);
    benchmark::DoNotOptimize(r->data());
  }
}

void fps_ours_float(benchmark::State& state, Eigen::Index n) {
  const Eigen::Matrix3Xf p = surface_points(n).cast<float>();
  heatpose::FpsOptions o;
  o.start_index = 0;
  for (auto _ : state) {
    auto r = heatpose::farthest_point_sampling(p, kKeypoints, o);
    benchmark::DoNotOptimize(r->data());
  }
}

/// point_curvature as users call it (its uniform-grid search), or through a kd-tree built
/// per call (the search it used before, and still uses when given a tree).
void curvature_ours(benchmark::State& state, Eigen::Index n, bool kdtree) {
  const Matrix3Xd& p = surface_points(n);
  Eigen::VectorXd c;
  for (auto _ : state) {
    std::optional<heatpose::KdTreeD> tree;
    if (kdtree) tree.emplace(p);
    auto r = heatpose::point_curvature(p, 30, kdtree ? &*tree : nullptr);
    c = std::move(*r);
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["mean_curv"] = c.mean();
#if defined(HEATPOSE_HAVE_OPEN3D)
  const auto cov = open3d::geometry::PointCloud::EstimatePerPointCovariances(
      to_open3d(p), open3d::geometry::KDTreeSearchParamKNN(30));
  double worst = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d ev =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov[static_cast<std::size_t>(i)]).eigenvalues();
    const double theirs = ev.sum() > 0 ? std::max(0.0, ev[0]) / ev.sum() : 0.0;
    worst = std::max(worst, std::abs(theirs - c[i]));
  }
  state.counters["max_diff_vs_open3d"] = worst;
#endif
}

void kdtree_build_ours(benchmark::State& state, Eigen::Index n) {
  const Matrix3Xd& p = surface_points(n);
  for (auto _ : state) {
    heatpose::KdTreeD tree(p);
    benchmark::DoNotOptimize(tree.node_count());
  }
}

void kdtree_knn_ours(benchmark::State& state, Eigen::Index n) {
  const Matrix3Xd& p = surface_points(n);
  const heatpose::KdTreeD tree(p);
  const Matrix3Xd& q = surface_points(10000);
  std::vector<heatpose::Neighbor<double>> out;
  double checksum = 0;
  for (auto _ : state) {
    checksum = 0;
    for (Eigen::Index i = 0; i < q.cols(); ++i) {
      tree.k_nearest(q.col(i), 10, out);
      checksum += out.back().squared_distance;
    }
    benchmark::DoNotOptimize(checksum);
  }
  state.counters["mean_d10_sq"] = checksum / double(q.cols());
  state.SetItemsProcessed(state.iterations() * q.cols());
}

// Single queries: 10000 surface points of another sample of the same surface, against a tree
// of N surface points; the radius holds ~10 neighbours on average (the mean_found counter).
constexpr double kRadius = 1.5;  // mm

void kdtree_nearest_ours(benchmark::State& state, Eigen::Index n) {
  const Matrix3Xd& p = surface_points(n);
  const heatpose::KdTreeD tree(p);
  const Matrix3Xd& q = surface_points(10000);
  double checksum = 0;
  for (auto _ : state) {
    checksum = 0;
    for (Eigen::Index i = 0; i < q.cols(); ++i) checksum += tree.nearest(q.col(i)).squared_distance;
    benchmark::DoNotOptimize(checksum);
  }
  state.counters["mean_d1_sq"] = checksum / double(q.cols());
  state.SetItemsProcessed(state.iterations() * q.cols());
}

void kdtree_radius_ours(benchmark::State& state, Eigen::Index n) {
  const Matrix3Xd& p = surface_points(n);
  const heatpose::KdTreeD tree(p);
  const Matrix3Xd& q = surface_points(10000);
  std::vector<heatpose::Neighbor<double>> out;
  std::size_t found = 0;
  for (auto _ : state) {
    found = 0;
    for (Eigen::Index i = 0; i < q.cols(); ++i) {
      tree.radius_search(q.col(i), kRadius, out);
      found += out.size();
    }
    benchmark::DoNotOptimize(found);
  }
  state.counters["mean_found"] = double(found) / double(q.cols());
  state.SetItemsProcessed(state.iterations() * q.cols());
}

#if defined(HEATPOSE_HAVE_NANOFLANN)
using heatpose_bench::NanoflannCloud;
using heatpose_bench::NanoflannTree;
constexpr int kK = 10;  // the k of the k-NN rows

// ours and nanoflann on the same job, timed in pairs within each iteration (the order
// alternating), so the VM's drift cancels: counters are the median times (ms) and the median
// of the per-pair ratios ours / nanoflann. `check` runs once after timing: it compares the two
// answers and sets same_as_nanoflann (1 when they agree on every query).
template <typename Ours, typename Theirs, typename Check>
void paired(benchmark::State& state, Ours&& ours, Theirs&& theirs, Check&& check) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> ours_ms, theirs_ms, ratios;
  bool ours_first = true;
  for (auto _ : state) {
    double t_ours = 0, t_theirs = 0;
    for (int turn = 0; turn < 2; ++turn) {
      const bool run_ours = (turn == 0) == ours_first;
      const auto start = Clock::now();
      if (run_ours)
        ours();
      else
        theirs();
      (run_ours ? t_ours : t_theirs) = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    }
    ours_first = !ours_first;
    ours_ms.push_back(t_ours);
    theirs_ms.push_back(t_theirs);
    ratios.push_back(t_ours / t_theirs);
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  state.counters["ours_ms"] = median(ours_ms);
  state.counters["nanoflann_ms"] = median(theirs_ms);
  state.counters["ours_over_nanoflann"] = median(ratios);
  state.counters["same_as_nanoflann"] = check();
}

void kdtree_build_paired(benchmark::State& state, Eigen::Index n) {
  const NanoflannCloud cloud{surface_points(n)};
  std::size_t nodes = 0;
  paired(
      state,
      [&] {
        const heatpose::KdTreeD tree(cloud.p);
        nodes += tree.node_count();
        benchmark::DoNotOptimize(nodes);
      },
      [&] {
        const NanoflannTree tree(3, cloud);
        benchmark::DoNotOptimize(&tree);
      },
      [] { return 1.0; });
}

// The answers are compared by squared distance, in order, for every query; indices are not
// (the two libraries break ties between equidistant points differently).
void kdtree_nearest_paired(benchmark::State& state, Eigen::Index n) {
  const NanoflannCloud cloud{surface_points(n)};
  const heatpose::KdTreeD ours(cloud.p);
  const NanoflannTree theirs(3, cloud);
  const Matrix3Xd& q = surface_points(10000);
  const auto nanoflann_nearest = [&](Eigen::Index i) {
    std::uint32_t index = 0;
    double d2 = 0;
    theirs.knnSearch(q.col(i).data(), 1, &index, &d2);
    return d2;
  };
  paired(
      state,
      [&] {
        double sum = 0;
        for (Eigen::Index i = 0; i < q.cols(); ++i) sum += ours.nearest(q.col(i)).squared_distance;
        benchmark::DoNotOptimize(sum);
      },
      [&] {
        double sum = 0;
        for (Eigen::Index i = 0; i < q.cols(); ++i) sum += nanoflann_nearest(i);
        benchmark::DoNotOptimize(sum);
      },
      [&] {
        int same = 0;
        for (Eigen::Index i = 0; i < q.cols(); ++i)
          same += ours.nearest(q.col(i)).squared_distance == nanoflann_nearest(i) ? 1 : 0;
        return same / double(q.cols());
      });
}

void kdtree_knn_paired(benchmark::State& state, Eigen::Index n) {
  const NanoflannCloud cloud{surface_points(n)};
  const heatpose::KdTreeD ours(cloud.p);
  const NanoflannTree theirs(3, cloud);
  const Matrix3Xd& q = surface_points(10000);
  std::vector<heatpose::Neighbor<double>> out;
  std::uint32_t index[kK];
  double d2[kK];
  paired(
      state,
      [&] {
        double sum = 0;
        for (Eigen::Index i = 0; i < q.cols(); ++i) {
          ours.k_nearest(q.col(i), kK, out);
          sum += out.back().squared_distance;
        }
        benchmark::DoNotOptimize(sum);
      },
      [&] {
        double sum = 0;
        for (Eigen::Index i = 0; i < q.cols(); ++i) {
          theirs.knnSearch(q.col(i).data(), kK, index, d2);
          sum += d2[kK - 1];
        }
        benchmark::DoNotOptimize(sum);
      },
      [&] {
        int same = 0;
        for (Eigen::Index i = 0; i < q.cols(); ++i) {
          theirs.knnSearch(q.col(i).data(), kK, index, d2);
          ours.k_nearest(q.col(i), kK, out);
          bool equal = out.size() == std::size_t(kK);
          for (int j = 0; equal && j < kK; ++j) equal = out[std::size_t(j)].squared_distance == d2[j];
          same += equal ? 1 : 0;
        }
        return same / double(q.cols());
      });
}

// nanoflann keeps d < r^2 and ours d <= r^2: the same unless a point lies exactly on the sphere.
void kdtree_radius_paired(benchmark::State& state, Eigen::Index n) {
  const NanoflannCloud cloud{surface_points(n)};
  const heatpose::KdTreeD ours(cloud.p);
  const NanoflannTree theirs(3, cloud);
  const Matrix3Xd& q = surface_points(10000);
  std::vector<heatpose::Neighbor<double>> out;
  std::vector<std::pair<std::uint32_t, double>> matches;
  const nanoflann::SearchParams sorted;  // eps 0, sorted by distance
  paired(
      state,
      [&] {
        std::size_t found = 0;
        for (Eigen::Index i = 0; i < q.cols(); ++i) {
          ours.radius_search(q.col(i), kRadius, out);
          found += out.size();
        }
        benchmark::DoNotOptimize(found);
      },
      [&] {
        std::size_t found = 0;
        for (Eigen::Index i = 0; i < q.cols(); ++i)
          found += theirs.radiusSearch(q.col(i).data(), kRadius * kRadius, matches, sorted);
        benchmark::DoNotOptimize(found);
      },
      [&] {
        int same = 0;
        for (Eigen::Index i = 0; i < q.cols(); ++i) {
          theirs.radiusSearch(q.col(i).data(), kRadius * kRadius, matches, sorted);
          ours.radius_search(q.col(i), kRadius, out);
          bool equal = out.size() == matches.size();
          for (std::size_t j = 0; equal && j < out.size(); ++j) equal = out[j].squared_distance == matches[j].second;
          same += equal ? 1 : 0;
        }
        return same / double(q.cols());
      });
}
#endif

void diameter_ours(benchmark::State& state, Eigen::Index n, bool sphere) {
  Matrix3Xd p = surface_points(n);
  if (sphere) p = (p.colwise().normalized() * 100.0).eval();
  double d = 0;
  for (auto _ : state) {
    d = heatpose::point_diameter(p);
    benchmark::DoNotOptimize(d);
  }
  state.counters["diameter_mm"] = d;
}

// A PLY file of the demo object's surface points with faces of the demo mesh, n vertices.
const std::string& ply_bytes(heatpose::PlyFormat format) {
  static std::map<int, std::string> cache;
  const int key = static_cast<int>(format);
  if (!cache.count(key)) {
    heatpose::MeshD mesh;
    mesh.vertices = surface_points(1000000);
    mesh.normals = mesh.vertices.colwise().normalized();
    mesh.faces.resize(3, 1000000);
    for (int f = 0; f < 1000000; ++f) mesh.faces.col(f) << f, (f + 1) % 1000000, (f + 7) % 1000000;
    cache[key] = *heatpose::write_ply_to_buffer(mesh, format);
  }
  return cache[key];
}

void ply_read_ours(benchmark::State& state, heatpose::PlyFormat format) {
  const std::string& bytes = ply_bytes(format);
  for (auto _ : state) {
    auto m = heatpose::read_ply_from_buffer<double>(bytes.data(), bytes.size(), "bench.ply");
    benchmark::DoNotOptimize(m->vertices.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}

#if defined(HEATPOSE_HAVE_OPEN3D)
void fps_open3d(benchmark::State& state, Eigen::Index n) {
  const auto cloud = to_open3d(surface_points(n));
  for (auto _ : state) {
    auto r = cloud.FarthestPointDownSample(kKeypoints);
    benchmark::DoNotOptimize(r.get());
  }
}
void curvature_open3d(benchmark::State& state, Eigen::Index n) {
  const auto cloud = to_open3d(surface_points(n));
  for (auto _ : state) {
    auto r =
        open3d::geometry::PointCloud::EstimatePerPointCovariances(cloud, open3d::geometry::KDTreeSearchParamKNN(30));
    benchmark::DoNotOptimize(r.data());
  }
}
void kdtree_build_open3d(benchmark::State& state, Eigen::Index n) {
  const auto cloud = to_open3d(surface_points(n));
  for (auto _ : state) {
    open3d::geometry::KDTreeFlann tree(cloud);
    benchmark::DoNotOptimize(&tree);
  }
}
void kdtree_knn_open3d(benchmark::State& state, Eigen::Index n) {
  const auto cloud = to_open3d(surface_points(n));
  const open3d::geometry::KDTreeFlann tree(cloud);
  const Matrix3Xd& q = surface_points(10000);
  std::vector<int> idx;
  std::vector<double> d2;
  double checksum = 0;
  for (auto _ : state) {
    checksum = 0;
    for (Eigen::Index i = 0; i < q.cols(); ++i) {
      tree.SearchKNN(Eigen::Vector3d(q.col(i)), 10, idx, d2);
      checksum += d2.back();
    }
    benchmark::DoNotOptimize(checksum);
  }
  state.counters["mean_d10_sq"] = checksum / double(q.cols());
  state.SetItemsProcessed(state.iterations() * q.cols());
}
void ply_read_open3d(benchmark::State& state, heatpose::PlyFormat format) {
  const std::string& bytes = ply_bytes(format);
  const std::string path = std::string("/tmp/heatpose_bench_") + std::to_string(static_cast<int>(format)) + ".ply";
  if (!heatpose::detail::write_file_bytes(path, bytes)) state.SkipWithError("cannot write temp file");
  for (auto _ : state) {
    open3d::geometry::TriangleMesh mesh;
    open3d::io::ReadTriangleMeshOptions options;
    open3d::io::ReadTriangleMesh(path, mesh, options);
    benchmark::DoNotOptimize(mesh.vertices_.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
  std::remove(path.c_str());
}
void ply_read_ours_file(benchmark::State& state, heatpose::PlyFormat format) {
  const std::string& bytes = ply_bytes(format);
  const std::string path = std::string("/tmp/heatpose_bench_ours_") + std::to_string(static_cast<int>(format)) + ".ply";
  if (!heatpose::detail::write_file_bytes(path, bytes)) state.SkipWithError("cannot write temp file");
  for (auto _ : state) {
    auto m = heatpose::read_ply<double>(path);
    benchmark::DoNotOptimize(m->vertices.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
  std::remove(path.c_str());
}
#endif

// Console output plus a record of median (or single-run) real times by name, for ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name != "median") continue;
      times_[run.run_name.function_name] = run.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void print_ratios() const {
    std::printf("\nours / open3d median real time (lower is better; < 1 means heatpose is faster)\n");
    for (const auto& [name, ours] : times_) {
      const auto pos = name.find("/ours");
      if (pos == std::string::npos || name.find("/ours_vs_") != std::string::npos) continue;
      std::string peer = name;
      peer.replace(pos, 5, "/open3d");
      auto it = times_.find(peer);
      if (it == times_.end() && name.rfind("fps_workspace/", 0) == 0)
        it = times_.find("fps/open3d" + name.substr(pos + 5));
      if (it != times_.end())
        std::printf("  %-40s %.3f\n", name.substr(0, pos).append(name.substr(pos + 5)).c_str(), ours / it->second);
    }
    std::printf("(the kd-tree rows against nanoflann are paired: see their ours_over_nanoflann counters)\n");
  }

 private:
  std::map<std::string, double> times_;
};

}  // namespace

int main(int argc, char** argv) {
  setenv("OMP_NUM_THREADS", "1", 1);  // before Open3D's first parallel region: one thread
  using heatpose::PlyFormat;
  for (Eigen::Index n : {10000, 100000, 1000000}) {
    const std::string tag = "/N=" + std::to_string(n);
    benchmark::RegisterBenchmark(("fps/ours" + tag).c_str(), fps_ours, n)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("fps_workspace/ours" + tag).c_str(), fps_ours_workspace, n)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("fps_float/ours" + tag).c_str(), fps_ours_float, n)->Unit(benchmark::kMillisecond);
#if defined(HEATPOSE_HAVE_OPEN3D)
    benchmark::RegisterBenchmark(("fps/open3d" + tag).c_str(), fps_open3d, n)->Unit(benchmark::kMillisecond);
#endif
  }
  benchmark::RegisterBenchmark("curvature_k30/ours/N=100000", curvature_ours, 100000, false)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("curvature_k30_kdtree/ours/N=100000", curvature_ours, 100000, true)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("kdtree_build/ours/N=100000", kdtree_build_ours, 100000)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("kdtree_knn10_x10000/ours/N=100000", kdtree_knn_ours, 100000)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("kdtree_nearest_x10000/ours/N=100000", kdtree_nearest_ours, 100000)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("kdtree_radius_x10000/ours/N=100000", kdtree_radius_ours, 100000)
      ->Unit(benchmark::kMillisecond);
#if defined(HEATPOSE_HAVE_NANOFLANN)
  for (const char* job : {"build", "nearest_x10000", "knn10_x10000", "radius_x10000"}) {
    const std::string name = std::string("kdtree_") + job + "/ours_vs_nanoflann/N=100000";
    void (*run)(benchmark::State&, Eigen::Index) = job[0] == 'b'   ? kdtree_build_paired
                                                   : job[0] == 'n' ? kdtree_nearest_paired
                                                   : job[0] == 'k' ? kdtree_knn_paired
                                                                   : kdtree_radius_paired;
    benchmark::RegisterBenchmark(name.c_str(), run, 100000)->Unit(benchmark::kMillisecond)->Iterations(15);
  }
#endif
  benchmark::RegisterBenchmark("diameter_surface/ours/N=100000", diameter_ours, 100000, false)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("diameter_sphere/ours/N=100000", diameter_ours, 100000, true)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("ply_read_binary_buffer/ours/1M_vertices", ply_read_ours, PlyFormat::BinaryLittleEndian)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("ply_read_ascii_buffer/ours/1M_vertices", ply_read_ours, PlyFormat::Ascii)
      ->Unit(benchmark::kMillisecond);
#if defined(HEATPOSE_HAVE_OPEN3D)
  benchmark::RegisterBenchmark("curvature_k30/open3d/N=100000", curvature_open3d, 100000)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("kdtree_build/open3d/N=100000", kdtree_build_open3d, 100000)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("kdtree_knn10_x10000/open3d/N=100000", kdtree_knn_open3d, 100000)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("ply_read_binary_file/ours/1M_vertices", ply_read_ours_file,
                               PlyFormat::BinaryLittleEndian)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("ply_read_binary_file/open3d/1M_vertices", ply_read_open3d,
                               PlyFormat::BinaryLittleEndian)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("ply_read_ascii_file/ours/1M_vertices", ply_read_ours_file, PlyFormat::Ascii)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("ply_read_ascii_file/open3d/1M_vertices", ply_read_open3d, PlyFormat::Ascii)
      ->Unit(benchmark::kMillisecond);
#endif
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  benchmark::Shutdown();
  return 0;
}
