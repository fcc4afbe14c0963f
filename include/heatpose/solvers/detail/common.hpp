// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file solvers/detail/common.hpp
/// Internals shared by the pose solvers: polynomial roots, principal axes and the weighted
/// rigid fit (Kabsch / Umeyama core). All computed in double: the
/// solvers' normal equations square the condition number, which float cannot afford.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/detail/correspondences.hpp"
#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"

namespace heatpose {
namespace detail {
namespace solver {

/// Real roots of x^3 + b x^2 + c x + d = 0 (closed form, then two Newton polishes).
/// Returns the number of roots (1 or 3) written to `roots`, in descending order.
HEATPOSE_COMPILE_ON_USE
int cubic_roots(double b, double c, double d, double roots[3]) {
  const double third = 1.0 / 3.0;
  const double q = (3.0 * c - b * b) / 9.0;
  const double r = (9.0 * b * c - 27.0 * d - 2.0 * b * b * b) / 54.0;
  const double disc = q * q * q + r * r;
  const double shift = -b * third;
  int count = 0;
  if (disc > 0) {
    const double sq = std::sqrt(disc);
    roots[0] = shift + std::cbrt(r + sq) + std::cbrt(r - sq);
    count = 1;
  } else {
    // Three real roots (trigonometric form); q <= 0 here.
    const double mq = std::sqrt(std::max(0.0, -q));
    const double denom = mq * mq * mq;
    const double ratio = denom > 0 ? std::max(-1.0, std::min(1.0, r / denom)) : 0.0;
    const double phi = std::acos(ratio);
    const double two_pi_3 = 2.0943951023931954923;
    roots[0] = shift + 2.0 * mq * std::cos(phi * third);
    roots[1] = shift + 2.0 * mq * std::cos(phi * third - two_pi_3);
    roots[2] = shift + 2.0 * mq * std::cos(phi * third + two_pi_3);
    count = 3;
  }
  for (int k = 0; k < count; ++k) {
    double x = roots[k];
    for (int it = 0; it < 2; ++it) {
      const double f = ((x + b) * x + c) * x + d;
      const double df = (3.0 * x + 2.0 * b) * x + c;
      if (df == 0) break;
      const double nx = x - f / df;
      if (!std::isfinite(nx)) break;
      x = nx;
    }
    roots[k] = x;
  }
  std::sort(roots, roots + count, [](double a, double e) { return a > e; });
  return count;
}

/// Centroid, principal variances (ascending) and principal axes (columns) of the 3xN points
/// x: the eigen-decomposition of their covariance (1/n) sum (x_i - c)(x_i - c)^T. False for
/// n < 1 or non-finite points.
HEATPOSE_COMPILE_ON_USE
bool principal_axes(const double* x, int n, Eigen::Vector3d& centroid, Eigen::Vector3d& variances,
                    Eigen::Matrix3d& axes) {
  linalg::set_zero(centroid);
  if (n < 1) return false;
  for (int i = 0; i < n; ++i)
    for (int r = 0; r < 3; ++r) centroid(r) += x[3 * i + r];
  for (int r = 0; r < 3; ++r) centroid(r) /= n;
  Eigen::Matrix3d cov;
  linalg::set_zero(cov);
  for (int i = 0; i < n; ++i) {
    const double d[3] = {x[3 * i] - centroid(0), x[3 * i + 1] - centroid(1), x[3 * i + 2] - centroid(2)};
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) cov(r, c) += d[r] * d[c];
  }
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) cov(r, c) /= n;
  return linalg::symmetric_eigen(cov, variances, axes);
}

/// Whether the 3xN points lie on a plane: the thinnest principal axis (standard deviation)
/// is at most `ratio` times the widest. Writes the centroid and the unit plane normal.
HEATPOSE_COMPILE_ON_USE
bool is_planar(const double* x, int n, double ratio, Eigen::Vector3d& centroid, Eigen::Vector3d& normal) {
  normal = Eigen::Vector3d(0, 0, 1);
  if (n < 3) {
    linalg::set_zero(centroid);
    return false;
  }
  Eigen::Vector3d ev;
  Eigen::Matrix3d axes;
  if (!solver::principal_axes(x, n, centroid, ev, axes)) return false;
  normal = axes.col(0);
  return ev(2) > 0 && ev(1) > 1e-14 * ev(2) && ev(0) <= ratio * ratio * ev(2);
}

/// The other pose of the two-fold planar ambiguity (Schweighofer and Pinz, PAMI 2006). For
/// object points on the plane through `centroid_obj` with unit normal `normal_obj`, reflecting
/// the camera-frame points in the plane through the camera centre perpendicular to the line
/// of sight v (to the centroid) preserves their weak-perspective image; composing with the
/// reflection across the object plane (which fixes its points) makes it a rotation:
///     R' = (I - 2 v v^T) R (I - 2 n n^T),   t' chosen so the centroid stays put.
/// The mirror pose is a starting point: refine it before comparing reprojection errors.
HEATPOSE_COMPILE_ON_USE
Pose<double> planar_mirror(const Pose<double>& pose, const Eigen::Vector3d& normal_obj,
                           const Eigen::Vector3d& centroid_obj) {
  const Eigen::Vector3d centroid_cam = linalg::affine3(pose.R, centroid_obj.data(), pose.t);
  const double len = std::sqrt(linalg::dot3(centroid_cam, centroid_cam));
  if (!(len > 0)) return pose;
  Eigen::Matrix3d h, s;  // the two reflections
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      h(r, c) = (r == c ? 1.0 : 0.0) - 2.0 * centroid_cam(r) * centroid_cam(c) / (len * len);
      s(r, c) = (r == c ? 1.0 : 0.0) - 2.0 * normal_obj(r) * normal_obj(c);
    }
  Pose<double> out;
  out.R = linalg::mul(linalg::mul(h, pose.R), s);
  const Eigen::Vector3d moved = linalg::rotate3(out.R, centroid_obj.data());
  for (int r = 0; r < 3; ++r) out.t(r) = centroid_cam(r) - moved(r);
  return out;
}

/// Why a rigid fit failed.
enum class RigidFitFailure { None, TooFew, Coincident, Collinear, NonPositiveWeights };

/// The rigid / similarity fit from its moments: h = sum w (dst - cd)(src - cs)^T, the
/// weighted centroids cs, cd and spreads var_* = sum w ||. - c||^2; `scale_ref` sets the
/// coincidence tolerance (sum w |c|^2). Solvers that know the moments in closed form (EPnP)
/// call this directly.
HEATPOSE_COMPILE_ON_USE
RigidFitFailure rigid_from_moments(const Eigen::Matrix3d& h, const Eigen::Vector3d& cs, const Eigen::Vector3d& cd,
                                   double var_src, double var_dst, double scale_ref, bool with_scale, Pose<double>& out,
                                   double* scale_out) {
  const double extent = std::max(var_src, var_dst);
  if (!(extent > 1e-24 * std::max(1.0, scale_ref))) return RigidFitFailure::Coincident;
  Eigen::Matrix3d u, v;
  Eigen::Vector3d sv;
  if (!linalg::svd3(h, u, sv, v)) return RigidFitFailure::Coincident;
  // Rank 2 suffices (planar sets); rank 1 means collinear (rotation about the line is free).
  if (!(sv(1) > 1e-9 * sv(0)) || !(sv(0) > 0)) return RigidFitFailure::Collinear;
  // R = U diag(1, 1, d) V^T, d = sign det(U V^T): the nearest proper rotation.
  const double d = linalg::det3(linalg::mul_nt(u, v)) < 0 ? -1.0 : 1.0;
  for (int r = 0; r < 3; ++r) u(r, 2) *= d;
  out.R = linalg::mul_nt(u, v);
  double s = 1.0;
  if (with_scale) {
    s = (sv(0) + sv(1) + sv(2) * d) / var_src;
    if (!(s > 0) || !std::isfinite(s)) return RigidFitFailure::Coincident;
  }
  const Eigen::Vector3d rcs = linalg::rotate3(out.R, cs.data());
  for (int r = 0; r < 3; ++r) out.t(r) = cd(r) - s * rcs(r);
  if (scale_out) *scale_out = s;
  return RigidFitFailure::None;
}

/// Weighted least-squares similarity / rigid fit, dst ~= s R src + t (Umeyama 1991):
///     min sum_i w_i ||dst_i - (s R src_i + t)||^2.
/// `src`, `dst`: column-major 3xN double arrays; `indices` (nullable) selects `count`
/// columns; `weights` (nullable) are indexed by point. Requires 3 non-collinear points.
HEATPOSE_COMPILE_ON_USE
RigidFitFailure rigid_fit(const double* src, const double* dst, const double* weights, const int* indices, int count,
                          bool with_scale, Pose<double>& out, double* scale_out) {
  if (count < 3) return RigidFitFailure::TooFew;
  double wsum = 0;
  Eigen::Vector3d cs, cd;
  for (int r = 0; r < 3; ++r) cs(r) = cd(r) = 0;
  for (int k = 0; k < count; ++k) {
    const int i = indices ? indices[k] : k;
    const double w = weights ? weights[i] : 1.0;
    if (!(w >= 0)) return RigidFitFailure::NonPositiveWeights;
    wsum += w;
    for (int r = 0; r < 3; ++r) {
      cs(r) += w * src[3 * i + r];
      cd(r) += w * dst[3 * i + r];
    }
  }
  if (!(wsum > 0)) return RigidFitFailure::NonPositiveWeights;
  for (int r = 0; r < 3; ++r) {
    cs(r) /= wsum;
    cd(r) /= wsum;
  }
  Eigen::Matrix3d h;  // sum w (dst - cd)(src - cs)^T
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) h(r, c) = 0;
  double var_src = 0, var_dst = 0;
  for (int k = 0; k < count; ++k) {
    const int i = indices ? indices[k] : k;
    const double w = weights ? weights[i] : 1.0;
    double a[3], b[3];
    for (int r = 0; r < 3; ++r) {
      a[r] = src[3 * i + r] - cs(r);
      b[r] = dst[3 * i + r] - cd(r);
      var_src += w * a[r] * a[r];
      var_dst += w * b[r] * b[r];
    }
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) h(r, c) += w * b[r] * a[c];
  }
  return solver::rigid_from_moments(h, cs, cd, var_src, var_dst,
                                    std::max(linalg::dot3(cs, cs), linalg::dot3(cd, cd)) * wsum, with_scale, out,
                                    scale_out);
}

inline const char* to_string(RigidFitFailure f) {
  switch (f) {
    case RigidFitFailure::None: return "ok";
    case RigidFitFailure::TooFew: return "fewer than 3 points";
    case RigidFitFailure::Coincident: return "points are coincident";
    case RigidFitFailure::Collinear: return "points are collinear (rotation about the line is undetermined)";
    case RigidFitFailure::NonPositiveWeights: return "weights must be >= 0 with a positive sum";
  }
  return "unknown";
}

}  // namespace solver
}  // namespace detail
}  // namespace heatpose
