// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/detail/lens.hpp
/// The lens models of core/opencv_camera.hpp and core/fisheye_camera.hpp on normalised
/// coordinates, in double whatever the camera's Scalar: the forward map with its 2x2
/// Jacobian, the edge of the region where the model is one-to-one, and the inversion.
///
/// OpenCV's standard model (the order of cv::projectPoints' distCoeffs), x = X/Z, y = Y/Z:
///     r2 = x^2 + y^2,  g = (1 + k1 r2 + k2 r2^2 + k3 r2^3) / (1 + k4 r2 + k5 r2^2 + k6 r2^3)
///     x' = x g + 2 p1 x y + p2 (r2 + 2 x^2) + s1 r2 + s2 r2^2
///     y' = y g + p1 (r2 + 2 y^2) + 2 p2 x y + s3 r2 + s4 r2^2
///     (x'', y'', w) = T(taux, tauy) (x', y', 1),  xd = x'' / w, yd = y'' / w
///     u = fx xd + cx,  v = fy yd + cy
/// with T = P_z(R) R, R = R_y(tauy) R_x(taux) the sensor tilt and P_z the projection that
/// keeps the image of the optical axis fixed. The fisheye model (cv::fisheye, Kannala-Brandt):
///     r = |(x, y)|, theta = atan(r), theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6
///     + k4 theta^8), (xd, yd) = (theta_d / r) (x, y).
///
/// Inversion (undistortion) solves K d(x) = u by Newton's method on the full model from a
/// start found by bisection on the radial part alone, iterated until the step no longer
/// shrinks the residual (not a fixed count), and accepts the result only if the residual is
/// below `tolerance_px`, the Jacobian's determinant is positive and the radius lies inside
/// the model's monotone region: beyond the first radius where d(r g)/dr <= 0 (or
/// d theta_d / d theta <= 0) two rays reach the same pixel and no inverse exists.
#pragma once

#include <cmath>
#include <limits>

#include "heatpose/config.hpp"

namespace heatpose {
namespace detail {
namespace lens {

/// Coefficients of the standard model, padded with zeros to 14, plus the tilt matrix.
struct LensOpenCv {
  double k[14] = {};                                     ///< k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 taux tauy
  double tilt[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};          ///< T, row-major
  double tilt_inverse[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< T^-1, row-major (when invertible)
  bool tilted = false;
  bool tilt_invertible = true;
};

/// The 3x3 inverse of row-major `m` into `inv`; false when m is singular.
HEATPOSE_COMPILE_ON_USE
bool invert3(const double* m, double* inv) {
  const double c00 = m[4] * m[8] - m[5] * m[7], c01 = m[5] * m[6] - m[3] * m[8], c02 = m[3] * m[7] - m[4] * m[6];
  const double det = m[0] * c00 + m[1] * c01 + m[2] * c02;
  if (!(std::abs(det) > 1e-300)) return false;
  const double id = 1.0 / det;
  inv[0] = c00 * id, inv[1] = (m[2] * m[7] - m[1] * m[8]) * id, inv[2] = (m[1] * m[5] - m[2] * m[4]) * id;
  inv[3] = c01 * id, inv[4] = (m[0] * m[8] - m[2] * m[6]) * id, inv[5] = (m[2] * m[3] - m[0] * m[5]) * id;
  inv[6] = c02 * id, inv[7] = (m[1] * m[6] - m[0] * m[7]) * id, inv[8] = (m[0] * m[4] - m[1] * m[3]) * id;
  return true;
}

/// The standard model's additive terms at (x, y), r2 = x^2 + y^2: tangential and thin prism,
///     dx = 2 p1 x y + p2 (r2 + 2 x^2) + s1 r2 + s2 r2^2,  dy = p1 (r2 + 2 y^2) + 2 p2 x y + s3 r2 + s4 r2^2.
inline void opencv_offset(const double* k, double x, double y, double r2, double& dx, double& dy) {
  dx = 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x) + k[8] * r2 + k[9] * r2 * r2;
  dy = k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y + k[10] * r2 + k[11] * r2 * r2;
}

/// T(taux, tauy) as OpenCV's computeTiltProjectionMatrix builds it.
HEATPOSE_COMPILE_ON_USE
void tilt_matrix(double taux, double tauy, double* t) {
  const double ctx = std::cos(taux), stx = std::sin(taux), cty = std::cos(tauy), sty = std::sin(tauy);
  const double rx[3][3] = {{1, 0, 0}, {0, ctx, stx}, {0, -stx, ctx}};
  const double ry[3][3] = {{cty, 0, -sty}, {0, 1, 0}, {sty, 0, cty}};
  double rxy[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rxy[r][c] = ry[r][0] * rx[0][c] + ry[r][1] * rx[1][c] + ry[r][2] * rx[2][c];
  const double pz[3][3] = {{rxy[2][2], 0, -rxy[0][2]}, {0, rxy[2][2], -rxy[1][2]}, {0, 0, 1}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t[3 * r + c] = pz[r][0] * rxy[0][c] + pz[r][1] * rxy[1][c] + pz[r][2] * rxy[2][c];
}

/// g(r2) of the standard model and dg/dr2; false where the denominator is not positive.
inline bool opencv_radial(const LensOpenCv& m, double r2, double& g, double& dg) {
  const double* k = m.k;
  const double a = 1 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
  const double b = 1 + r2 * (k[5] + r2 * (k[6] + r2 * k[7]));
  const double da = k[0] + r2 * (2 * k[1] + 3 * r2 * k[4]);
  const double db = k[5] + r2 * (2 * k[6] + 3 * r2 * k[7]);
  if (!(b > 0)) return false;
  g = a / b;
  dg = (da * b - a * db) / (b * b);
  return true;
}

/// Normalised (x, y) -> distorted normalised (xd, yd) [= ((u - cx)/fx, (v - cy)/fy)], with
/// the 2x2 Jacobian d(xd, yd)/d(x, y) row-major in `jac` when non-null.
HEATPOSE_COMPILE_ON_USE
void opencv_distort(const LensOpenCv& m, double x, double y, double* out, double* jac) {
  const double* k = m.k;
  const double r2 = x * x + y * y;
  const double a = 1 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
  const double b = 1 + r2 * (k[5] + r2 * (k[6] + r2 * k[7]));
  const double ib = 1.0 / b;  // OpenCV divides by the denominator as it is
  const double g = a * ib;
  double dx = 0, dy = 0;
  lens::opencv_offset(k, x, y, r2, dx, dy);
  const double xd0 = x * g + dx, yd0 = y * g + dy;
  double j0[4] = {};
  if (jac) {
    const double da = k[0] + r2 * (2 * k[1] + 3 * r2 * k[4]);
    const double db = k[5] + r2 * (2 * k[6] + 3 * r2 * k[7]);
    const double dg = (da - g * db) * ib;
    const double sx = k[8] + 2 * k[9] * r2, sy = k[10] + 2 * k[11] * r2;
    j0[0] = g + 2 * x * x * dg + 2 * k[2] * y + 6 * k[3] * x + 2 * x * sx;
    j0[1] = 2 * x * y * dg + 2 * k[2] * x + 2 * k[3] * y + 2 * y * sx;
    j0[2] = 2 * x * y * dg + 2 * k[2] * x + 2 * k[3] * y + 2 * x * sy;
    j0[3] = g + 2 * y * y * dg + 6 * k[2] * y + 2 * k[3] * x + 2 * y * sy;
  }
  if (!m.tilted) {
    out[0] = xd0;
    out[1] = yd0;
    if (jac)
      for (int i = 0; i < 4; ++i) jac[i] = j0[i];
    return;
  }
  const double* t = m.tilt;
  const double v0 = t[0] * xd0 + t[1] * yd0 + t[2];
  const double v1 = t[3] * xd0 + t[4] * yd0 + t[5];
  const double v2 = t[6] * xd0 + t[7] * yd0 + t[8];
  const double iw = v2 != 0 ? 1.0 / v2 : 1.0;  // OpenCV's convention at w = 0
  out[0] = v0 * iw;
  out[1] = v1 * iw;
  if (jac) {
    // d(v0/v2)/d(xd0, yd0) = (t0 - out0 t6, t1 - out0 t7) / v2, and the same for v1.
    const double jt[4] = {(t[0] - out[0] * t[6]) * iw, (t[1] - out[0] * t[7]) * iw, (t[3] - out[1] * t[6]) * iw,
                          (t[4] - out[1] * t[7]) * iw};
    jac[0] = jt[0] * j0[0] + jt[1] * j0[2];
    jac[1] = jt[0] * j0[1] + jt[1] * j0[3];
    jac[2] = jt[2] * j0[0] + jt[3] * j0[2];
    jac[3] = jt[2] * j0[1] + jt[3] * j0[3];
  }
}

/// Fisheye: theta_d(theta) and its derivative.
inline void fisheye_theta(const double* k, double theta, double& theta_d, double& dtheta_d) {
  const double t2 = theta * theta;
  theta_d = theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
  dtheta_d = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
}

/// Fisheye: normalised (x, y) -> distorted normalised, with the Jacobian when non-null.
HEATPOSE_COMPILE_ON_USE
void fisheye_distort(const double* k, double x, double y, double* out, double* jac) {
  const double r2 = x * x + y * y, r = std::sqrt(r2);
  if (r < 1e-8) {  // cv::fisheye's threshold: the map is the identity to first order there
    out[0] = x, out[1] = y;
    if (jac) jac[0] = 1, jac[1] = 0, jac[2] = 0, jac[3] = 1;
    return;
  }
  const double theta = std::atan(r);
  double td = 0, dtd = 0;
  lens::fisheye_theta(k, theta, td, dtd);
  const double c = td / r;
  out[0] = x * c, out[1] = y * c;
  if (jac) {
    // dc/dr = (dtd dtheta/dr r - td) / r^2, dtheta/dr = 1 / (1 + r^2); d r / d x = x / r.
    const double dc = (dtd / (1 + r2) * r - td) / r2;
    const double e = dc / r;
    jac[0] = c + x * x * e, jac[1] = x * y * e, jac[2] = x * y * e, jac[3] = c + y * y * e;
  }
}

/// The first radius where r -> rho(r) stops increasing, found by a scan and bisection up to
/// `r_end`; +inf when it increases all the way. rho(r) and rho'(r) come from `f`.
template <typename F>
double monotone_limit(const F& f, double r_end) {
  double r = 0, rho = 0, drho = 0;
  while (r < r_end) {
    const double next = std::min(r_end, r + 0.004 * (1 + r));
    if (!f(next, rho, drho) || !(drho > 0)) {
      double lo = r, hi = next;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        if (f(mid, rho, drho) && drho > 0)
          lo = mid;
        else
          hi = mid;
      }
      return lo;
    }
    r = next;
  }
  return std::numeric_limits<double>::infinity();
}

/// Solves rho(r) = target for r in [0, r_max] by bisection (rho increasing there); false
/// when target is beyond rho(r_max).
template <typename F>
bool invert_radial(const F& f, double target, double r_max, double& r, double rel_tolerance = 1e-16) {
  double rho = 0, drho = 0;
  double hi = std::isfinite(r_max) ? r_max : 1.0;
  if (!std::isfinite(r_max)) {
    while (f(hi, rho, drho) && rho < target && hi < 1e6) hi *= 2;
  }
  if (!f(hi, rho, drho) || rho < target) return false;
  double lo = 0;
  for (int i = 0; i < 200 && hi - lo > rel_tolerance * (1 + hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    if (f(mid, rho, drho) && rho < target)
      lo = mid;
    else
      hi = mid;
  }
  r = 0.5 * (lo + hi);
  return true;
}

/// Newton's method on d(x) = target (distorted normalised coordinates), from (x, y), with
/// backtracking; stops when the residual is below `done` or a step no longer reduces it.
/// Returns the final residual norm (normalised units) and the Jacobian's determinant there.
template <typename Distort>
double newton(const Distort& distort, const double* target, double done, double& x, double& y, double& det) {
  double d[2], j[4];
  distort(x, y, d, j);
  double rx = d[0] - target[0], ry = d[1] - target[1];
  double res = std::sqrt(rx * rx + ry * ry);
  det = j[0] * j[3] - j[1] * j[2];
  for (int it = 0; it < 100 && res > done; ++it) {
    if (!(std::abs(det) > 1e-300)) break;
    const double sx = (j[3] * rx - j[1] * ry) / det, sy = (-j[2] * rx + j[0] * ry) / det;
    if (std::abs(sx) + std::abs(sy) <= 1e-15 * (1 + std::abs(x) + std::abs(y))) break;  // at machine precision
    double step = 1;
    bool improved = false;
    for (int h = 0; h < 20; ++h, step *= 0.5) {
      const double nx = x - step * sx, ny = y - step * sy;
      double nd[2], nj[4];
      distort(nx, ny, nd, nj);
      const double nrx = nd[0] - target[0], nry = nd[1] - target[1];
      const double nres = std::sqrt(nrx * nrx + nry * nry);
      if (nres < res) {
        x = nx, y = ny, rx = nrx, ry = nry, res = nres;
        for (int i = 0; i < 4; ++i) j[i] = nj[i];
        det = j[0] * j[3] - j[1] * j[2];
        improved = true;
        break;
      }
    }
    if (!improved) break;
  }
  return res;
}

}  // namespace lens
}  // namespace detail
}  // namespace heatpose
