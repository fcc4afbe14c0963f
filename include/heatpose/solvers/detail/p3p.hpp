// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file solvers/detail/p3p.hpp
/// The P3P cores on double arrays (see solvers/p3p.hpp for the methods): Ding et al.'s solver,
/// which the public p3p(), EPnP's small-n path and RANSAC's minimal samples use, and Lambda
/// Twist.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/solvers/detail/common.hpp"

namespace heatpose {
namespace detail {
namespace solver {

// Linear algebra only P3P uses (core/detail/linalg.hpp holds what several modules share).

/// The closed-form counterpart of linalg::symmetric_eigen for 3x3 (upper triangle read):
/// ascending eigenvalues from the trigonometric solution of the characteristic cubic of the
/// shifted and scaled matrix B = (A - tr(A)/3 I) / max|A_ij - ...|, and eigenvectors as
/// kernels of B - lambda I (the largest cross product of two of its rows). The most isolated
/// eigenvalue is solved first; the second is the kernel within the plane orthogonal to it, so
/// the vectors stay orthonormal at (near-)double eigenvalues. About 5x faster than Jacobi;
/// accurate to ~eps |A| (not relatively for tiny eigenvalues: use Jacobi where that matters).
/// Returns false for non-finite input.
template <typename Scalar>
bool symmetric_eigen3_direct(const Eigen::Matrix<Scalar, 3, 3>& matrix, Eigen::Matrix<Scalar, 3, 1>& values,
                             Eigen::Matrix<Scalar, 3, 3>& vectors) {
  Scalar b[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c) b[r][c] = b[c][r] = matrix(r, c);
  const Scalar shift = (b[0][0] + b[1][1] + b[2][2]) / Scalar(3);
  Scalar scale = 0;
  for (int r = 0; r < 3; ++r) {
    b[r][r] -= shift;
    for (int c = 0; c < 3; ++c) scale = std::max(scale, std::abs(b[r][c]));
  }
  if (!std::isfinite(scale) || !std::isfinite(shift)) return false;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) vectors(r, c) = r == c ? Scalar(1) : Scalar(0);
  if (scale == Scalar(0)) {
    for (int i = 0; i < 3; ++i) values(i) = shift;
    return true;
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) b[r][c] /= scale;
  // det(B - x I) = -(x^3 - c2 x^2 + c1 x - c0); with x = c2/3 + y the depressed cubic
  // y^3 - 3 p y - 2 q = 0 has the roots 2 sqrt(p) cos(phi + 2 pi k / 3), 3 phi = atan2(., q).
  const Scalar c0 = b[0][0] * b[1][1] * b[2][2] + Scalar(2) * b[0][1] * b[0][2] * b[1][2] -
                    b[0][0] * b[1][2] * b[1][2] - b[1][1] * b[0][2] * b[0][2] - b[2][2] * b[0][1] * b[0][1];
  const Scalar c1 = b[0][0] * b[1][1] - b[0][1] * b[0][1] + b[0][0] * b[2][2] - b[0][2] * b[0][2] + b[1][1] * b[2][2] -
                    b[1][2] * b[1][2];
  const Scalar c2_3 = (b[0][0] + b[1][1] + b[2][2]) / Scalar(3);
  const Scalar p = std::max((Scalar(3) * c2_3 * c2_3 - c1) / Scalar(3), Scalar(0));
  const Scalar q = (c0 + c2_3 * (Scalar(2) * c2_3 * c2_3 - c1)) / Scalar(2);
  const Scalar disc = std::max(p * p * p - q * q, Scalar(0));
  const Scalar rho = std::sqrt(p), phi = std::atan2(std::sqrt(disc), q) / Scalar(3);
  const Scalar cs = std::cos(phi), sn = std::sin(phi), sqrt3 = Scalar(1.7320508075688772935);
  Scalar root[3] = {c2_3 - rho * (cs + sqrt3 * sn), c2_3 - rho * (cs - sqrt3 * sn), c2_3 + Scalar(2) * rho * cs};
  if (root[0] > root[1]) std::swap(root[0], root[1]);
  if (root[1] > root[2]) std::swap(root[1], root[2]);
  if (root[0] > root[1]) std::swap(root[0], root[1]);
  for (int i = 0; i < 3; ++i) values(i) = root[i] * scale + shift;
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  if (root[2] - root[0] <= eps) return true;  // B = lambda I to working precision
  // Unit kernel of m (rank 2): the longest cross product of two rows.
  auto kernel = [](const Scalar(&m)[3][3], Scalar(&out)[3]) {
    const Scalar n = std::sqrt(linalg::longest_row_cross(m, out));
    if (!(n > Scalar(0))) return false;
    for (int r = 0; r < 3; ++r) out[r] /= n;
    return true;
  };
  const int k = root[2] - root[1] > root[1] - root[0] ? 2 : 0;  // the most isolated root
  Scalar m[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[r][c] = b[r][c] - (r == c ? root[k] : Scalar(0));
  Scalar ek[3];
  if (!kernel(m, ek)) return true;
  // The middle root's vector: orthogonal to ek and to the rows of B - root[1] I (projected
  // onto the plane orthogonal to ek); any unit vector of that plane when they vanish.
  Scalar best = -1, row[3] = {0, 0, 0};
  for (int r = 0; r < 3; ++r) {
    Scalar x[3];
    for (int c = 0; c < 3; ++c) x[c] = b[r][c] - (r == c ? root[1] : Scalar(0));
    const Scalar d = x[0] * ek[0] + x[1] * ek[1] + x[2] * ek[2];
    for (int c = 0; c < 3; ++c) x[c] -= d * ek[c];
    const Scalar n2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    if (n2 > best) {
      best = n2;
      for (int c = 0; c < 3; ++c) row[c] = x[c];
    }
  }
  if (!(best > eps * eps)) {  // double root: the axis ek is least aligned with
    const int a = std::abs(ek[0]) <= std::abs(ek[1]) && std::abs(ek[0]) <= std::abs(ek[2]) ? 0
                  : std::abs(ek[1]) <= std::abs(ek[2])                                     ? 1
                                                                                           : 2;
    for (int c = 0; c < 3; ++c) row[c] = (c == a ? Scalar(1) : Scalar(0)) - ek[a] * ek[c];
  }
  Scalar e1[3] = {ek[1] * row[2] - ek[2] * row[1], ek[2] * row[0] - ek[0] * row[2], ek[0] * row[1] - ek[1] * row[0]};
  const Scalar n1 = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
  if (!(n1 > Scalar(0))) return true;
  for (int c = 0; c < 3; ++c) e1[c] /= n1;
  const Scalar em[3] = {ek[1] * e1[2] - ek[2] * e1[1], ek[2] * e1[0] - ek[0] * e1[2], ek[0] * e1[1] - ek[1] * e1[0]};
  const int other = 2 - k;
  for (int r = 0; r < 3; ++r) {
    vectors(r, k) = ek[r];
    vectors(r, 1) = e1[r];
    vectors(r, other) = em[r];
  }
  return true;
}

/// The rotation of the unit quaternion nearest to the one read from m (Shepperd's method on
/// the largest of trace and diagonal): restores orthonormality of an almost-rotation at a
/// fraction of an SVD's cost. The caller rules out matrices far from SO(3).
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 3> rotation_via_quaternion(const Eigen::Matrix<Scalar, 3, 3>& m) {
  const Scalar tr = m(0, 0) + m(1, 1) + m(2, 2);
  Scalar w, x, y, z;
  if (tr > m(0, 0) && tr > m(1, 1) && tr > m(2, 2)) {
    const Scalar s = std::sqrt(tr + Scalar(1)) * Scalar(2);
    w = s / Scalar(4), x = (m(2, 1) - m(1, 2)) / s, y = (m(0, 2) - m(2, 0)) / s, z = (m(1, 0) - m(0, 1)) / s;
  } else if (m(0, 0) >= m(1, 1) && m(0, 0) >= m(2, 2)) {
    const Scalar s = std::sqrt(Scalar(1) + m(0, 0) - m(1, 1) - m(2, 2)) * Scalar(2);
    w = (m(2, 1) - m(1, 2)) / s, x = s / Scalar(4), y = (m(0, 1) + m(1, 0)) / s, z = (m(0, 2) + m(2, 0)) / s;
  } else if (m(1, 1) >= m(2, 2)) {
    const Scalar s = std::sqrt(Scalar(1) + m(1, 1) - m(0, 0) - m(2, 2)) * Scalar(2);
    w = (m(0, 2) - m(2, 0)) / s, x = (m(0, 1) + m(1, 0)) / s, y = s / Scalar(4), z = (m(1, 2) + m(2, 1)) / s;
  } else {
    const Scalar s = std::sqrt(Scalar(1) + m(2, 2) - m(0, 0) - m(1, 1)) * Scalar(2);
    w = (m(1, 0) - m(0, 1)) / s, x = (m(0, 2) + m(2, 0)) / s, y = (m(1, 2) + m(2, 1)) / s, z = s / Scalar(4);
  }
  const Scalar n = std::sqrt(w * w + x * x + y * y + z * z);
  w /= n, x /= n, y /= n, z /= n;
  Eigen::Matrix<Scalar, 3, 3> r;
  r(0, 0) = Scalar(1) - Scalar(2) * (y * y + z * z);
  r(0, 1) = Scalar(2) * (x * y - w * z);
  r(0, 2) = Scalar(2) * (x * z + w * y);
  r(1, 0) = Scalar(2) * (x * y + w * z);
  r(1, 1) = Scalar(1) - Scalar(2) * (x * x + z * z);
  r(1, 2) = Scalar(2) * (y * z - w * x);
  r(2, 0) = Scalar(2) * (x * z - w * y);
  r(2, 1) = Scalar(2) * (y * z + w * x);
  r(2, 2) = Scalar(1) - Scalar(2) * (x * x + y * y);
  return r;
}

/// m^-1 by cofactors: the rows of the inverse are (c1 x c2, c2 x c0, c0 x c1) / det for the
/// columns c_i of m. The caller rules out a (near-)singular m.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 3> inverse3(const Eigen::Matrix<Scalar, 3, 3>& m) {
  Eigen::Matrix<Scalar, 3, 3> inv;
  for (int r = 0; r < 3; ++r) {
    const int a = (r + 1) % 3, b = (r + 2) % 3;  // row r of the inverse: c_a x c_b
    inv(r, 0) = m(1, a) * m(2, b) - m(2, a) * m(1, b);
    inv(r, 1) = m(2, a) * m(0, b) - m(0, a) * m(2, b);
    inv(r, 2) = m(0, a) * m(1, b) - m(1, a) * m(0, b);
  }
  const Scalar det = m(0, 0) * inv(0, 0) + m(1, 0) * inv(0, 1) + m(2, 0) * inv(0, 2);
  return inv / det;
}

/// The depths' Newton step, in closed form: the residuals r_ij = d_i^2 + d_j^2 - 2 m_ij d_i d_j
/// - a_ij have the Jacobian 2 [[j00, j01, 0], [j10, 0, j12], [0, j21, j22]] (rows 01, 02, 12),
/// inverted by its cofactors (its zeros leave a few products). Up to 5 steps, fewer once the
/// residuals are below 1e-13 of the squared sides.
HEATPOSE_COMPILE_ON_USE
void p3p_newton_depths(double d[3], double a01, double a02, double a12, double m01, double m02, double m12) {
  const double tolerance = 1e-13 * (a01 + a02 + a12);
  for (int it = 0; it < 5; ++it) {
    const double r0 = d[0] * d[0] + d[1] * d[1] - 2.0 * m01 * d[0] * d[1] - a01;
    const double r1 = d[0] * d[0] + d[2] * d[2] - 2.0 * m02 * d[0] * d[2] - a02;
    const double r2 = d[1] * d[1] + d[2] * d[2] - 2.0 * m12 * d[1] * d[2] - a12;
    if (std::abs(r0) + std::abs(r1) + std::abs(r2) < tolerance) return;
    const double j00 = d[0] - m01 * d[1], j01 = d[1] - m01 * d[0];
    const double j10 = d[0] - m02 * d[2], j12 = d[2] - m02 * d[0];
    const double j21 = d[1] - m12 * d[2], j22 = d[2] - m12 * d[1];
    const double det = -j00 * j12 * j21 - j01 * j10 * j22;
    if (!(std::abs(det) > 1e-300)) return;
    const double h = 0.5 / det;
    const double s0 = (-j12 * j21 * r0 - j01 * j22 * r1 + j01 * j12 * r2) * h;
    const double s1 = (-j10 * j22 * r0 + j00 * j22 * r1 - j00 * j12 * r2) * h;
    const double s2 = (j10 * j21 * r0 - j00 * j21 * r1 - j01 * j10 * r2) * h;
    if (!(std::isfinite(s0) && std::isfinite(s1) && std::isfinite(s2))) return;
    d[0] -= s0, d[1] -= s1, d[2] -= s2;
  }
}

/// Lambda Twist on three object points x[i] and unit bearings y[i] (double, camera frame).
/// Writes up to 4 poses; returns how many.
HEATPOSE_COMPILE_ON_USE
int p3p_lambda_twist(const Eigen::Vector3d x[3], const Eigen::Vector3d y[3], Pose<double> out[4]) {
  const double b12 = -2.0 * linalg::dot3(y[0], y[1]);
  const double b13 = -2.0 * linalg::dot3(y[0], y[2]);
  const double b23 = -2.0 * linalg::dot3(y[1], y[2]);
  Eigen::Vector3d d12, d13, d23;
  for (int r = 0; r < 3; ++r) {
    d12(r) = x[0](r) - x[1](r);
    d13(r) = x[0](r) - x[2](r);
    d23(r) = x[1](r) - x[2](r);
  }
  const Eigen::Vector3d n = linalg::cross(d12, d13);
  const double a12 = linalg::dot3(d12, d12), a13 = linalg::dot3(d13, d13), a23 = linalg::dot3(d23, d23);
  const double extent = std::max(a12, std::max(a13, a23));
  if (!(extent > 0) || !(linalg::dot3(n, n) > 1e-20 * extent * extent)) return 0;  // coincident / collinear

  // D1 - g D2 = P + g Q with D1 = a23 M12 - a12 M23, D2 = a23 M13 - a13 M23, where
  // lambda^T Mij lambda = lambda_i^2 + lambda_j^2 + bij lambda_i lambda_j.
  Eigen::Matrix3d p, q;
  p(0, 0) = a23, p(0, 1) = 0.5 * a23 * b12, p(0, 2) = 0;
  p(1, 0) = 0.5 * a23 * b12, p(1, 1) = a23 - a12, p(1, 2) = -0.5 * a12 * b23;
  p(2, 0) = 0, p(2, 1) = -0.5 * a12 * b23, p(2, 2) = -a12;
  q(0, 0) = -a23, q(0, 1) = 0, q(0, 2) = -0.5 * a23 * b13;
  q(1, 0) = 0, q(1, 1) = a13, q(1, 2) = 0.5 * a13 * b23;
  q(2, 0) = -0.5 * a23 * b13, q(2, 1) = 0.5 * a13 * b23, q(2, 2) = a13 - a23;
  // det(P + g Q) = c3 g^3 + c2 g^2 + c1 g + c0, by multilinearity in the columns.
  auto det_cols = [](const Eigen::Matrix3d& c0, const Eigen::Matrix3d& c1, const Eigen::Matrix3d& c2) {
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r) m(r, 0) = c0(r, 0), m(r, 1) = c1(r, 1), m(r, 2) = c2(r, 2);
    return linalg::det3(m);
  };
  const double k3 = linalg::det3(q), k0 = linalg::det3(p);
  const double k1 = det_cols(q, p, p) + det_cols(p, q, p) + det_cols(p, p, q);
  const double k2 = det_cols(p, q, q) + det_cols(q, p, q) + det_cols(q, q, p);
  double roots[3];
  int num_roots = 0;
  if (std::abs(k3) >= 1e-12 * (std::abs(k0) + std::abs(k1) + std::abs(k2))) {
    num_roots = solver::cubic_roots(k2 / k3, k1 / k3, k0 / k3, roots);
  } else if (std::abs(k0) > 0) {
    // Leading coefficient vanishes: solve for 1/g instead.
    double inv[3];
    const int m = solver::cubic_roots(k1 / k0, k2 / k0, k3 / k0, inv);
    for (int i = 0; i < m; ++i)
      if (std::abs(inv[i]) > 1e-300) roots[num_roots++] = 1.0 / inv[i];
  }
  if (num_roots == 0) return 0;

  double depths[4][3];
  int num_depths = 0;
  // The largest root gives the best-conditioned pair of planes (Persson and Nordberg);
  // other real roots are tried only when it yields no real split.
  for (int r = 0; r < num_roots && num_depths == 0; ++r) {
    const double g = roots[r];
    Eigen::Matrix3d d0;
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < 3; ++i) d0(i, c) = p(i, c) + g * q(i, c);
    // Closed form: RANSAC calls this for every P3P sample (Jacobi is ~30% slower there).
    Eigen::Vector3d ev;
    Eigen::Matrix3d vecs;
    if (!symmetric_eigen3_direct(d0, ev, vecs)) continue;
    // The eigenvalue closest to zero is the pencil's null direction; the other two must have
    // opposite signs for the degenerate conic to be two real planes.
    int zero = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(ev(k)) < std::abs(ev(zero))) zero = k;
    int i0 = (zero + 1) % 3, i1 = (zero + 2) % 3;
    if (std::abs(ev(i1)) > std::abs(ev(i0))) std::swap(i0, i1);
    if (!(ev(i0) * ev(i1) < 0)) continue;
    const double v = std::sqrt(-ev(i1) / ev(i0));
    const double e0[3] = {vecs(0, i0), vecs(1, i0), vecs(2, i0)};
    const double e1[3] = {vecs(0, i1), vecs(1, i1), vecs(2, i1)};
    for (int sign = -1; sign <= 1; sign += 2) {
      // Plane: (e0 - s e1) . lambda = 0  =>  lambda1 = w0 lambda2 + w1 lambda3.
      const double s = sign * v;
      const double den = s * e1[0] - e0[0];
      if (std::abs(den) < 1e-14) continue;
      const double w2 = 1.0 / den;
      const double w0 = (e0[1] - s * e1[1]) * w2;
      const double w1 = (e0[2] - s * e1[2]) * w2;
      // a13 * eq12 - a12 * eq13 with lambda3 = tau lambda2: a tau^2 + b tau + c = 0.
      const double qa = (a13 - a12) * w1 * w1 - a12 * b13 * w1 - a12;
      const double qb = a13 * b12 * w1 - a12 * b13 * w0 + 2.0 * w0 * w1 * (a13 - a12);
      const double qc = (a13 - a12) * w0 * w0 + a13 * b12 * w0 + a13;
      double taus[2];
      int num_tau = 0;
      if (std::abs(qa) > 1e-14 * (std::abs(qb) + std::abs(qc))) {
        const double disc = qb * qb - 4.0 * qa * qc;
        if (disc < 0) continue;
        const double sq = std::sqrt(disc);
        const double qq = -0.5 * (qb + (qb >= 0 ? sq : -sq));  // cancellation-free
        taus[num_tau++] = qq / qa;
        if (qq != 0) taus[num_tau++] = qc / qq;
      } else if (qb != 0) {
        taus[num_tau++] = -qc / qb;
      }
      for (int k = 0; k < num_tau; ++k) {
        const double tau = taus[k];
        if (!(tau > 0)) continue;
        const double dd = a23 / (tau * (b23 + tau) + 1.0);
        if (!(dd > 0)) continue;
        const double l2 = std::sqrt(dd);
        const double l3 = tau * l2;
        const double l1 = w0 * l2 + w1 * l3;
        if (!(l1 > 0) || num_depths >= 4) continue;
        depths[num_depths][0] = l1;
        depths[num_depths][1] = l2;
        depths[num_depths][2] = l3;
        ++num_depths;
      }
    }
  }

  Eigen::Matrix3d xm;
  for (int r = 0; r < 3; ++r) xm(r, 0) = d12(r), xm(r, 1) = d13(r), xm(r, 2) = n(r);
  const Eigen::Matrix3d x_inv = inverse3(xm);
  int count = 0;
  for (int k = 0; k < num_depths; ++k) {
    double l[3] = {depths[k][0], depths[k][1], depths[k][2]};
    solver::p3p_newton_depths(l, a12, a13, a23, -0.5 * b12, -0.5 * b13, -0.5 * b23);  // b_ij = -2 y_i . y_j
    if (!(l[0] > 0 && l[1] > 0 && l[2] > 0) || !(std::isfinite(l[0]) && std::isfinite(l[1]) && std::isfinite(l[2])))
      continue;
    Eigen::Vector3d p1, e12, e13;
    for (int i = 0; i < 3; ++i) {
      p1(i) = l[0] * y[0](i);
      e12(i) = p1(i) - l[1] * y[1](i);
      e13(i) = p1(i) - l[2] * y[2](i);
    }
    const Eigen::Vector3d e3 = linalg::cross(e12, e13);
    Eigen::Matrix3d ym;
    for (int i = 0; i < 3; ++i) ym(i, 0) = e12(i), ym(i, 1) = e13(i), ym(i, 2) = e3(i);
    const Eigen::Matrix3d r = linalg::mul(ym, x_inv);
    // With the depths polished the triangle map is a rotation up to round-off; a unit
    // quaternion restores orthonormality cheaply. Far-off maps are not solutions.
    const Eigen::Matrix3d rtr = linalg::mul_tn(r, r);
    double off = 0;
    bool finite = true;
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < 3; ++i) {
        finite = finite && std::isfinite(r(i, c));
        off = std::max(off, std::abs(rtr(i, c) - (i == c ? 1.0 : 0.0)));
      }
    if (!finite || !(off <= 1e-3)) continue;
    out[count].R = rotation_via_quaternion(r);
    const Eigen::Vector3d rx = linalg::rotate3(out[count].R, x[0].data());
    for (int i = 0; i < 3; ++i) out[count].t(i) = p1(i) - rx(i);
    ++count;
  }
  return count;
}

/// Ding, Yang, Larsson, Sattler and Kukelova's P3P ("Revisiting the P3P Problem", CVPR 2023)
/// on three object points x[i] and unit bearings y[i] (double, camera frame). Writes up to 4
/// poses; returns how many.
///
/// The points are ordered so that the side between points 1 and 2 is the longest (a, b <= 1
/// below). Dividing the depth equations by that side's, the forms
///     F1(d) = Q01(d) - a Q12(d),  F2(d) = Q02(d) - b Q12(d),   a = a01 / a12, b = a02 / a12,
/// with Q_ij(d) = d_i^2 + d_j^2 - 2 m_ij d_i d_j (m_ij = y_i . y_j), vanish at every solution.
/// A real root s of the cubic det(F1 + s F2) = 0 (solved for 1 / s when that is better scaled)
/// makes M = F1 + s F2 degenerate; where the problem has real solutions M is a pair of planes
/// p . d = 0 and q . d = 0 through the origin, split without an eigen-decomposition: with n n^T
/// = -adj(M) (n the null vector), M - [n]_x = 2 p q^T. On each plane one of the forms is a
/// binary quadratic in two depths, whose roots give the depths' ratios; Q12 = a12 gives the
/// scale, Newton polishes the depths and the pose maps the object triangle onto the camera's.
/// With three real roots of the cubic, another is tried when the first member has no real
/// planes.
HEATPOSE_COMPILE_ON_USE
int p3p_ding(const Eigen::Vector3d x_in[3], const Eigen::Vector3d y_in[3], Pose<double> out[4]) {
  // The longest side between points 1 and 2 (the poses do not depend on the order).
  double side[3];  // side[k]: the squared side opposite point k
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    double s2 = 0;
    for (int r = 0; r < 3; ++r) s2 += (x_in[i](r) - x_in[j](r)) * (x_in[i](r) - x_in[j](r));
    side[k] = s2;
  }
  const int first = side[0] >= side[1] && side[0] >= side[2] ? 0 : (side[1] >= side[2] ? 1 : 2);
  const int order[3] = {first, (first + 1) % 3, (first + 2) % 3};
  const double* X[3] = {x_in[order[0]].data(), x_in[order[1]].data(), x_in[order[2]].data()};
  const double* y[3] = {y_in[order[0]].data(), y_in[order[1]].data(), y_in[order[2]].data()};
  const double a12 = side[order[0]], a02 = side[order[1]], a01 = side[order[2]];
  Eigen::Vector3d e01, e02;
  for (int r = 0; r < 3; ++r) e01(r) = X[0][r] - X[1][r], e02(r) = X[0][r] - X[2][r];
  const Eigen::Vector3d normal = linalg::cross(e01, e02);
  if (!(a12 > 0) || !(linalg::dot3(normal, normal) > 1e-20 * a12 * a12)) return 0;  // coincident / collinear
  const double m01 = y[0][0] * y[1][0] + y[0][1] * y[1][1] + y[0][2] * y[1][2];
  const double m02 = y[0][0] * y[2][0] + y[0][1] * y[2][1] + y[0][2] * y[2][2];
  const double m12 = y[1][0] * y[2][0] + y[1][1] * y[2][1] + y[1][2] * y[2][2];
  const double a = a01 / a12, b = a02 / a12;
  const double f1[3][3] = {{1.0, -m01, 0.0}, {-m01, 1.0 - a, a * m12}, {0.0, a * m12, -a}};
  const double f2[3][3] = {{1.0, 0.0, -m02}, {0.0, -b, b * m12}, {-m02, b * m12, 1.0 - b}};
  // det(F1 + s F2) = k3 s^3 + k2 s^2 + k1 s + k0 (expanded symbolically).
  const double u01 = 1.0 - m01 * m01, u02 = 1.0 - m02 * m02, u12 = 1.0 - m12 * m12, w = m01 * m02 * m12;
  const double k3 = -b * (u02 - b * u12);
  const double k0 = -a * (u01 - a * u12);
  const double k2 = 2.0 * a * b * u12 - a * u02 - b * b * (m12 * m12 - 1.0) + 2.0 * b * w - 2.0 * b + u02;
  const double k1 = a * a * u12 + 2.0 * a * b * u12 + 2.0 * a * w - 2.0 * a - b * u01 + u01;
  // The pencil written as G + t H, monic in t: (F1, F2, s) or, when the cubic's leading
  // coefficient is the smaller end, (F2, F1, 1 / s) with the coefficients reversed.
  const bool reversed = std::abs(k3) < std::abs(k0);
  const double lead = reversed ? k0 : k3;
  if (!(std::abs(lead) > 1e-14 * (std::abs(k0) + std::abs(k1) + std::abs(k2) + std::abs(k3)))) return 0;
  const double c2 = (reversed ? k1 : k2) / lead, c1 = (reversed ? k2 : k1) / lead, c0 = (reversed ? k3 : k0) / lead;
  const double(&g)[3][3] = reversed ? f2 : f1;
  const double(&h)[3][3] = reversed ? f1 : f2;
  // The cubic's real roots: Cardano's one, or the trigonometric three (computed on demand).
  const double cq = (3.0 * c1 - c2 * c2) / 9.0, cr = (9.0 * c2 * c1 - 27.0 * c0 - 2.0 * c2 * c2 * c2) / 54.0;
  const double disc = cq * cq * cq + cr * cr, shift = -c2 / 3.0;
  const int num_roots = disc > 0 ? 1 : 3;
  double mq = 0, phi = 0;
  if (num_roots == 3) {
    mq = std::sqrt(std::max(0.0, -cq));
    const double denom = mq * mq * mq;
    phi = std::acos(denom > 0 ? std::max(-1.0, std::min(1.0, cr / denom)) : 0.0) / 3.0;
  }
  double depths[4][3];
  int num_depths = 0;
  for (int root = 0; root < num_roots && num_depths == 0; ++root) {
    double t;
    if (num_roots == 1) {
      // Cardano: t = shift + A + B with A^3, B^3 = cr +- sqrt(disc) and A B = -cq; A takes the
      // sign of cr (no cancellation), B follows from the product (one cube root, not two).
      const double sq = std::sqrt(disc);
      const double big = std::cbrt(cr >= 0 ? cr + sq : cr - sq);
      t = shift + big + (big != 0 ? -cq / big : 0.0);
    } else {
      t = shift + 2.0 * mq * std::cos(phi - 2.0943951023931954923 * root);
    }
    {  // one Newton step polishes the closed form
      const double f = ((t + c2) * t + c1) * t + c0, df = (3.0 * t + 2.0 * c2) * t + c1;
      const double next = df != 0 ? t - f / df : t;
      if (std::isfinite(next)) t = next;
    }
    double m[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] = g[i][j] + t * h[i][j];
    // -adj(M) = n n^T: its largest diagonal entry gives n's best-conditioned column.
    const double diag[3] = {m[1][2] * m[1][2] - m[1][1] * m[2][2], m[0][2] * m[0][2] - m[0][0] * m[2][2],
                            m[0][1] * m[0][1] - m[0][0] * m[1][1]};
    const int kd = diag[0] >= diag[1] && diag[0] >= diag[2] ? 0 : (diag[1] >= diag[2] ? 1 : 2);
    if (!(diag[kd] > 0)) continue;  // a definite member: no real planes
    double col[3];                  // column kd of -adj(M)
    {
      const int i = (kd + 1) % 3, j = (kd + 2) % 3;
      col[kd] = diag[kd];
      col[i] = m[i][kd] * m[j][j] - m[i][j] * m[j][kd];  // -cofactor, by the symmetric minors
      col[j] = m[j][kd] * m[i][i] - m[j][i] * m[i][kd];
    }
    const double inv_norm = 1.0 / std::sqrt(diag[kd]);
    const double nv[3] = {col[0] * inv_norm, col[1] * inv_norm, col[2] * inv_norm};
    // B = M - [n]_x = 2 p q^T: p is B's largest column, q its largest row.
    const double bm[3][3] = {{m[0][0], m[0][1] + nv[2], m[0][2] - nv[1]},
                             {m[1][0] - nv[2], m[1][1], m[1][2] + nv[0]},
                             {m[2][0] + nv[1], m[2][1] - nv[0], m[2][2]}};
    // |B_ij| = 2 |p_i| |q_j| is largest at the row of largest |p_i| and the column of largest
    // |q_j|: the row and the column with the largest sums of |B_ij|.
    double row_sum[3], col_sum[3];
    for (int i = 0; i < 3; ++i) {
      row_sum[i] = std::abs(bm[i][0]) + std::abs(bm[i][1]) + std::abs(bm[i][2]);
      col_sum[i] = std::abs(bm[0][i]) + std::abs(bm[1][i]) + std::abs(bm[2][i]);
    }
    const int bi = row_sum[0] >= row_sum[1] && row_sum[0] >= row_sum[2] ? 0 : (row_sum[1] >= row_sum[2] ? 1 : 2);
    const int bj = col_sum[0] >= col_sum[1] && col_sum[0] >= col_sum[2] ? 0 : (col_sum[1] >= col_sum[2] ? 1 : 2);
    const double planes[2][3] = {{bm[0][bj], bm[1][bj], bm[2][bj]}, {bm[bi][0], bm[bi][1], bm[bi][2]}};
    // On the planes G = -t H: the form of the two with the larger scale.
    const double(&form)[3][3] = std::abs(t) <= 1.0 ? h : g;
    for (const auto& l : planes) {
      // d_k = w_u d_u + w_v d_v, k the plane's largest coefficient.
      const int kk = std::abs(l[0]) >= std::abs(l[1]) && std::abs(l[0]) >= std::abs(l[2])
                         ? 0
                         : (std::abs(l[1]) >= std::abs(l[2]) ? 1 : 2);
      if (!(std::abs(l[kk]) > 0)) continue;
      const int u = (kk + 1) % 3, v = (kk + 2) % 3;
      // d = d_u e_u + d_v e_v on the plane, e_u = (unit u) + al (unit kk), e_v likewise with be:
      // the form there is r00 d_u^2 + 2 r01 d_u d_v + r11 d_v^2.
      const double al = -l[u] / l[kk], be = -l[v] / l[kk];
      const double fkk = form[kk][kk], fuk = form[u][kk], fvk = form[v][kk];
      const double r00 = form[u][u] + al * (2.0 * fuk + al * fkk);
      const double r01 = form[u][v] + al * fvk + be * (fuk + al * fkk);
      const double r11 = form[v][v] + be * (2.0 * fvk + be * fkk);
      const double dq = r01 * r01 - r00 * r11;
      if (!(dq >= 0)) continue;
      const double qq = -(r01 + (r01 >= 0 ? std::sqrt(dq) : -std::sqrt(dq)));
      // The roots d_u : d_v = qq : r00 and r11 : qq, homogeneous (no division by r00 or qq).
      const double ratios[2][2] = {{qq, r00}, {r11, qq}};
      for (const auto& uv : ratios) {
        double dir[3];
        dir[u] = uv[0], dir[v] = uv[1], dir[kk] = uv[0] * al + uv[1] * be;
        if (dir[0] < 0 && dir[1] < 0 && dir[2] < 0)
          for (double& c : dir) c = -c;
        if (!(dir[0] > 0 && dir[1] > 0 && dir[2] > 0)) continue;  // depths in front of the camera
        const double q12 = dir[1] * dir[1] + dir[2] * dir[2] - 2.0 * m12 * dir[1] * dir[2];
        if (!(q12 > 0) || num_depths >= 4) continue;
        const double scale = std::sqrt(a12 / q12);
        if (!std::isfinite(scale)) continue;
        for (int i = 0; i < 3; ++i) depths[num_depths][i] = scale * dir[i];
        ++num_depths;
      }
    }
  }

  Eigen::Matrix3d xm;
  for (int r = 0; r < 3; ++r) xm(r, 0) = e01(r), xm(r, 1) = e02(r), xm(r, 2) = normal(r);
  const Eigen::Matrix3d x_inv = inverse3(xm);
  int count = 0;
  for (int k = 0; k < num_depths; ++k) {
    double d[3] = {depths[k][0], depths[k][1], depths[k][2]};
    p3p_newton_depths(d, a01, a02, a12, m01, m02, m12);
    if (!(d[0] > 0 && d[1] > 0 && d[2] > 0) || !(std::isfinite(d[0]) && std::isfinite(d[1]) && std::isfinite(d[2])))
      continue;
    Eigen::Vector3d p0, c01, c02;
    for (int i = 0; i < 3; ++i) {
      p0(i) = d[0] * y[0][i];
      c01(i) = p0(i) - d[1] * y[1][i];
      c02(i) = p0(i) - d[2] * y[2][i];
    }
    const Eigen::Vector3d c3 = linalg::cross(c01, c02);
    // R = [c01 c02 c3] X^-1, written out (at -O2 the generic product's loops stay loops).
    Eigen::Matrix3d rot;
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) rot(i, c) = c01(i) * x_inv(0, c) + c02(i) * x_inv(1, c) + c3(i) * x_inv(2, c);
    // Polished depths make the triangle map a rotation up to round-off; a unit quaternion
    // restores orthonormality when it is visibly off. Far-off maps are not solutions. The
    // six distinct entries of R^T R - I:
    const auto dot_cols = [&rot](int ca, int cb) {
      return rot(0, ca) * rot(0, cb) + rot(1, ca) * rot(1, cb) + rot(2, ca) * rot(2, cb);
    };
    const double off = std::max(std::max(std::max(std::abs(dot_cols(0, 0) - 1.0), std::abs(dot_cols(1, 1) - 1.0)),
                                         std::max(std::abs(dot_cols(2, 2) - 1.0), std::abs(dot_cols(0, 1)))),
                                std::max(std::abs(dot_cols(0, 2)), std::abs(dot_cols(1, 2))));
    if (!(off <= 1e-3)) continue;  // NaN (a non-finite map) fails too
    if (off > 1e-12) rot = rotation_via_quaternion(rot);
    out[count].R = rot;
    const Eigen::Vector3d rx = linalg::rotate3(rot, X[0]);
    for (int i = 0; i < 3; ++i) out[count].t(i) = p0(i) - rx(i);
    ++count;
  }
  return count;
}

}  // namespace solver
}  // namespace detail
}  // namespace heatpose
