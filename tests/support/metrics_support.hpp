// Oracles and fixtures for the metrics tests: brute-force loops that share no code with
// include/heatpose/metrics. Not part of the library.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/pose.hpp"

namespace metrics_test {

template <typename Scalar>
using Points = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;

/// Both poses applied literally (R x + t), distances in double, mean.
template <typename Scalar>
double brute_add(const Points<Scalar>& p, const heatpose::Pose<Scalar>& e, const heatpose::Pose<Scalar>& g) {
  double sum = 0;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const Eigen::Vector3d x = p.col(i).template cast<double>();
    const Eigen::Vector3d a = e.R.template cast<double>() * x + e.t.template cast<double>();
    const Eigen::Vector3d b = g.R.template cast<double>() * x + g.t.template cast<double>();
    sum += (a - b).norm();
  }
  return sum / static_cast<double>(p.cols());
}

/// O(N^2): for each truth-posed point, the nearest estimate-posed point (camera frame).
template <typename Scalar>
double brute_adds(const Points<Scalar>& p, const heatpose::Pose<Scalar>& e, const heatpose::Pose<Scalar>& g) {
  const Eigen::Matrix3Xd pe =
      (e.R.template cast<double>() * p.template cast<double>()).colwise() + e.t.template cast<double>();
  const Eigen::Matrix3Xd pg =
      (g.R.template cast<double>() * p.template cast<double>()).colwise() + g.t.template cast<double>();
  double sum = 0;
  for (Eigen::Index i = 0; i < pg.cols(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < pe.cols(); ++j) best = std::min(best, (pg.col(i) - pe.col(j)).norm());
    sum += best;
  }
  return sum / static_cast<double>(p.cols());
}

/// min over symmetries of the max point distance, all literal.
template <typename Scalar>
double brute_mssd(const Points<Scalar>& p, const heatpose::Pose<Scalar>& e, const heatpose::Pose<Scalar>& g,
                  const std::vector<heatpose::Pose<Scalar>>& syms) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : syms) {
    const Eigen::Matrix3d Rg = g.R.template cast<double>() * s.R.template cast<double>();
    const Eigen::Vector3d tg = g.R.template cast<double>() * s.t.template cast<double>() + g.t.template cast<double>();
    double worst = 0;
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
      const Eigen::Vector3d x = p.col(i).template cast<double>();
      worst = std::max(worst, (e.R.template cast<double>() * x + e.t.template cast<double>() - (Rg * x + tg)).norm());
    }
    best = std::min(best, worst);
  }
  return best;
}

inline Eigen::Vector2d project_d(const Eigen::Vector3d& p, const heatpose::PinholeCamera<double>& c) {
  return Eigen::Vector2d(c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy);
}

template <typename Scalar>
double brute_mspd(const Points<Scalar>& p, const heatpose::Pose<Scalar>& e, const heatpose::Pose<Scalar>& g,
                  const heatpose::PinholeCamera<double>& cam, const std::vector<heatpose::Pose<Scalar>>& syms) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : syms) {
    const Eigen::Matrix3d Rg = g.R.template cast<double>() * s.R.template cast<double>();
    const Eigen::Vector3d tg = g.R.template cast<double>() * s.t.template cast<double>() + g.t.template cast<double>();
    double worst = 0;
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
      const Eigen::Vector3d x = p.col(i).template cast<double>();
      const Eigen::Vector2d a = project_d(e.R.template cast<double>() * x + e.t.template cast<double>(), cam);
      worst = std::max(worst, (a - project_d(Rg * x + tg, cam)).norm());
    }
    best = std::min(best, worst);
  }
  return best;
}

/// PoseCNN's VOCap written as the MATLAB listing reads (arrays mrec/mpre, forward
/// running max, sum over the indices where mrec changes).
inline double matlab_vocap(std::vector<double> errors, double max_d) {
  const double n = static_cast<double>(errors.size());
  for (double& d : errors)
    if (d > max_d || std::isnan(d)) d = std::numeric_limits<double>::infinity();
  std::sort(errors.begin(), errors.end());
  std::vector<double> rec, prec;
  for (std::size_t k = 0; k < errors.size(); ++k)
    if (std::isfinite(errors[k])) {
      rec.push_back(errors[k]);
      prec.push_back(static_cast<double>(k + 1) / n);
    }
  if (rec.empty()) return 0.0;
  std::vector<double> mrec{0.0}, mpre{0.0};
  mrec.insert(mrec.end(), rec.begin(), rec.end());
  mrec.push_back(max_d);
  mpre.insert(mpre.end(), prec.begin(), prec.end());
  mpre.push_back(prec.back());
  for (std::size_t i = 1; i < mpre.size(); ++i) mpre[i] = std::max(mpre[i], mpre[i - 1]);
  double ap = 0;
  for (std::size_t i = 1; i < mrec.size(); ++i)
    if (mrec[i] != mrec[i - 1]) ap += (mrec[i] - mrec[i - 1]) * mpre[i];
  return ap / max_d;
}

/// Points invariant (as a set) under a 180-degree turn about the object z axis.
template <typename Scalar, typename Rng>
Points<Scalar> half_turn_symmetric_points(Rng& rng, Eigen::Index pairs) {
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  Points<Scalar> p(3, 2 * pairs);
  for (Eigen::Index i = 0; i < pairs; ++i) {
    const double x = u(rng), y = u(rng), z = u(rng);
    p.col(2 * i) = Eigen::Vector3d(x, y, z).cast<Scalar>();
    p.col(2 * i + 1) = Eigen::Vector3d(-x, -y, z).cast<Scalar>();
  }
  return p;
}

}  // namespace metrics_test
