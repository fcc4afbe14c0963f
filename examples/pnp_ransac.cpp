// A synthetic object seen with wrong keypoints among the right ones: solve_pnp_ransac finds
// the pose and says which correspondences it trusted. Prints the estimate beside the truth.
#include <heatpose/robust/pnp_ransac.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "common/args.hpp"

int main(int argc, char** argv) {
  using namespace heatpose;
  heatpose_examples::Args args(
      "pnp_ransac",
      "solve_pnp_ransac on 40 synthetic correspondences, 16 of them wrong: prints the estimate\n"
      "beside the truth and which correspondences were trusted. No options.");
  if (const int exit_code = args.parse(argc, argv); exit_code >= 0) return exit_code;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> box(-50.0, 50.0), pixel(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int n = 40, wrong = 16;   // 40% of the keypoints are wrong
  Eigen::Matrix3Xd points(3, n);  // object frame, mm
  for (Eigen::Index i = 0; i < points.size(); ++i) points.data()[i] = box(rng);
  const auto camera = linemod_camera<double>();
  const PoseD truth = PoseD::from_axis_angle(Eigen::Vector3d(0.4, -0.7, 0.2), Eigen::Vector3d(30, -20, 850));
  Eigen::Matrix2Xd pixels = camera.project(truth.apply(points));
  std::vector<double> scores(n, 0.9);  // heatmap peak values: wrong keypoints peak lower
  for (int i = 0; i < n; ++i) {
    if (i < wrong) {
      pixels.col(i) = Eigen::Vector2d(pixel(rng) * 640, pixel(rng) * 480);
      scores[static_cast<std::size_t>(i)] = 0.3 + 0.4 * pixel(rng);
    } else {
      pixels.col(i) += Eigen::Vector2d(noise(rng), noise(rng));
    }
  }
  PointTerms<double> terms;
  terms.weights = scores.data();  // PROSAC order + refinement weights
  const auto result = solve_pnp_ransac(points, pixels, camera, PnpRansacOptions<double>{}, terms);
  if (!result) {
    std::printf("failed: %s\n", result.error().message.c_str());
    return 1;
  }
  const Eigen::Vector3d aa_est = result.pose.axis_angle(), aa_true = truth.axis_angle();
  std::printf("                 axis-angle (rad)              translation (mm)\n");
  std::printf("truth     %7.4f %7.4f %7.4f     %8.2f %8.2f %8.2f\n", aa_true.x(), aa_true.y(), aa_true.z(), truth.t.x(),
              truth.t.y(), truth.t.z());
  std::printf("estimate  %7.4f %7.4f %7.4f     %8.2f %8.2f %8.2f\n", aa_est.x(), aa_est.y(), aa_est.z(),
              result.pose.t.x(), result.pose.t.y(), result.pose.t.z());
  const double rot_err = std::acos(std::min(1.0, ((result.pose.R.transpose() * truth.R).trace() - 1) / 2)) * 57.29578;
  int flagged_wrong = 0;
  for (int i = 0; i < wrong; ++i) flagged_wrong += result.inliers(i) ? 0 : 1;
  std::printf("rotation error %.3f deg, translation error %.2f mm\n", rot_err, (result.pose.t - truth.t).norm());
  std::printf("%d inliers of %d (%d of %d wrong keypoints rejected), %d samples, inlier RMS %.2f px\n",
              result.num_inliers, n, flagged_wrong, wrong, result.iterations, result.inlier_rms_px);
  return 0;
}
