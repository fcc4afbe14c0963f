// Shared helpers for heatpose's tests and benchmarks: seeded random geometry, tolerances.
// Not part of the library.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "heatpose/metrics/errors.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/synth/random.hpp"

namespace heatpose_test {

/// A uniformly random rotation (the library's synth::random_rotation).
using heatpose::synth::random_rotation;

/// 3xN points uniform in the box [-half, half]^3 (object frame, model units).
template <typename Scalar, typename Rng>
Eigen::Matrix<Scalar, 3, Eigen::Dynamic> random_points(Rng& rng, Eigen::Index n, double half = 50.0) {
  std::uniform_real_distribution<double> u(-half, half);
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> p(3, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int r = 0; r < 3; ++r) p(r, i) = static_cast<Scalar>(u(rng));
  return p;
}

/// A random pose that puts the object origin at depth in [z_min, z_max] near the optical
/// axis (as LINEMOD: ~600-1200 mm).
template <typename Scalar, typename Rng>
heatpose::Pose<Scalar> random_pose(Rng& rng, double z_min = 600.0, double z_max = 1200.0) {
  std::uniform_real_distribution<double> z(z_min, z_max);
  std::uniform_real_distribution<double> xy(-0.15, 0.15);
  const double depth = z(rng);
  return heatpose::Pose<Scalar>(
      random_rotation<Scalar>(rng),
      Eigen::Matrix<Scalar, 3, 1>(static_cast<Scalar>(xy(rng) * depth), static_cast<Scalar>(xy(rng) * depth),
                                  static_cast<Scalar>(depth)));
}

/// Rotation errors in tests are the library's own (bop_toolkit's `re`, tested on
/// rotations of known angle in test_metrics.cpp).
using heatpose::rotation_error_deg;

/// A tolerance that works for both precisions: `d` for double, `f` for float.
template <typename Scalar>
constexpr double tol(double d, double f) {
  return sizeof(Scalar) == sizeof(float) ? f : d;
}

}  // namespace heatpose_test
