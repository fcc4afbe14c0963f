// A whole application as one translation unit: what benchmarks/compile_cost.sh --application
// times at -O2 and -O3 (GCC and Clang, header-only and compiled mode). It is written as a new
// user would write one: every public entry point such a user calls, each result checked, for
// both Scalar = float and double (run_app<Scalar> is explicitly instantiated for both):
//   - mesh I/O: read_mesh, read_ply / read_obj (files and buffers), write_ply (file and buffer);
//     surface sampling, FPS and CPS (with distances / scores), point_curvature, point_diameter,
//     centroid, bounding_box;
//   - training targets: HeatmapCodec::encode, render_heatmaps, focal_heatmap_loss;
//   - decoding: HeatmapCodec::decode, decode_heatmaps (serial, and [N, K, H, W] on a
//     ThreadPool), decode_heatmaps_to_image, decoder_mismatch;
//   - estimate_pose: RGB (pinhole and OpenCvCamera lens), RGB-D (uint16 depth in mm), the
//     serial batch and the threaded batch (pipeline/parallel.hpp); the two stages
//     decode_image_keypoints (and to_image_keypoints) and pose_from_keypoints (RGB and RGB-D),
//     gate_pose;
//   - camera models: OpenCvCamera, FisheyeCamera (project, undistort, crop_camera);
//   - solvers: solve_pnp_ransac (pinhole and fisheye), epnp, p3p, p3p_bearings, refine_pose,
//     pose_covariance, kabsch, umeyama, solve_rigid_ransac;
//   - metrics: ObjectModel (ADD, ADD-S, ADD(-S), MSSD, MSPD, projection error), add_error,
//     adds_error, rotation/translation errors, cm_degree_correct, projection_error_2d,
//     symmetry_transformations, mssd_error, mspd_error, vsd_error, depth_to_distance,
//     overlapping_sphere_projections, cou_mask, cou_box, the BOP thresholds, accuracy,
//     recall_curve, average_recall, vocap_auc, AccuracyTable, the BOP results CSV (format and parse) and the
//     dataset-level BOP19 scoring (bop_select_estimates ... bop_recalls).
// Not included: view_from_dlpack (needs dlpack.h's DLTensor, an optional dependency) and
// heatpose/synth.hpp (test and study tools, not the library). The functions have external
// linkage, so nothing is optimised away; the file is only compiled, never run.
#include <heatpose/heatpose.hpp>
#include <heatpose/pipeline/parallel.hpp>  // not in the umbrella header

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

using namespace heatpose;

/// What the application is given: files, the camera, one frame's network output and depth.
template <typename Scalar>
struct AppInput {
  std::string model_path;          ///< "obj_000001.ply" (or .obj), millimetres
  std::string obj_path;            ///< another model, as Wavefront OBJ
  std::string keypoints_path;      ///< where the chosen keypoints are written (PLY)
  std::string results_path;        ///< an earlier run's BOP results CSV
  PinholeCamera<Scalar> camera;    ///< the image's intrinsics
  const Scalar* distortion;        ///< 5 OpenCV coefficients k1 k2 p1 p2 k3
  const Scalar* fisheye;           ///< 4 fisheye coefficients k1..k4
  int width, height;               ///< image size, px
  const float* network_output;     ///< [N, K, 64, 64] heatmaps of the N detections
  std::vector<Box<Scalar>> boxes;  ///< the N detection boxes (x, y, w, h), image px
  const std::uint16_t* depth_mm;   ///< [height, width] depth registered to the image, mm
  const float* rendered_est;       ///< [height, width] the model's depth rendered at the first estimate
  const float* rendered_gt;        ///< [height, width] and at the truth
  Pose<Scalar> truth;              ///< ground truth of the first detection
};

constexpr Eigen::Index kKeypoints = 50;
constexpr TensorIndex kMap = 64;

int fail(const Error& error) {
  std::fprintf(stderr, "%s: %s\n", to_string(error.code), error.message.c_str());
  return 1;
}

/// Once per object: the model, its keypoints (FPS and CPS), the scoring model.
template <typename Scalar>
struct ObjectData {
  using Matrix3X = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;
  Mesh<Scalar> mesh;
  Matrix3X keypoints_3d;
  std::vector<Pose<Scalar>> symmetries;
  std::optional<ObjectModel<Scalar>> model;
};

template <typename Scalar>
int prepare_object(const AppInput<Scalar>& in, ObjectData<Scalar>& object) {
  auto mesh = read_mesh<Scalar>(in.model_path);
  if (!mesh) return fail(mesh.error());
  object.mesh = std::move(*mesh);
  auto surface = sample_surface(object.mesh, 20000, {/*seed=*/1});
  if (!surface) return fail(surface.error());
  auto picks = farthest_point_sampling(surface->points, kKeypoints);
  if (!picks) return fail(picks.error());
  auto curvature = point_curvature(surface->points, 30);
  if (!curvature) return fail(curvature.error());
  CpsOptions cps;
  cps.mode = CpsMode::Separated;
  auto curved = curvature_point_sampling(surface->points, kKeypoints, cps);
  if (!curved) return fail(curved.error());
  auto spread = farthest_point_sampling_with_distances(surface->points, kKeypoints);
  if (!spread) return fail(spread.error());
  auto scored = curvature_point_sampling_with_scores(surface->points, kKeypoints, cps);
  if (!scored) return fail(scored.error());
  const BoundingBox<Scalar> extent = bounding_box(object.mesh.vertices);
  const Eigen::Matrix<Scalar, 3, 1> middle = centroid(object.mesh.vertices);
  std::printf("last FPS distance %g, first CPS score %g, size %g, centroid z %g\n",
              static_cast<double>(spread->selection_distances.back()), static_cast<double>(scored->scores.front()),
              static_cast<double>(extent.size().maxCoeff()), static_cast<double>(middle.z()));
  std::printf("max curvature %g, first CPS pick %ld\n", static_cast<double>(curvature->maxCoeff()),
              static_cast<long>(curved->front()));
  object.keypoints_3d.resize(3, kKeypoints);
  for (Eigen::Index k = 0; k < kKeypoints; ++k)
    object.keypoints_3d.col(k) = surface->points.col((*picks)[static_cast<std::size_t>(k)]);

  Mesh<Scalar> keypoint_cloud;  // the keypoints as a point cloud, to look at
  keypoint_cloud.vertices = object.keypoints_3d;
  if (Status s = write_ply(in.keypoints_path, keypoint_cloud, PlyFormat::Ascii); !s) return fail(s.error());
  // The format-specific readers, from files and from memory (a buffer written here).
  auto written = read_ply<Scalar>(in.keypoints_path);
  if (!written) return fail(written.error());
  auto buffer = write_ply_to_buffer(keypoint_cloud);
  if (!buffer) return fail(buffer.error());
  auto from_buffer = read_ply_from_buffer<Scalar>(buffer->data(), buffer->size(), "keypoints");
  if (!from_buffer) return fail(from_buffer.error());
  auto other = read_obj<Scalar>(in.obj_path);
  if (!other) return fail(other.error());
  const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  auto small = read_obj_from_buffer<Scalar>(triangle.data(), triangle.size(), "triangle");
  if (!small) return fail(small.error());

  // A continuous symmetry about z (a bowl-like object), as models_info.json would give it.
  auto symmetries = symmetry_transformations<Scalar>({}, {ContinuousSymmetry<Scalar>{}});
  if (!symmetries) return fail(symmetries.error());
  object.symmetries = *symmetries;
  ObjectModelOptions<Scalar> model_options;
  model_options.symmetries = object.symmetries;
  model_options.diameter = point_diameter(object.mesh.vertices);
  auto model = ObjectModel<Scalar>::create(object.mesh.vertices, model_options);
  if (!model) return fail(model.error());
  object.model.emplace(std::move(*model));
  return 0;
}

/// Training side: the Gaussian targets of the true keypoints in the first detection's crop.
template <typename Scalar>
int train_targets(const AppInput<Scalar>& in, const ObjectData<Scalar>& object, const HeatmapCodec<Scalar>& codec,
                  const CropTransform<Scalar>& crop, const TensorView<const float, 3>& prediction) {
  const Eigen::Matrix<Scalar, 2, Eigen::Dynamic> uv = in.camera.project(in.truth.apply(object.keypoints_3d));
  const Eigen::Matrix<Scalar, 2, Eigen::Dynamic> uv_crop = crop.image_to_crop(uv);
  std::vector<float> targets(static_cast<std::size_t>(kKeypoints * kMap * kMap));
  const TensorView<float, 3> target_view(targets.data(), {kKeypoints, kMap, kMap});
  if (Status s = codec.encode(uv_crop, target_view); !s) return fail(s.error());
  auto rendered = render_heatmaps(codec, uv_crop, target_view);
  if (!rendered) return fail(rendered.error());
  auto loss = focal_heatmap_loss(prediction, target_view);
  if (!loss) return fail(loss.error());
  std::printf("visibility %g, focal loss %g\n", static_cast<double>(rendered->front().visibility), *loss);
  return 0;
}

/// One frame: decoding, every estimate_pose form, the stages, the solvers and the lenses.
template <typename Scalar>
int estimate(const AppInput<Scalar>& in, const ObjectData<Scalar>& object, const HeatmapCodec<Scalar>& codec,
             std::vector<PipelineResult<Scalar>>& results) {
  const auto detections = static_cast<TensorIndex>(in.boxes.size());
  if (detections == 0) return 1;
  const TensorView<const float, 4> batch = nchw_view(in.network_output, detections, kKeypoints, kMap, kMap);
  const TensorView<const float, 3> maps = batch[0];
  const TensorView<const std::uint16_t, 2> depth(in.depth_mm, {in.height, in.width});
  const auto& kp3d = object.keypoints_3d;

  std::vector<CropTransform<Scalar>> crops;
  for (const Box<Scalar>& box : in.boxes) {
    auto crop = CropTransform<Scalar>::from_box(box);
    if (!crop) return fail(crop.error());
    crops.push_back(*crop);
  }
  if (int rc = train_targets(in, object, codec, crops[0], maps); rc != 0) return rc;

  // Decoding alone: crop px, image px, another refinement, the whole batch on a pool.
  auto decoded = codec.decode(maps);
  if (!decoded) return fail(decoded.error());
  auto in_image = decode_heatmaps_to_image(codec, maps, crops[0]);
  if (!in_image) return fail(in_image.error());
  DecodeOptions<Scalar> argmax = codec.decoding;
  argmax.refinement = Refinement::Argmax;
  auto peaks = decode_heatmaps(codec.grid(), maps, argmax);
  if (!peaks) return fail(peaks.error());
  std::printf("argmax: %s\n", to_string(decoder_mismatch(codec, Refinement::Argmax)));
  ThreadPool pool(2);
  ParallelOptions parallel;
  parallel.pool = &pool;
  std::vector<DecodedKeypoint<Scalar>> all(static_cast<std::size_t>(detections * kKeypoints));
  if (Status s = decode_heatmaps(codec.grid(), batch, codec.decoding, all.data(), parallel); !s) return fail(s.error());

  // estimate_pose: one detection at a time with a workspace, the batch, the batch on threads.
  PipelineOptions<Scalar> options;
  options.codec = codec;
  PipelineWorkspace<Scalar> workspace;
  for (TensorIndex n = 0; n < detections; ++n) {
    PipelineResult<Scalar> est =
        estimate_pose(batch[n], crops[static_cast<std::size_t>(n)], in.camera, kp3d, options, workspace);
    if (!est) fail(est.error());  // a detection without a pose is scored as a miss
    results.push_back(std::move(est));
  }
  const std::vector<PipelineResult<Scalar>> serial = estimate_pose(batch, crops, in.camera, kp3d, options);
  const std::vector<PipelineResult<Scalar>> threaded = estimate_pose(batch, crops, in.camera, kp3d, options, parallel);
  if (serial.size() != threaded.size()) return 1;

  // RGB-D: the depth map in mm, as the sensor gives it.
  DepthOptions<Scalar> depth_options;
  depth_options.depth_window = 2;
  PipelineResult<Scalar> rgbd = estimate_pose(maps, crops[0], in.camera, kp3d, depth, options, depth_options);
  if (!rgbd) return fail(rgbd.error());

  // The two stages by hand, RGB and RGB-D, and the gate on a pose from elsewhere.
  std::vector<DecodedKeypoint<Scalar>> decoded_image;
  ImageKeypoints<Scalar> keypoints;
  if (Status s = decode_image_keypoints(codec, maps, crops[0], options.min_keypoint_score,
                                        options.border_variance_scale, decoded_image, keypoints);
      !s)
    return fail(s.error());
  ImageKeypoints<Scalar> again;  // the same keypoints from the decoded ones
  to_image_keypoints(decoded_image.data(), static_cast<Eigen::Index>(decoded_image.size()),
                     options.border_variance_scale, again);
  KeypointPoseOptions<Scalar> pose_options;
  const KeypointPoseResult<Scalar> own = pose_from_keypoints(keypoints, in.camera, kp3d, pose_options);
  if (!own) return fail(own.error());
  RgbdWorkspace<Scalar> rgbd_workspace;
  const KeypointPoseResult<Scalar> own_rgbd =
      pose_from_keypoints(keypoints, in.camera, kp3d, depth, pose_options, depth_options, rgbd_workspace);
  if (!own_rgbd) return fail(own_rgbd.error());
  const GateReport<Scalar> verdict =
      gate_pose(rgbd.pose, kp3d, rgbd.inliers, rgbd.num_used, in.camera, PoseGateOptions<Scalar>{});
  if (!verdict) std::puts(verdict.message("gate_pose", rgbd.num_inliers, rgbd.num_used).c_str());

  // A real lens: the pipeline on the raw (distorted) image, and its camera model alone.
  const OpenCvCamera<Scalar> lens(in.camera, in.distortion, 5);
  if (Status s = lens.validate(); !s) return fail(s.error());
  PipelineResult<Scalar> distorted = estimate_pose(maps, crops[0], lens, kp3d, options);
  if (!distorted) return fail(distorted.error());
  const Eigen::Matrix<Scalar, 2, Eigen::Dynamic> uv_lens = lens.project(in.truth.apply(kp3d));
  auto rays = lens.undistort(uv_lens);
  if (!rays) return fail(rays.error());
  const OpenCvCamera<Scalar> in_crop = crops[0].crop_camera(lens);
  const FisheyeCamera<Scalar> fisheye(in.camera, in.fisheye, 4);
  if (Status s = fisheye.validate(); !s) return fail(s.error());
  const Eigen::Matrix<Scalar, 2, Eigen::Dynamic> uv_fisheye = fisheye.project(in.truth.apply(kp3d));
  const PnpRansacResult<Scalar> fisheye_pose = solve_pnp_ransac(kp3d, uv_fisheye, fisheye);
  if (!fisheye_pose) return fail(fisheye_pose.error());
  std::printf("lens max radius %g, crop fx %g, fisheye inliers %d\n", lens.max_radius(),
              static_cast<double>(in_crop.pinhole().fx), fisheye_pose.num_inliers);

  // The solvers on the decoded keypoints in image px.
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> uv(2, kKeypoints);
  for (Eigen::Index k = 0; k < kKeypoints; ++k) uv.col(k) = (*in_image)[static_cast<std::size_t>(k)].xy;
  const PnpRansacResult<Scalar> ransac = solve_pnp_ransac(kp3d, uv, in.camera);
  if (!ransac) return fail(ransac.error());
  auto initial = epnp(kp3d, uv, in.camera);
  if (!initial) return fail(initial.error());
  const Eigen::Matrix<Scalar, 3, 3> three_3d = kp3d.leftCols(3);
  const Eigen::Matrix<Scalar, 2, 3> three_uv = uv.leftCols(3);
  const P3pSolutions<Scalar> p3p_poses = p3p(three_3d, three_uv, in.camera);
  const Eigen::Matrix<Scalar, 3, 3> bearings = in.truth.apply(three_3d).colwise().normalized();
  const P3pSolutions<Scalar> p3p_rays = p3p_bearings<Scalar>(three_3d, bearings);
  auto refined = refine_pose(kp3d, uv, in.camera, *initial);
  if (!refined) return fail(refined.error());
  auto covariance = pose_covariance(kp3d, uv, in.camera, refined->pose);
  if (!covariance) return fail(covariance.error());
  const PoseStdDev<Scalar> std_dev = pose_std_dev(*covariance);
  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> in_camera = in.truth.apply(kp3d);
  auto rigid = heatpose::kabsch(kp3d, in_camera);
  if (!rigid) return fail(rigid.error());
  auto similarity = heatpose::umeyama(kp3d, in_camera);
  if (!similarity) return fail(similarity.error());
  const RigidRansacResult<Scalar> rigid_ransac = solve_rigid_ransac(kp3d, in_camera);
  if (!rigid_ransac) return fail(rigid_ransac.error());
  std::printf("p3p %d / %d poses, rotation std %g deg, scale %g, rigid inliers %d\n", p3p_poses.size(), p3p_rays.size(),
              static_cast<double>(std_dev.rotation_deg.maxCoeff()), static_cast<double>(similarity->scale),
              rigid_ransac.num_inliers);
  return 0;
}

/// Scoring: per-pose errors, recalls, the LINEMOD table and BOP19.
template <typename Scalar>
int score(const AppInput<Scalar>& in, const ObjectData<Scalar>& object,
          const std::vector<PipelineResult<Scalar>>& results) {
  const ObjectModel<Scalar>& model = *object.model;
  const Pose<Scalar>& truth = in.truth;
  const Pose<Scalar>& est = results.front().pose;
  const Scalar inf = std::numeric_limits<Scalar>::infinity();

  std::vector<Scalar> adds_errors, mssd_errors, mspd_errors;
  AccuracyTable table;
  table.set_name(1, "ape");
  table.set_metric(1, model.symmetric() ? "ADD-S" : "ADD");
  for (const PipelineResult<Scalar>& r : results) {
    const Scalar e = r ? model.add_or_adds(r.pose, truth).value_or(inf) : inf;
    table.add(1, static_cast<double>(e), static_cast<double>(model.threshold(Scalar(0.1))));
    adds_errors.push_back(r ? model.adds(r.pose, truth).value_or(inf) : inf);
    mssd_errors.push_back(r ? model.mssd(r.pose, truth).value_or(inf) : inf);
    mspd_errors.push_back(r ? model.mspd(r.pose, truth, in.camera).value_or(inf) : inf);
  }
  std::puts(table.to_markdown("ADD(-S) < 0.1d").c_str());

  auto add = model.add(est, truth);
  if (!add) return fail(add.error());
  auto proj = model.projection_error(est, truth, in.camera);
  if (!proj) return fail(proj.error());
  auto add_kp = add_error(object.keypoints_3d, est, truth);  // the HeatNet authors' ADD
  if (!add_kp) return fail(add_kp.error());
  auto adds_kp = adds_error(object.keypoints_3d, est, truth);
  if (!adds_kp) return fail(adds_kp.error());
  auto proj_free = projection_error_2d(object.mesh.vertices, est, truth, in.camera);
  if (!proj_free) return fail(proj_free.error());
  auto mssd = mssd_error(object.mesh.vertices, est, truth, object.symmetries);
  if (!mssd) return fail(mssd.error());
  auto mspd = mspd_error(object.mesh.vertices, est, truth, in.camera, object.symmetries);
  if (!mspd) return fail(mspd.error());
  std::printf("ADD %g, ADD(kp) %g, ADD-S(kp) %g, proj %g / %g px, MSSD %g, MSPD %g, %g deg, %g mm, 5cm5deg %d\n",
              static_cast<double>(*add), static_cast<double>(*add_kp), static_cast<double>(*adds_kp),
              static_cast<double>(*proj), static_cast<double>(*proj_free), static_cast<double>(*mssd),
              static_cast<double>(*mspd), static_cast<double>(rotation_error_deg(est, truth)),
              static_cast<double>(translation_error(est, truth)), cm_degree_correct(est, truth) ? 1 : 0);

  // VSD on the caller's renders of the model at the two poses.
  const TensorView<const std::uint16_t, 2> depth_test(in.depth_mm, {in.height, in.width});
  const TensorView<const float, 2> depth_est(in.rendered_est, {in.height, in.width});
  const TensorView<const float, 2> depth_gt(in.rendered_gt, {in.height, in.width});
  const double diameter = static_cast<double>(model.diameter());
  std::vector<double> vsd(10, 1.0);
  if (overlapping_sphere_projections(diameter / 2, est.t, truth.t)) {
    auto e = vsd_error(depth_test, depth_est, depth_gt, in.camera, diameter);
    if (!e) return fail(e.error());
    vsd = *e;
  }
  std::vector<double> distance;
  if (Status s = depth_to_distance(depth_test, in.camera, distance); !s) return fail(s.error());
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> mask_est(in.height, in.width), mask_gt(in.height, in.width);
  for (int r = 0; r < in.height; ++r)
    for (int c = 0; c < in.width; ++c) {
      mask_est(r, c) = depth_est(r, c) > 0;
      mask_gt(r, c) = depth_gt(r, c) > 0;
    }
  auto cou = cou_mask(mask_est, mask_gt);
  if (!cou) return fail(cou.error());
  std::printf("VSD(0.05) %g, cou %g / %g\n", vsd.front(), *cou,
              static_cast<double>(cou_box(in.boxes.front(), in.boxes.back())));

  // Recalls: one object's BOP19 ARs, accuracy, recall curve and the ADD-S AUC.
  auto ar_mssd = average_recall(mssd_errors, bop_mssd_thresholds(model.diameter()));
  if (!ar_mssd) return fail(ar_mssd.error());
  auto ar_mspd = average_recall(mspd_errors, bop_mspd_thresholds(static_cast<Scalar>(in.width)));
  if (!ar_mspd) return fail(ar_mspd.error());
  auto acc = accuracy(adds_errors, model.threshold(Scalar(0.1)));
  if (!acc) return fail(acc.error());
  auto curve = recall_curve(adds_errors, linear_thresholds(Scalar(0), Scalar(100), 11));
  if (!curve) return fail(curve.error());
  auto auc = vocap_auc(adds_errors, Scalar(100));
  if (!auc) return fail(auc.error());
  std::printf("AR_MSSD %g, AR_MSPD %g, accuracy %g, recall@100 %g, AUC %g\n", *ar_mssd, *ar_mspd, *acc,
              curve->back().recall, *auc);

  // BOP19 over a results file: read, select, match, recall; write ours.
  auto previous = read_bop_results_csv<Scalar>(in.results_path);
  if (!previous) return fail(previous.error());
  std::vector<BopEstimate<Scalar>> estimates = *previous;
  for (const PipelineResult<Scalar>& r : results) {
    BopEstimate<Scalar> e;
    e.scene_id = 1;
    e.obj_id = 1;
    e.score = r.quality;
    e.pose = r.pose;
    e.time = static_cast<Scalar>(r.timings.total_us * 1e-6);
    estimates.push_back(e);
  }
  const std::vector<BopTarget> targets{{1, 0, 1, 1}};
  BopGroundTruths ground_truths;
  ground_truths[{1, 0}] = {BopGroundTruth{1, 0.9}};
  const std::vector<bool> valid = bop_valid_ground_truths(ground_truths[{1, 0}], {{1, 1}}, -1);
  std::vector<BopErrorRecord> records;
  const std::vector<int> symmetric = bop_symmetric_object_ids("lm");
  const double width_scale = 640.0 / bop_test_image_width("lm");
  for (const auto& [index, est_id] : bop_select_estimates(targets, estimates)) {
    const BopEstimate<Scalar>& e = estimates[index];
    BopErrorRecord record;
    record.scene_id = e.scene_id;
    record.im_id = e.im_id;
    record.obj_id = e.obj_id;
    record.est_id = est_id;
    record.score = static_cast<double>(e.score);
    const auto mspd_e = model.mspd(e.pose, truth, in.camera);
    record.errors.push_back({0, {mspd_e ? static_cast<double>(*mspd_e) * width_scale : 1e300}});
    records.push_back(std::move(record));
  }
  auto assigned = bop_assign(targets, ground_truths, records, std::numeric_limits<double>::infinity());
  if (!assigned) return fail(assigned.error());
  auto recalls = bop_recalls(targets, ground_truths, records, bop19_mspd_thresholds(), 1);
  if (!recalls) return fail(recalls.error());
  const double ar_vsd = numpy_mean(vsd), ar_mssd_bop = numpy_mean(bop19_correct_thresholds());
  std::printf("BOP19 AR_MSPD %g over %d targets (%zu valid, %zu symmetric), %g %g\n", recalls->average_recall,
              recalls->num_targets, valid.size(), symmetric.size(), ar_vsd, ar_mssd_bop);
  const std::string csv = format_bop_results_csv(estimates);
  auto parsed = parse_bop_results_csv<Scalar>(csv, "ours");
  if (!parsed || parsed->size() != estimates.size()) return 1;
  std::puts(csv.c_str());
  return 0;
}

/// The application: prepare the object, estimate the frame's poses, score them.
template <typename Scalar>
int run_app(const AppInput<Scalar>& in) {
  std::printf("heatpose %s\n", version_string());
  if (Status s = in.camera.validate(); !s) return fail(s.error());
  auto check = Pose<Scalar>::from_matrix(in.truth.matrix());  // a pose read as a 4x4 matrix
  if (!check) return fail(check.error());
  ObjectData<Scalar> object;
  if (int rc = prepare_object(in, object); rc != 0) return rc;
  HeatmapCodec<Scalar> codec;  // 256 px crops, 64 px maps, sigma 2, DARK
  codec.target.peak_on_pixel = false;
  if (Status s = codec.validate(); !s) return fail(s.error());
  std::vector<PipelineResult<Scalar>> results;
  if (int rc = estimate(in, object, codec, results); rc != 0) return rc;
  return score(in, object, results);
}

template int run_app<float>(const AppInput<float>&);
template int run_app<double>(const AppInput<double>&);
