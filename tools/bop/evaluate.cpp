// heatpose-bop's evaluation (evaluate.hpp), stage by stage: read the dataset and the
// estimates, build the object models, find MSPD's image width, compute the errors of the kept
// estimates (MSSD, MSPD, ADD(-S), VSD), then print the pooled ARs, the per-object table and
// write the recall curve. python/heatpose/bop.py follows the same stages: keep them in step.
#include "bop/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <system_error>
#include <tuple>
#include <utility>
#include <vector>

#include "bop/dataset.hpp"
#include "common/args.hpp"
#include "common/svg_plot.hpp"
#include "heatpose/io/mesh.hpp"
#include "heatpose/metrics/bop.hpp"
#include "heatpose/metrics/bop_evaluation.hpp"
#include "heatpose/metrics/bop_results.hpp"
#include "heatpose/metrics/errors.hpp"
#include "heatpose/metrics/object_model.hpp"
#include "heatpose/metrics/recall.hpp"
#include "heatpose/metrics/vsd.hpp"
#include "heatpose/synth/render.hpp"

namespace heatpose_tools::bop {

namespace fs = std::filesystem;
using heatpose::BopErrorRecord;
using heatpose::BopTarget;
using heatpose::Error;
using heatpose::ErrorCode;
using heatpose::Expected;
using heatpose::PoseD;
using heatpose_examples::Series;

namespace {

const double kInf = std::numeric_limits<double>::infinity();

Error failure(std::string message) { return Error{ErrorCode::InvalidArgument, std::move(message)}; }

// ---- Stage 1: the dataset and the estimates

struct Inputs {
  fs::path models_dir;
  std::map<int, ObjectInfo> info;
  std::vector<heatpose::BopEstimate<double>> estimates;
  GroundTruth truth;
  std::vector<BopTarget> targets;
  bool have_targets = false;  // test_targets_bop19.json exists (else every instance is a target)
};

/// Models from models_eval/ as bop_toolkit scores (models/ if a dataset has no models_eval/);
/// ground truth, cameras, visibility; targets from test_targets_bop19.json, else every
/// instance; each target checked against the ground truth and models_info.json.
Expected<Inputs> read_inputs(const fs::path& dataset, const std::string& results_path, const fs::path& split_dir) {
  Inputs in;
  std::error_code ec;
  in.models_dir = fs::exists(dataset / "models_eval", ec) ? dataset / "models_eval" : dataset / "models";
  auto info = read_models_info((in.models_dir / "models_info.json").string());
  if (!info) return info.error();
  in.info = std::move(*info);
  auto estimates = read_results(results_path);
  if (!estimates) return estimates.error();
  in.estimates = std::move(*estimates);
  auto truth = read_ground_truth(split_dir);
  if (!truth) return truth.error();
  in.truth = std::move(*truth);
  const fs::path targets_path = dataset / "test_targets_bop19.json";
  in.have_targets = fs::exists(targets_path, ec);
  if (in.have_targets) {
    auto targets = read_targets(targets_path);
    if (!targets) return targets.error();
    in.targets = std::move(*targets);
  } else {
    in.targets = every_instance(in.truth);
  }
  for (const BopTarget& t : in.targets) {
    if (!in.truth.images.count({t.scene_id, t.im_id}))
      return failure("target scene " + std::to_string(t.scene_id) + " image " + std::to_string(t.im_id) +
                     " has no ground truth");
    if (!in.info.count(t.obj_id))
      return failure("target object " + std::to_string(t.obj_id) + " is not in models_info.json");
  }
  return in;
}

/// The objects scored with ADD-S (in the ADD(-S) column) and where the list came from:
/// --symmetric, else bop_toolkit's list for the dataset.
struct SymmetricObjects {
  std::vector<int> ids;
  std::string source;
};

SymmetricObjects symmetric_objects(const Options& opt) {
  SymmetricObjects s{heatpose::bop_symmetric_object_ids(opt.dataset_name),
                     "bop_toolkit's list for '" + opt.dataset_name + "'"};
  if (opt.symmetric_given) {
    s.ids = opt.symmetric;
    s.source = "--symmetric";
  } else if (heatpose::bop_test_image_width(opt.dataset_name) == 0) {
    s.source = "none: '" + opt.dataset_name + "' is not a known BOP dataset (pass --symmetric)";
  }
  return s;
}

// ---- Stage 2: the object models

struct Models {
  std::map<int, heatpose::ObjectModelD> models;  // with their symmetries (MSSD, MSPD) and ADD / ADD-S
  std::map<int, heatpose::MeshD> meshes;         // rendered for VSD
};

Expected<Models> load_models(const fs::path& models_dir, const std::map<int, ObjectInfo>& info,
                             const std::vector<int>& symmetric_ids) {
  Models out;
  for (const auto& [id, obj] : info) {
    char name[32];
    std::snprintf(name, sizeof name, "obj_%06d.ply", id);
    auto mesh = heatpose::read_mesh<double>((models_dir / name).string());
    if (!mesh) return mesh.error();
    auto syms = heatpose::symmetry_transformations<double>(obj.discrete, obj.continuous);
    if (!syms) return failure("models_info.json, object " + std::to_string(id) + ": " + syms.error().message);
    heatpose::ObjectModelOptions<double> options;
    options.symmetric = std::find(symmetric_ids.begin(), symmetric_ids.end(), id) != symmetric_ids.end();
    options.diameter = obj.diameter;  // models_info's diameter, as bop_toolkit normalises by
    options.symmetries = std::move(*syms);
    auto model = heatpose::ObjectModelD::create(mesh->vertices, options);
    if (!model) return failure(std::string(name) + ": " + model.error().message);
    out.models.emplace(id, std::move(*model));
    out.meshes.emplace(id, std::move(*mesh));
  }
  return out;
}

// ---- Stage 3: MSPD's image width

struct ImageWidth {
  int px = 0;
  std::string source;
};

/// --image-width, else the dataset's test width (bop_toolkit's table), else the width of the
/// first depth image (in scene, image order; its header only, so --no-vsd scores MSPD alike),
/// else an error asking for --image-width.
Expected<ImageWidth> mspd_width(const Options& opt, const fs::path& split_dir, const GroundTruth& truth) {
  ImageWidth width{opt.image_width > 0 ? opt.image_width : heatpose::bop_test_image_width(opt.dataset_name),
                   opt.image_width > 0 ? "--image-width" : "bop_toolkit's table"};
  if (width.px != 0) return width;
  if (have_depth_png()) {
    for (const auto& [key, unused] : truth.images) {
      (void)unused;
      const fs::path path = depth_image_path(split_dir, key.first, key.second);
      std::error_code ec;
      if (!fs::exists(path, ec)) continue;
      auto px = depth_png_width(path.string());
      if (!px) return px.error();
      width = {*px, "the depth images"};
      break;
    }
  }
  const char* why = have_depth_png() ? "has no depth images" : "cannot be read here (built without libpng, libpng-dev)";
  if (width.px == 0)
    return failure("MSPD needs the test image width: '" + opt.dataset_name + "' is not in bop_toolkit's table and " +
                   split_dir.string() + " " + why + "; pass --image-width N");
  return width;
}

// ---- Stage 4: the errors of the kept estimates

/// VSD's depth images: the test depth of the image being scored (targets come image by
/// image, so keeping the last one read reads each depth image once) and each ground truth
/// rendered once, whatever the number of estimates scored against it.
class VsdScorer {
 public:
  VsdScorer(const std::map<int, heatpose::MeshD>& meshes, const heatpose::VsdOptions& options)
      : meshes_(meshes), options_(options) {}

  bool is_current(int scene_id, int im_id) const { return image_ == std::make_pair(scene_id, im_id); }
  bool has_depth() const { return !depth_.depth.empty(); }

  /// Makes `path` the current test depth, of (scene_id, im_id); false when there is no such file.
  Expected<bool> load(int scene_id, int im_id, const fs::path& path, double depth_scale) {
    image_ = {scene_id, im_id};
    depth_ = DepthImage();
    std::error_code ec;
    if (!fs::exists(path, ec)) return false;
    auto depth = read_depth_png(path.string(), depth_scale);
    if (!depth) return depth.error();
    depth_ = std::move(*depth);
    return true;
  }

  /// VSD (one value per tau) of the estimate against ground truth `gt_id` of the current image;
  /// 1 for every tau when their spheres' projections do not overlap (bop_toolkit's shortcut).
  Expected<std::vector<double>> errors(const heatpose::BopEstimate<double>& e, const GtInstance& gt, int gt_id,
                                       const ImageData& im, const heatpose::ObjectModelD& m) {
    std::vector<double> values(options_.taus.size(), 1.0);
    if (!heatpose::overlapping_sphere_projections(0.5 * m.diameter(), e.pose.t, gt.pose.t)) return values;
    heatpose::synth::RasterOptions<double> raster;
    raster.width = depth_.width, raster.height = depth_.height;
    const heatpose::MeshD& mesh = meshes_.at(e.obj_id);
    const heatpose::PinholeCameraD render_camera = bop_render_camera(im.camera);  // bop_toolkit's pixel centres
    const auto est_view = heatpose::synth::render_mesh(mesh, e.pose, render_camera, raster);
    auto cached = gt_renders_.find({e.scene_id, e.im_id, gt_id});
    if (cached == gt_renders_.end()) {
      auto view = heatpose::synth::render_mesh(mesh, gt.pose, render_camera, raster);
      if (!view) return failure("rendering object " + std::to_string(e.obj_id) + " failed");
      cached = gt_renders_.emplace(std::make_tuple(e.scene_id, e.im_id, gt_id), std::move(view->depth)).first;
    }
    if (!est_view) return failure("rendering object " + std::to_string(e.obj_id) + " failed");
    const heatpose::TensorView<const float, 2> test_view(depth_.depth.data(), {depth_.height, depth_.width});
    const heatpose::TensorView<const float, 2> gt_depth(cached->second.data(), {depth_.height, depth_.width});
    return heatpose::vsd_error(test_view, est_view->depth_view(), gt_depth, im.camera, m.diameter(), options_);
  }

 private:
  const std::map<int, heatpose::MeshD>& meshes_;
  const heatpose::VsdOptions& options_;
  std::pair<int, int> image_{-1, -1};
  DepthImage depth_;
  std::map<std::tuple<int, int, int>, std::vector<float>> gt_renders_;  // (scene, im, gt_id) -> depth
};

struct Errors {
  std::vector<BopErrorRecord> mssd, mspd, ad, vsd;  // mssd, mspd, ad: one record per kept estimate
  bool vsd_done = false;
  std::string vsd_note;  // why there is no VSD, or a caveat about it
};

/// Everything the report is computed from.
struct Run {
  Options opt;
  fs::path split_dir;
  heatpose::VsdOptions vsd_options;  // delta 15 mm (ITODD: 5), BOP19 taus
  Inputs in;
  SymmetricObjects symmetric;
  Models models;
  ImageWidth width;
  std::vector<std::pair<std::size_t, int>> kept;  // (index into in.estimates, est_id)
  Errors errors;
};

/// Errors of the kept estimates (the inst_count best of each target) against every ground
/// truth of their object in the image; MSPD scaled by 640 / the image width.
Expected<Errors> score_estimates(const Run& run) {
  Errors out;
  out.vsd_done = run.opt.vsd;
  out.vsd_note = run.opt.vsd ? "" : "--no-vsd";
  if (!have_depth_png()) {
    if (out.vsd_done) out.vsd_note = "built without libpng (libpng-dev): no depth images, no VSD";
    out.vsd_done = false;
  }
  if (out.vsd_done && run.opt.dataset_name == "itodd") out.vsd_note = "ITODD's delta is 5 mm; this run used 15 mm";
  VsdScorer vsd(run.models.meshes, run.vsd_options);
  for (const auto& [index, est_id] : run.kept) {
    const heatpose::BopEstimate<double>& e = run.in.estimates[index];
    const ImageData& im = run.in.truth.images.at({e.scene_id, e.im_id});
    const heatpose::ObjectModelD& m = run.models.models.at(e.obj_id);
    BopErrorRecord base;
    base.scene_id = e.scene_id, base.im_id = e.im_id, base.obj_id = e.obj_id, base.est_id = est_id,
    base.score = e.score;
    BopErrorRecord r_mssd = base, r_mspd = base, r_ad = base, r_vsd = base;
    if (out.vsd_done && !vsd.is_current(e.scene_id, e.im_id)) {
      const fs::path path = depth_image_path(run.split_dir, e.scene_id, e.im_id);
      const auto loaded = vsd.load(e.scene_id, e.im_id, path, im.depth_scale);
      if (!loaded) return loaded.error();
      if (!*loaded) out.vsd_done = false, out.vsd_note = "no depth image " + path.string() + ": no VSD";
    }
    for (std::size_t g = 0; g < im.gts.size(); ++g) {
      const GtInstance& gt = im.gts[g];
      if (gt.obj_id != e.obj_id) continue;
      const int gt_id = static_cast<int>(g);
      const bool near = (e.pose.t - gt.pose.t).norm() < m.diameter();  // eval_calc_errors' sphere test
      r_mssd.errors.push_back({gt_id, {near ? m.mssd(e.pose, gt.pose).value_or(kInf) / m.diameter() : kInf}});
      r_mspd.errors.push_back({gt_id, {m.mspd(e.pose, gt.pose, im.camera).value_or(kInf)}});  // scaled below
      r_ad.errors.push_back({gt_id, {near ? m.add_or_adds(e.pose, gt.pose).value_or(kInf) / m.diameter() : kInf}});
      if (out.vsd_done && vsd.has_depth()) {
        auto values = vsd.errors(e, gt, gt_id, im, m);
        if (!values) return values.error();
        r_vsd.errors.push_back({gt_id, std::move(*values)});
      }
    }
    out.mssd.push_back(std::move(r_mssd)), out.mspd.push_back(std::move(r_mspd)), out.ad.push_back(std::move(r_ad));
    if (out.vsd_done) out.vsd.push_back(std::move(r_vsd));
  }
  for (BopErrorRecord& r : out.mspd)
    for (auto& [gt_id, values] : r.errors) values[0] *= 640.0 / static_cast<double>(run.width.px);
  return out;
}

// ---- Stage 5: the report

Expected<heatpose::BopRecalls> recalls(const Run& run, const std::vector<BopTarget>& targets,
                                       const std::vector<BopErrorRecord>& records,
                                       const std::vector<double>& thresholds, int values) {
  return heatpose::bop_recalls(targets, run.in.truth.table, records, thresholds, values, run.opt.visib_gt_min);
}

int vsd_taus(const Run& run) { return static_cast<int>(run.vsd_options.taus.size()); }

/// The scores pooled over all targets, as bop_toolkit reports them.
heatpose::Status print_pooled(const Run& run) {
  const std::vector<double> correct = heatpose::bop19_correct_thresholds(), px = heatpose::bop19_mspd_thresholds();
  const Errors& err = run.errors;
  const auto all_mssd = recalls(run, run.in.targets, err.mssd, correct, 1);
  if (!all_mssd) return all_mssd.error();
  const auto all_mspd = recalls(run, run.in.targets, err.mspd, px, 1);
  if (!all_mspd) return all_mspd.error();
  std::printf("BOP19 evaluation (bop_toolkit's rules): %d ground-truth targets in %zu images, %zu estimates scored\n",
              all_mssd->num_targets, run.in.truth.images.size(), run.kept.size());
  std::printf("  models: %s; targets: %s; visib_gt_min %g%s\n", run.in.models_dir.string().c_str(),
              run.in.have_targets ? "test_targets_bop19.json" : "every instance (no test_targets_bop19.json)",
              run.opt.visib_gt_min, run.in.truth.have_gt_info ? "" : " (no scene_gt_info.json: visib_fract 1)");
  std::printf("  MSPD image width %d px (%s); ADD-S objects: %s\n\n", run.width.px, run.width.source.c_str(),
              run.symmetric.source.c_str());
  std::printf("| error | average recall |\n|---|---|\n");
  double ar_vsd = std::nan("");
  if (err.vsd_done) {
    const auto all_vsd = recalls(run, run.in.targets, err.vsd, correct, vsd_taus(run));
    if (!all_vsd) return all_vsd.error();
    ar_vsd = all_vsd->average_recall;
    std::printf("| AR_VSD (delta %.0f mm, 10 taus x 10 thresholds) | %.4f |\n", run.vsd_options.delta, ar_vsd);
  }
  std::printf("| AR_MSSD | %.4f |\n| AR_MSPD | %.4f |\n", all_mssd->average_recall, all_mspd->average_recall);
  if (err.vsd_done)
    std::printf("| **BOP19 AR** = mean(AR_VSD, AR_MSSD, AR_MSPD) | **%.4f** |\n",
                heatpose::numpy_mean({ar_vsd, all_mssd->average_recall, all_mspd->average_recall}));
  else
    std::printf("| BOP19 AR | not computed (%s) |\n", err.vsd_note.c_str());
  if (err.vsd_done && !err.vsd_note.empty()) std::printf("\nnote: %s\n", err.vsd_note.c_str());
  return {};
}

/// The name in the per-object table: models_info.json's "name", else LINEMOD's for lm / lmo,
/// else obj_000001 and so on.
std::string object_name(int id, const ObjectInfo& info, const std::string& dataset_name) {
  static const char* const linemod[] = {"ape",  "benchvise", "bowl", "cam",         "can",  "cat",  "cup",  "driller",
                                        "duck", "eggbox",    "glue", "holepuncher", "iron", "lamp", "phone"};
  std::string name = info.name;
  if (name.empty() && (dataset_name == "lm" || dataset_name == "lmo") && id >= 1 && id <= 15) name = linemod[id - 1];
  if (name.empty()) {
    char fallback[32];
    std::snprintf(fallback, sizeof fallback, "obj_%06d", id);
    name = fallback;
  }
  std::string cell;  // a "|" would split the Markdown cell
  for (char c : name) cell += c == '|' ? std::string("\\|") : std::string(1, c);
  return cell;
}

/// One object's errors under the one-to-one assignment, per assigned instance.
struct AssignedErrors {
  std::vector<double> adds_mm, proj, curve_errors;  // ADD-S (mm), best projection error (px), ADD(-S) (mm)
  std::size_t cm_deg = 0;                           // 5 cm 5 deg correct, with the symmetries
  double add_sum = 0;                               // of the finite ADD(-S)
  std::size_t add_count = 0;
};

/// `ad_obj[i]`'s estimate is in.estimates[estimate_of[i]] and its instance assigned[i] (< 0:
/// none). proj and 5 cm 5 deg take the best of the estimate turned by each of the object's
/// symmetry transformations S (estimate o S), as MSSD and MSPD do; for an object without
/// symmetries that is the estimate itself.
AssignedErrors assigned_errors(const Run& run, const heatpose::ObjectModelD& m,
                               const std::vector<BopErrorRecord>& ad_obj, const std::vector<std::size_t>& estimate_of,
                               const std::vector<int>& assigned) {
  const std::vector<PoseD> identity_only{PoseD()};  // ObjectModel: no symmetries = the identity
  const std::vector<PoseD>& syms = m.symmetries().empty() ? identity_only : m.symmetries();
  AssignedErrors out;
  for (std::size_t i = 0; i < ad_obj.size(); ++i) {
    const int g = assigned[i];
    if (g < 0) continue;
    const ImageData& im = run.in.truth.images.at({ad_obj[i].scene_id, ad_obj[i].im_id});
    const PoseD& truth = im.gts[static_cast<std::size_t>(g)].pose;
    const PoseD& pose = run.in.estimates[estimate_of[i]].pose;
    out.adds_mm.push_back(m.adds(pose, truth).value_or(kInf));
    out.curve_errors.push_back(m.add_or_adds(pose, truth).value_or(kInf));
    if (std::isfinite(out.curve_errors.back())) out.add_sum += out.curve_errors.back(), ++out.add_count;
    double best_proj = kInf;
    bool cm_deg_ok = false;
    for (const PoseD& s : syms) {
      const PoseD turned = pose * s;  // R' = R R_s, t' = R t_s + t
      best_proj = std::min(best_proj, m.projection_error(turned, truth, im.camera).value_or(kInf));
      cm_deg_ok = cm_deg_ok || heatpose::cm_degree_correct(turned, truth);
    }
    out.proj.push_back(best_proj);
    out.cm_deg += cm_deg_ok ? 1u : 0u;
  }
  return out;
}

/// Prints object `id`'s row: LINEMOD-style ADD(-S) < 0.1 d with BOP's matching, and the BOP
/// ARs; AUC, the mean ADD(-S), proj and 5 cm 5 deg on the one-to-one assignment (each estimate
/// to its closest free valid instance; an unassigned instance counts as wrong). Returns its
/// ADD(-S) recall curve.
Expected<Series> print_object_row(const Run& run, int id, const char* colour) {
  const std::vector<double> correct = heatpose::bop19_correct_thresholds(), px = heatpose::bop19_mspd_thresholds();
  std::vector<BopTarget> t_obj;
  for (const auto& t : run.in.targets)
    if (t.obj_id == id) t_obj.push_back(t);
  auto only = [&](const std::vector<BopErrorRecord>& all) {
    std::vector<BopErrorRecord> out;
    for (const auto& r : all)
      if (r.obj_id == id) out.push_back(r);
    return out;
  };
  const auto ad_obj = only(run.errors.ad);
  std::vector<std::size_t> ad_obj_estimate;  // index into in.estimates, parallel to ad_obj
  for (std::size_t i = 0; i < run.errors.ad.size(); ++i)
    if (run.errors.ad[i].obj_id == id) ad_obj_estimate.push_back(run.kept[i].first);
  const auto add_recall = recalls(run, t_obj, ad_obj, std::vector<double>{0.1}, 1);
  if (!add_recall) return add_recall.error();
  const heatpose::ObjectModelD& m = run.models.models.at(id);
  const auto assigned = heatpose::bop_assign(t_obj, run.in.truth.table, ad_obj, kInf, 0, 1, run.opt.visib_gt_min);
  if (!assigned) return assigned.error();
  AssignedErrors a = assigned_errors(run, m, ad_obj, ad_obj_estimate, *assigned);
  char mean_add[32] = "-";
  if (a.add_count > 0) std::snprintf(mean_add, sizeof mean_add, "%.1f", a.add_sum / static_cast<double>(a.add_count));
  const int n_targets = add_recall->num_targets;
  while (static_cast<int>(a.adds_mm.size()) < n_targets)
    a.adds_mm.push_back(kInf), a.proj.push_back(kInf), a.curve_errors.push_back(kInf);
  const double auc = n_targets > 0 ? *heatpose::vocap_auc(a.adds_mm, 100.0) : 0.0;
  const double proj_ok = n_targets > 0 ? *heatpose::accuracy(a.proj, heatpose::kProjectionThresholdPx) : 0.0;
  char vsd_cell[32] = "-";
  if (run.errors.vsd_done) {
    const auto vsd = recalls(run, t_obj, only(run.errors.vsd), correct, vsd_taus(run));
    if (!vsd) return vsd.error();
    std::snprintf(vsd_cell, sizeof vsd_cell, "%.3f", vsd->average_recall);
  }
  const auto mssd = recalls(run, t_obj, only(run.errors.mssd), correct, 1);
  if (!mssd) return mssd.error();
  const auto mspd = recalls(run, t_obj, only(run.errors.mspd), px, 1);
  if (!mspd) return mspd.error();
  const std::string name = object_name(id, run.in.info.at(id), run.opt.dataset_name);
  std::printf("| %d | %s | %s | %d | %.2f | %s | %.2f | %.2f | %.2f | %s | %.3f | %.3f |\n", id, name.c_str(),
              m.symmetric() ? "ADD-S" : "ADD", n_targets, 100 * add_recall->average_recall, mean_add, 100 * auc,
              100 * proj_ok, n_targets > 0 ? 100.0 * static_cast<double>(a.cm_deg) / n_targets : 0.0, vsd_cell,
              mssd->average_recall, mspd->average_recall);
  const std::vector<double> fractions = heatpose::linear_thresholds(0.0, 0.3, 61);
  std::vector<double> thresholds;
  for (double f : fractions) thresholds.push_back(f * m.diameter());
  const auto curve = heatpose::recall_curve(a.curve_errors, thresholds);
  Series line;
  line.label = std::to_string(id) + " " + name + (m.symmetric() ? " (ADD-S)" : " (ADD)");
  line.colour = colour;
  for (std::size_t k = 0; k < fractions.size() && curve; ++k) {
    line.x.push_back(fractions[k]);
    line.y.push_back((*curve)[k].recall);
  }
  return line;
}

/// The per-object table, one row per object with targets; their recall curves.
Expected<std::vector<Series>> print_objects(const Run& run) {
  std::printf(
      "\n| id | name | metric | targets | ADD(-S) < 0.1d (%%) | mean ADD(-S) (mm) | ADD-S AUC 0-100 mm (%%) "
      "| proj < 5 px, sym (%%) | 5cm 5deg, sym (%%) | AR_VSD [0, 1] | AR_MSSD [0, 1] | AR_MSPD [0, 1] |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};
  std::set<int> target_objects;
  for (const auto& t : run.in.targets) target_objects.insert(t.obj_id);
  std::vector<Series> series;
  for (const int id : target_objects) {
    auto line = print_object_row(run, id, colours[series.size() % 5]);
    if (!line) return line.error();
    series.push_back(std::move(*line));
  }
  std::printf("\nsym: minimum over the object's symmetry transformations (models_info.json), as BOP's MSSD/MSPD\n");
  return series;
}

heatpose::Status write_plot(const std::string& path, const std::vector<Series>& series) {
  heatpose_examples::PlotOptions o;
  o.title = "ADD(-S) recall vs threshold";
  o.x_label = "threshold (fraction of the diameter)";
  o.y_label = "recall";
  o.x_max = 0.3;
  const std::string plot = heatpose_examples::shown_path(path);
  if (!heatpose_examples::write_svg_plot(path, series, o)) return failure(plot + ": cannot write the plot");
  std::printf("\nrecall curve written to %s\n", plot.c_str());
  return {};
}

}  // namespace

int evaluate(const fs::path& dataset, const std::string& results_path, Options opt) {
  auto fail = [](const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.message.c_str());
    return 1;
  };
  Run run;
  if (opt.dataset_name.empty()) opt.dataset_name = dataset_name_of(dataset);
  run.opt = std::move(opt);
  run.split_dir = dataset / run.opt.split;
  auto in = read_inputs(dataset, results_path, run.split_dir);
  if (!in) return fail(in.error());
  run.in = std::move(*in);
  run.symmetric = symmetric_objects(run.opt);
  auto models = load_models(run.in.models_dir, run.in.info, run.symmetric.ids);
  if (!models) return fail(models.error());
  run.models = std::move(*models);
  auto width = mspd_width(run.opt, run.split_dir, run.in.truth);
  if (!width) return fail(width.error());
  run.width = std::move(*width);
  run.kept = heatpose::bop_select_estimates(run.in.targets, run.in.estimates);
  auto errors = score_estimates(run);
  if (!errors) return fail(errors.error());
  run.errors = std::move(*errors);
  if (heatpose::Status s = print_pooled(run); !s) return fail(s.error());
  const auto series = print_objects(run);
  if (!series) return fail(series.error());
  if (heatpose::Status s = write_plot(run.opt.plot, *series); !s) return fail(s.error());
  return 0;
}

}  // namespace heatpose_tools::bop
