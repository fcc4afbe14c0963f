// The pipeline's stages as public values: pose_from_keypoints on keypoints from any source,
// the validity gate on any pose, and each pose's covariance, checked against a numerical
// Jacobian and by Monte Carlo (the true pose's Mahalanobis distance must follow chi-square
// with 6 degrees of freedom), RGB and RGB-D.
#include <catch2/catch.hpp>

#include <heatpose/pipeline/estimate_pose.hpp>
#include <heatpose/pipeline/estimate_pose_rgbd.hpp>
#include <heatpose/synth/demo_setup.hpp>
#include <heatpose/synth/scene.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace heatpose;

namespace {

const synth::DemoSetup<double>& demo() {
  static const synth::DemoSetup<double> d = *synth::make_demo_setup<double>(20, 4000, 11);
  return d;
}

PoseD true_pose() { return PoseD::from_axis_angle(Eigen::Vector3d(0.4, -0.7, 0.3), Eigen::Vector3d(30, -20, 750)); }

/// A random symmetric positive-definite 2x2 covariance with standard deviations in [lo, hi].
Eigen::Matrix2d random_covariance(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(0, 1);
  const double a = u(rng) * 3.14159265358979, s1 = lo + (hi - lo) * u(rng), s2 = lo + (hi - lo) * u(rng);
  Eigen::Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r * Eigen::Vector2d(s1 * s1, s2 * s2).asDiagonal() * r.transpose();
}

/// e = (log(R_true R^T), t_true - t): the error in pose_covariance's parameterisation.
Eigen::Matrix<double, 6, 1> pose_error(const PoseD& truth, const PoseD& estimate) {
  const Eigen::AngleAxisd aa(truth.R * estimate.R.transpose());
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = aa.angle() * aa.axis();
  e.tail<3>() = truth.t - estimate.t;
  return e;
}

double mahalanobis2(const Eigen::Matrix<double, 6, 1>& e, const Eigen::Matrix<double, 6, 6>& covariance) {
  return e.dot(covariance.ldlt().solve(e));
}

constexpr double kChi2_6_95 = 12.5916;  // chi-square(6) 95% quantile

}  // namespace

TEST_CASE("pose_covariance equals the inverse normal equations of a numerical Jacobian", "[pipeline][covariance]") {
  const auto& d = demo();
  const PoseD pose = true_pose();
  std::mt19937_64 rng(3);
  const Eigen::Index n = d.keypoints.cols();
  Eigen::Matrix2Xd pixels(2, n);
  std::vector<Eigen::Matrix2d> information(static_cast<std::size_t>(n));
  std::vector<double> weights(static_cast<std::size_t>(n)), depth_weights(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector3d> depth_points(static_cast<std::size_t>(n));
  std::uniform_real_distribution<double> u(0.3, 1.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = pose.R * d.keypoints.col(i) + pose.t;
    pixels.col(i) = d.camera.project(p);
    information[static_cast<std::size_t>(i)] = random_covariance(rng, 0.5, 2.0).inverse();
    weights[static_cast<std::size_t>(i)] = u(rng);
    depth_points[static_cast<std::size_t>(i)] = p;
    depth_weights[static_cast<std::size_t>(i)] = i % 3 == 0 ? 0.0 : 1.0 / 9.0;
  }
  // Numerical Jacobians of the projection and of the range |p| w.r.t. xi = (w, dt):
  // R' = exp([w]x) R, t' = t + dt.
  auto perturbed = [&](const Eigen::Matrix<double, 6, 1>& xi) {
    const Eigen::Vector3d w = xi.head<3>();
    const Eigen::Matrix3d rot =
        w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
    return PoseD(rot * pose.R, pose.t + xi.tail<3>());
  };
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero(), m = h, h_depth = h;
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Matrix<double, 2, 6> j;
    Eigen::Matrix<double, 1, 6> jr;
    for (int a = 0; a < 6; ++a) {
      Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
      step(a) = 1e-6;
      const PoseD plus = perturbed(step), minus = perturbed(-step);
      const Eigen::Vector3d pp = plus.R * d.keypoints.col(i) + plus.t, pm = minus.R * d.keypoints.col(i) + minus.t;
      j.col(a) = (d.camera.project(pp) - d.camera.project(pm)) / 2e-6;
      jr(a) = (pp.norm() - pm.norm()) / 2e-6;
    }
    const double w = weights[static_cast<std::size_t>(i)];
    const Eigen::Matrix2d& l = information[static_cast<std::size_t>(i)];
    h += w * j.transpose() * l * j;
    m += w * w * j.transpose() * l * j;
    h_depth += depth_weights[static_cast<std::size_t>(i)] * jr.transpose() * jr;
  }
  // Information and weights: the sandwich H^-1 M H^-1.
  PointTermsD terms;
  terms.information = information.data();
  terms.weights = weights.data();
  const auto cov = pose_covariance(d.keypoints, pixels, d.camera, pose, terms);
  REQUIRE(cov);
  const Eigen::Matrix<double, 6, 6> expected = h.inverse() * m * h.inverse();
  CHECK((*cov - expected).cwiseAbs().maxCoeff() <= 1e-5 * expected.cwiseAbs().maxCoeff());
  // With range terms: H and M both gain the range information.
  terms.depth_points = depth_points.data();
  terms.depth_weights = depth_weights.data();
  const auto cov_d = pose_covariance(d.keypoints, pixels, d.camera, pose, terms);
  REQUIRE(cov_d);
  const Eigen::Matrix<double, 6, 6> hd = h + h_depth, md = m + h_depth;
  const Eigen::Matrix<double, 6, 6> expected_d = hd.inverse() * md * hd.inverse();
  CHECK((*cov_d - expected_d).cwiseAbs().maxCoeff() <= 1e-5 * expected_d.cwiseAbs().maxCoeff());
  CHECK(cov_d->trace() < cov->trace());  // depth only adds information
  // Errors: non-finite pose, fewer than three weighted points, mismatched sizes.
  CHECK_FALSE(pose_covariance(d.keypoints, pixels, d.camera, PoseD(Eigen::Matrix3d::Constant(NAN), pose.t)));
  std::vector<double> zero(static_cast<std::size_t>(n), 0.0);
  zero[0] = zero[1] = 1;
  PointTermsD two;
  two.weights = zero.data();
  const auto few = pose_covariance(d.keypoints, pixels, d.camera, pose, two);
  REQUIRE_FALSE(few);
  CHECK(few.error().code == ErrorCode::NoConsensus);
  CHECK_FALSE(pose_covariance(d.keypoints, pixels.leftCols(n - 1), d.camera, pose));
}

TEST_CASE("pose covariance: Monte Carlo coverage of the 95% ellipsoid, RGB", "[pipeline][covariance]") {
  const auto& d = demo();
  const PoseD truth = true_pose();
  std::mt19937_64 rng(11);
  const Eigen::Index k = d.keypoints.cols();
  ImageKeypointsD base;
  base.xy.resize(2, k);
  std::vector<Eigen::Matrix2d> cov(static_cast<std::size_t>(k)), chol(static_cast<std::size_t>(k));
  for (Eigen::Index i = 0; i < k; ++i) {
    base.xy.col(i) = d.camera.project(Eigen::Vector3d(truth.R * d.keypoints.col(i) + truth.t));
    cov[static_cast<std::size_t>(i)] = random_covariance(rng, 0.4, 2.0);
    chol[static_cast<std::size_t>(i)] = cov[static_cast<std::size_t>(i)].llt().matrixL();
    base.information.push_back(cov[static_cast<std::size_t>(i)].inverse());
  }
  KeypointPoseOptionsD options;
  options.pnp.threshold_px = 12;  // no noise draw is an outlier: the covariance is tested, not RANSAC
  // Nor the gate's competitor tests: each is an F test with a tail of ~1.6e-3 on Gaussian
  // noise (PoseGateOptions::competitor_f), so a true pose among 1000 noise draws can be
  // rejected (draw 474 of the stream Clang draws: the rescaled fit at s = 1.43). Counted below.
  KeypointPoseOptionsD ungated = options;
  ungated.gate.check_scale = ungated.gate.check_mirror = false;
  KeypointPoseWorkspaceD ws;
  std::normal_distribution<double> normal(0, 1);
  const int draws = 1000;
  int inside = 0, gate_rejections = 0;
  double mean_d2 = 0;
  for (int draw = 0; draw < draws; ++draw) {
    ImageKeypointsD kp = base;
    for (Eigen::Index i = 0; i < k; ++i) {
      const double ny = normal(rng);  // one draw per statement: the same stream with every compiler
      const double nx = normal(rng);  // (y first: GCC's order when both were one call's arguments)
      kp.xy.col(i) += chol[static_cast<std::size_t>(i)] * Eigen::Vector2d(nx, ny);
    }
    auto r = pose_from_keypoints(kp, d.camera, d.keypoints, options, ws);
    if (!r) {  // the gate checks a pose and leaves it as it is: only a rejected draw is solved again
      ++gate_rejections;
      r = pose_from_keypoints(kp, d.camera, d.keypoints, ungated, ws);
    }
    INFO("draw " << draw << ": " << (r ? std::string("ok") : r.error().message));
    REQUIRE(r);
    const double d2 = mahalanobis2(pose_error(truth, r.pose), r.covariance);
    inside += d2 < kChi2_6_95 ? 1 : 0;
    mean_d2 += d2 / draws;
  }
  const double coverage = static_cast<double>(inside) / draws;
  INFO("coverage " << coverage << ", mean d^2 " << mean_d2 << " (chi-square(6): 0.95, 6); " << gate_rejections << " of "
                   << draws << " true poses rejected by the gate's competitor tests");
  CHECK(gate_rejections <= 5);  // two F tests with tails of ~1.6e-3: ~3 expected at most, P(> 5) < 0.1
  CHECK(coverage >= 0.93);
  CHECK(coverage <= 0.97);
  CHECK(mean_d2 > 5.4);
  CHECK(mean_d2 < 6.6);
}

TEST_CASE("pose covariance: Monte Carlo coverage of the 95% ellipsoid, RGB-D", "[pipeline][covariance][rgbd]") {
  const auto& d = demo();
  const PoseD truth = true_pose();
  std::mt19937_64 rng(12);
  // Keypoints whose projections are at least 26 px apart, so that each owns a depth patch.
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < d.keypoints.cols(); ++i) {
    const Eigen::Vector2d uv = d.camera.project(Eigen::Vector3d(truth.R * d.keypoints.col(i) + truth.t));
    bool apart = true;
    for (const Eigen::Index j : keep)
      apart = apart && (uv - d.camera.project(Eigen::Vector3d(truth.R * d.keypoints.col(j) + truth.t))).norm() > 26;
    if (apart) keep.push_back(i);
  }
  const auto k = static_cast<Eigen::Index>(keep.size());
  REQUIRE(k >= 8);
  Eigen::Matrix3Xd model(3, k);
  ImageKeypointsD base;
  base.xy.resize(2, k);
  std::vector<Eigen::Matrix2d> chol(static_cast<std::size_t>(k));
  std::vector<double> z(static_cast<std::size_t>(k));
  for (Eigen::Index i = 0; i < k; ++i) {
    model.col(i) = d.keypoints.col(keep[static_cast<std::size_t>(i)]);
    const Eigen::Vector3d p = truth.R * model.col(i) + truth.t;
    base.xy.col(i) = d.camera.project(p);
    z[static_cast<std::size_t>(i)] = p.z();
    const Eigen::Matrix2d c = random_covariance(rng, 0.8, 2.0);  // poor 2D keypoints: depth must count
    chol[static_cast<std::size_t>(i)] = c.llt().matrixL();
    base.information.push_back(c.inverse());
  }
  KeypointPoseOptionsD options;
  options.pnp.threshold_px = 15;
  DepthOptionsD depth_options;
  depth_options.depth_window = 0;
  depth_options.depth_sigma = 3;
  depth_options.rigid.threshold = 30;
  RgbdWorkspaceD ws;
  std::vector<float> depth(640 * 480, 0.f);
  const TensorView<const float, 2> depth_view(depth.data(), {480, 640});
  std::normal_distribution<double> normal(0, 1);
  const int draws = 1000;
  int inside = 0, accepted = 0;
  double mean_d2 = 0, rgb_trace = 0, rgbd_trace = 0;
  for (int draw = 0; draw < draws; ++draw) {
    ImageKeypointsD kp = base;
    for (Eigen::Index i = 0; i < k; ++i) {
      const double ny = normal(rng);  // one draw per statement, y first (as in the RGB case)
      const double nx = normal(rng);
      kp.xy.col(i) += chol[static_cast<std::size_t>(i)] * Eigen::Vector2d(nx, ny);
      // The keypoint's depth, with sensor noise of depth_sigma, over a patch around its true
      // projection wide enough for the noisy pixel and every re-association.
      const float zi = static_cast<float>(z[static_cast<std::size_t>(i)] + 3.0 * normal(rng));
      const long u0 = std::lround(base.xy(0, i)), v0 = std::lround(base.xy(1, i));
      for (long v = v0 - 12; v <= v0 + 12; ++v)
        for (long u = u0 - 12; u <= u0 + 12; ++u) depth[static_cast<std::size_t>(v * 640 + u)] = zi;
    }
    const auto r = pose_from_keypoints(kp, d.camera, model, depth_view, options, depth_options, ws);
    // With 9 keypoints this noisy, the gate's rescaled-image test sees a scale off by more
    // than 1.33 at F(1, 11) significance now and then (its false alarms, counted below).
    if (!r) {
      INFO("draw " << draw << ": " << r.error().message);
      REQUIRE(r.rejection == GateFailure::ScaleMismatch);
      continue;
    }
    ++accepted;
    REQUIRE(r.depth_inliers.count() == k);
    const double d2 = mahalanobis2(pose_error(truth, r.pose), r.covariance);
    inside += d2 < kChi2_6_95 ? 1 : 0;
    mean_d2 += d2;
    rgbd_trace += r.covariance.bottomRightCorner<3, 3>().trace();
    if (draw < 20) {
      KeypointPoseWorkspaceD rgb_ws;
      const auto rgb = pose_from_keypoints(kp, d.camera, model, options, rgb_ws);
      REQUIRE(rgb);
      rgb_trace += rgb.covariance.bottomRightCorner<3, 3>().trace() / 20;
    }
  }
  mean_d2 /= accepted;
  rgbd_trace /= accepted;
  const double coverage = static_cast<double>(inside) / accepted;
  INFO("coverage " << coverage << ", mean d^2 " << mean_d2 << "; translation variance RGB " << rgb_trace
                   << " mm^2, RGB-D " << rgbd_trace << "; " << draws - accepted << " of " << draws
                   << " true poses rejected by the scale check");
  CHECK(accepted >= draws - 5);
  CHECK(coverage >= 0.93);
  CHECK(coverage <= 0.97);
  CHECK(mean_d2 > 5.4);
  CHECK(mean_d2 < 6.6);
  CHECK(rgbd_trace < 0.5 * rgb_trace);  // the range measurements pin the depth
}

TEST_CASE("pose_from_keypoints: the stage estimate_pose runs, for keypoints from any source", "[pipeline]") {
  const auto& d = demo();
  std::mt19937_64 rng(21);
  synth::SceneOptions<double> scene;
  const auto frame = synth::make_frame(d.mesh.vertices, d.mesh.faces, d.keypoints, d.camera, d.codec, scene, rng);
  REQUIRE(frame);
  // The composition: decode_image_keypoints then pose_from_keypoints gives estimate_pose's pose.
  const PipelineOptionsD options;
  const auto est = estimate_pose(frame->heatmap_view(), frame->crop, d.camera, d.keypoints, options);
  REQUIRE(est);
  std::vector<DecodedKeypointD> decoded;
  ImageKeypointsD kp;
  REQUIRE(decode_image_keypoints(options.codec, frame->heatmap_view(), frame->crop, options.min_keypoint_score,
                                 options.border_variance_scale, decoded, kp));
  KeypointPoseOptionsD pose_options = options.pose;
  pose_options.pnp.threshold_px = est.threshold_px;
  const auto staged = pose_from_keypoints(kp, d.camera, d.keypoints, pose_options);
  REQUIRE(staged);
  CHECK(staged.pose.R == est.pose.R);
  CHECK(staged.pose.t == est.pose.t);
  CHECK(staged.covariance == est.covariance);
  CHECK((staged.inliers == est.inliers).all());
  // The per-axis standard deviations are the covariance's diagonal, in degrees and mm.
  for (int a = 0; a < 3; ++a) {
    CHECK(est.rotation_std_deg(a) == Approx(std::sqrt(est.covariance(a, a)) * 180 / 3.14159265358979).epsilon(1e-9));
    CHECK(est.translation_std(a) == Approx(std::sqrt(est.covariance(a + 3, a + 3))).epsilon(1e-9));
  }

  // A user's own keypoints: true projections + 0.5 px noise, no scores, no information (the
  // noise then comes from the residuals), two of them missing.
  ImageKeypointsD own;
  own.xy = frame->keypoints_image;
  std::normal_distribution<double> noise(0, 0.5);
  for (Eigen::Index i = 0; i < own.size(); ++i) own.xy.col(i) += Eigen::Vector2d(noise(rng), noise(rng));
  own.valid = InlierMask::Constant(own.size(), true);
  own.valid[3] = own.valid[7] = false;
  own.xy(0, 3) = NAN;  // a missing keypoint's position is never read
  const auto mine = pose_from_keypoints(own, d.camera, d.keypoints);
  REQUIRE(mine);
  CHECK(mine.num_used == own.size() - 2);
  CHECK_FALSE(mine.used[3]);
  const double d2 = mahalanobis2(pose_error(frame->cam_T_obj, mine.pose), mine.covariance);
  CHECK(d2 < 30);  // consistent with its own uncertainty (chi-square(6): P(> 30) ~ 4e-5)

  // The gate on any pose: the truth passes; an uncertainty limit below the pose's rejects it.
  const InlierMask all = InlierMask::Constant(d.keypoints.cols(), true);
  const auto ok = gate_pose(frame->cam_T_obj, d.keypoints, all, static_cast<int>(d.keypoints.cols()), d.camera,
                            PoseGateOptionsD{}, &mine.covariance, &own);
  CHECK(ok);
  CHECK(ok.quality == Approx(1.0));
  PoseGateOptionsD strict;
  strict.max_translation_std = 0.5 * mine.translation_std.maxCoeff();
  const auto tight = gate_pose(frame->cam_T_obj, d.keypoints, all, static_cast<int>(d.keypoints.cols()), d.camera,
                               strict, &mine.covariance);
  CHECK(tight.rejection == GateFailure::Uncertain);
  KeypointPoseOptionsD limited;
  limited.gate.max_rotation_std_deg = 1e-6;
  const auto refused = pose_from_keypoints(own, d.camera, d.keypoints, limited);
  REQUIRE_FALSE(refused);
  CHECK(refused.rejection == GateFailure::Uncertain);
  CHECK(refused.error().code == ErrorCode::NoConsensus);
  CHECK(refused.pose.R == Eigen::Matrix3d::Identity());
  // Inliers in one corner of the object: Clustered.
  InlierMask corner = InlierMask::Constant(d.keypoints.cols(), false);
  Eigen::Index nearest[6];
  {
    std::vector<std::pair<double, Eigen::Index>> by_distance;
    for (Eigen::Index i = 0; i < d.keypoints.cols(); ++i)
      by_distance.push_back({(d.keypoints.col(i) - d.keypoints.col(0)).norm(), i});
    std::sort(by_distance.begin(), by_distance.end());
    for (int i = 0; i < 6; ++i) nearest[i] = by_distance[static_cast<std::size_t>(i)].second;
  }
  for (const Eigen::Index i : nearest) corner[i] = true;
  PoseGateOptionsD loose;
  loose.min_inlier_fraction = 0;
  loose.min_spread_fraction = 0.9;  // six neighbours of one keypoint span less than 90% of the object
  CHECK(gate_pose(frame->cam_T_obj, d.keypoints, corner, 6, d.camera, loose).rejection == GateFailure::Clustered);
}

TEST_CASE("estimate_pose: min_keypoint_score and the codec's min_score, the larger applies", "[pipeline]") {
  const auto& d = demo();
  std::mt19937_64 rng(23);
  synth::SceneOptions<double> scene;
  auto frame = synth::make_frame(d.mesh.vertices, d.mesh.faces, d.keypoints, d.camera, d.codec, scene, rng);
  REQUIRE(frame);
  // Keypoint 2's map scaled to a peak of ~0.05, keypoint 5's to ~0.3.
  const std::size_t plane = static_cast<std::size_t>(d.codec.heatmap_width * d.codec.heatmap_height);
  const auto scale_map = [&](std::size_t k, float target) {
    float* m = frame->heatmaps.data() + k * plane;
    const float peak = *std::max_element(m, m + plane);
    REQUIRE(peak > 0.f);
    for (std::size_t i = 0; i < plane; ++i) m[i] *= target / peak;
  };
  scale_map(2, 0.05f);
  scale_map(5, 0.3f);
  const auto run = [&](double pipeline_min, double codec_min) {
    PipelineOptionsD o;
    o.codec = d.codec;
    o.min_keypoint_score = pipeline_min;
    o.codec.decoding.min_score = codec_min;
    auto est = estimate_pose(frame->heatmap_view(), frame->crop, d.camera, d.keypoints, o);
    REQUIRE(est.keypoints.size() == static_cast<std::size_t>(d.keypoints.cols()));
    return est;
  };
  const auto by_default = run(PipelineOptionsD().min_keypoint_score, 0);  // 0.1
  CHECK(PipelineOptionsD().min_keypoint_score == 0.1);
  CHECK_FALSE(by_default.keypoints[2].valid);
  CHECK(by_default.keypoints[2].reason == DecodeFailure::LowScore);
  CHECK(by_default.keypoints[5].valid);
  const auto none = run(0, 0);
  CHECK(none.keypoints[2].valid);
  CHECK(none.keypoints[5].valid);
  const auto codec_higher = run(0.1, 0.4);  // the codec's floor is higher: it applies
  CHECK_FALSE(codec_higher.keypoints[2].valid);
  CHECK_FALSE(codec_higher.keypoints[5].valid);
  const auto pipeline_higher = run(0.4, 0);
  CHECK_FALSE(pipeline_higher.keypoints[5].valid);
  CHECK(pipeline_higher.keypoints[5].reason == DecodeFailure::LowScore);
  // NaN is an error naming the option.
  PipelineOptionsD bad;
  bad.min_keypoint_score = std::numeric_limits<double>::quiet_NaN();
  const auto err = estimate_pose(frame->heatmap_view(), frame->crop, d.camera, d.keypoints, bad);
  REQUIRE_FALSE(err);
  CHECK(err.error().message.find("min_keypoint_score") != std::string::npos);
}

TEST_CASE("pose_from_keypoints: bad keypoints and options are errors naming the member", "[pipeline][errors]") {
  const auto& d = demo();
  ImageKeypointsD kp;
  kp.xy.resize(2, d.keypoints.cols());
  for (Eigen::Index i = 0; i < kp.size(); ++i)
    kp.xy.col(i) = d.camera.project(Eigen::Vector3d(true_pose().R * d.keypoints.col(i) + true_pose().t));
  REQUIRE(pose_from_keypoints(kp, d.camera, d.keypoints));
  auto fails_with = [](const KeypointPoseResultD& r, const char* part) {
    REQUIRE_FALSE(r);
    CAPTURE(r.error().message);
    CHECK(r.error().code == ErrorCode::InvalidArgument);
    CHECK(r.error().message.find(part) != std::string::npos);
  };
  // K below the minimal sample: an invalid argument naming K and the minimum.
  ImageKeypointsD three;
  three.xy = kp.xy.leftCols(3);
  fails_with(pose_from_keypoints(three, d.camera, Eigen::Matrix3Xd(d.keypoints.leftCols(3))),
             "K = 3 keypoints, fewer than min_keypoints = 6");
  fails_with(pose_from_keypoints(kp, d.camera, Eigen::Matrix3Xd(d.keypoints.leftCols(10))),
             "20 image keypoints but 10");
  ImageKeypointsD bad = kp;
  bad.scores.assign(5, 1.0);
  fails_with(pose_from_keypoints(bad, d.camera, d.keypoints), "keypoints.scores has 5 entries for K = 20");
  bad = kp;
  bad.scores.assign(20, 1.0);
  bad.scores[4] = -1;
  fails_with(pose_from_keypoints(bad, d.camera, d.keypoints), "score is negative or not finite of keypoint 4");
  bad = kp;
  bad.xy(1, 2) = INFINITY;
  fails_with(pose_from_keypoints(bad, d.camera, d.keypoints), "xy is not finite");
  bad = kp;
  bad.information.assign(20, Eigen::Matrix2d::Identity());
  bad.information[9] << 1, 2, 0, 1;
  fails_with(pose_from_keypoints(bad, d.camera, d.keypoints), "information is not a finite symmetric");
  bad = kp;
  bad.valid = InlierMask::Constant(19, true);
  fails_with(pose_from_keypoints(bad, d.camera, d.keypoints), "keypoints.valid has 19 entries");
  KeypointPoseOptionsD o;
  o.gate.competitor_f = 0.5;
  fails_with(pose_from_keypoints(kp, d.camera, d.keypoints, o), "gate.competitor_f");
  o = KeypointPoseOptionsD{};
  o.gate.max_translation_std = -1;
  fails_with(pose_from_keypoints(kp, d.camera, d.keypoints, o), "gate.max_translation_std");
  o = KeypointPoseOptionsD{};
  o.pnp.ransac.seed = 0;
  o.pnp.threshold_px = 0;
  fails_with(pose_from_keypoints(kp, d.camera, d.keypoints, o), "pose_from_keypoints: pnp.threshold_px");
  // Too few valid keypoints is data, not an argument: NoConsensus naming the counts.
  bad = kp;
  bad.valid = InlierMask::Constant(20, false);
  for (int i = 0; i < 5; ++i) bad.valid[i] = true;
  const auto few = pose_from_keypoints(bad, d.camera, d.keypoints);
  REQUIRE_FALSE(few);
  CHECK(few.error().code == ErrorCode::NoConsensus);
  CHECK(few.error().message.find("only 5 of 20 keypoints are valid (need 6)") != std::string::npos);
}

TEST_CASE("the gate's default uncertainty limits reject poses the keypoints do not determine", "[pipeline][gate]") {
  // Keypoints scattered at random in a 24 px box (a barely trained network's maps decode to
  // such peaks): with a 20 px threshold every keypoint is an inlier of some far, tiny pose,
  // which passed every other check. Its covariance says the data do not determine it.
  const auto& d = demo();
  KeypointPoseOptionsD no_limits;
  no_limits.pnp.threshold_px = 20;
  no_limits.gate.max_rotation_std_deg = 0;
  no_limits.gate.max_relative_depth_std = 0;
  KeypointPoseOptionsD defaults;
  defaults.pnp.threshold_px = 20;
  int accepted_without = 0, accepted_with = 0, uncertain = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-12, 12);
    ImageKeypointsD kp;
    kp.xy.resize(2, d.keypoints.cols());
    for (Eigen::Index i = 0; i < kp.size(); ++i)
      kp.xy.col(i) = Eigen::Vector2d(d.camera.cx + u(rng), d.camera.cy + u(rng));
    const auto loose = pose_from_keypoints(kp, d.camera, d.keypoints, no_limits);
    const auto gated = pose_from_keypoints(kp, d.camera, d.keypoints, defaults);
    if (loose) {
      ++accepted_without;
      const double relative_depth = loose.translation_std.z() / loose.pose.t.z();
      CHECK((loose.rotation_std_deg.maxCoeff() > 30 || relative_depth > 0.25));
      CHECK(loose.pose.t.z() > 3 * 750);  // far too far: the object is ~750 mm away when it fills such a box
    }
    if (gated) ++accepted_with;
    if (!gated && gated.rejection == GateFailure::Uncertain) ++uncertain;
  }
  CHECK(accepted_without >= 8);  // what the gate accepted before its default limits
  CHECK(accepted_with == 0);
  CHECK(uncertain == accepted_without);

  // True poses keep passing: the demo's keypoints with 1 px noise, and the same at 5 m.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 1.0);
  for (const double z : {750.0, 5000.0}) {
    const PoseD truth = PoseD::from_axis_angle(Eigen::Vector3d(0.4, -0.7, 0.3), Eigen::Vector3d(30, -20, z));
    ImageKeypointsD kp;
    kp.xy.resize(2, d.keypoints.cols());
    for (Eigen::Index i = 0; i < kp.size(); ++i)
      kp.xy.col(i) = d.camera.project(Eigen::Vector3d(truth.R * d.keypoints.col(i) + truth.t)) +
                     Eigen::Vector2d(noise(rng), noise(rng));
    const auto r = pose_from_keypoints(kp, d.camera, d.keypoints, KeypointPoseOptionsD{});
    CHECK(r);
    CHECK(r.rejection == GateFailure::None);
  }
}
