// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file sampling/detail/surface_variation.hpp
/// Kernels of point_curvature (sampling/curvature.hpp): the smallest eigenvalue of a
/// symmetric 3x3 matrix in closed form, and the surface variation of one neighbourhood.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "heatpose/core/detail/linalg.hpp"

namespace heatpose {
namespace detail {

/// Smallest eigenvalue of the symmetric matrix A = [a00 a01 a02; a01 a11 a12; a02 a12 a22],
/// to about eps * max|A_ij - tr(A)/3 delta_ij| absolute, degenerate spectra included.
///
/// With s = tr(A)/3 and h = max|A - s I|, B = (A - s I) / h has trace 0, so its eigenvalues
/// are the roots of y^3 - 3 p y - 2 q = 0 with p = tr(B^2)/6 >= 1/6 and q = det(B)/2:
///
///     y = 2 sqrt(p) cos(theta + 2 pi m / 3),  3 theta = atan2(sqrt(p^3 - q^2), q) in [0, pi],
///
/// smallest y_min = -sqrt(p) (cos theta + sqrt(3) sin theta), largest y_max = 2 sqrt(p) cos theta.
/// Near a double root these formulas lose half the digits (the root moves like sqrt of the
/// rounding of p^3 - q^2), so each eigenvalue is taken from where it is isolated:
///  - q < 0 (theta > pi/6): the smallest root is the isolated one, y_min is accurate;
///  - q >= 0: the largest is isolated (gap >= sqrt(3 p)); its eigenvector v is the longest
///    cross product of two rows of B - y_max I, and the smallest eigenvalue is that of the
///    2x2 matrix U^T B U on the orthonormal complement U of v (the stable 2x2 formula).
/// Returns s + h y. NaN input gives NaN or s.
template <typename T>
T symmetric3_smallest_eigenvalue(T a00, T a01, T a02, T a11, T a12, T a22) {
  const T shift = (a00 + a11 + a22) / T(3);
  T b[3][3] = {{a00 - shift, a01, a02}, {a01, a11 - shift, a12}, {a02, a12, a22 - shift}};
  T scale = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c) scale = std::max(scale, std::abs(b[r][c]));
  if (!(scale > T(0))) return shift;  // A = s I (or NaN)
  const T inv = T(1) / scale;
  for (auto& row : b)
    for (T& v : row) v *= inv;
  const T p = (b[0][0] * b[0][0] + b[1][1] * b[1][1] + b[2][2] * b[2][2] +
               T(2) * (b[0][1] * b[0][1] + b[0][2] * b[0][2] + b[1][2] * b[1][2])) /
              T(6);
  const T det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[1][2]) - b[0][1] * (b[0][1] * b[2][2] - b[1][2] * b[0][2]) +
                b[0][2] * (b[0][1] * b[1][2] - b[1][1] * b[0][2]);
  const T q = det / T(2);
  const T root_p = std::sqrt(p);
  const T theta = std::atan2(std::sqrt(std::max(p * p * p - q * q, T(0))), q) / T(3);
  const T cos_t = std::cos(theta), sin_t = std::sin(theta);
  const T sqrt3 = T(1.7320508075688772935274463415058724);
  if (q < T(0)) return shift + scale * (-root_p * (cos_t + sqrt3 * sin_t));

  // Eigenvector of the isolated largest root: B - y_max I has rank 2.
  const T y_max = T(2) * root_p * cos_t;
  T m[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[r][c] = b[r][c] - (r == c ? y_max : T(0));
  T v[3] = {0, 0, 0};
  const T best = linalg::longest_row_cross(m, v);
  if (!(best > T(0))) return shift + scale * (-root_p * (cos_t + sqrt3 * sin_t));  // not reached for finite A
  const T inv_norm = T(1) / std::sqrt(best);
  for (T& c : v) c *= inv_norm;
  // u = v x e_k / |v x e_k| for the axis k least aligned with v; w = v x u.
  int k = 0;
  if (std::abs(v[1]) < std::abs(v[k])) k = 1;
  if (std::abs(v[2]) < std::abs(v[k])) k = 2;
  T u[3] = {0, 0, 0};
  u[(k + 1) % 3] = v[(k + 2) % 3];
  u[(k + 2) % 3] = -v[(k + 1) % 3];
  const T inv_u = T(1) / std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  for (T& c : u) c *= inv_u;
  const T w[3] = {v[1] * u[2] - v[2] * u[1], v[2] * u[0] - v[0] * u[2], v[0] * u[1] - v[1] * u[0]};
  T bu[3], bw[3];
  for (int r = 0; r < 3; ++r) {
    bu[r] = b[r][0] * u[0] + b[r][1] * u[1] + b[r][2] * u[2];
    bw[r] = b[r][0] * w[0] + b[r][1] * w[1] + b[r][2] * w[2];
  }
  const T m00 = u[0] * bu[0] + u[1] * bu[1] + u[2] * bu[2];
  const T m01 = u[0] * bw[0] + u[1] * bw[1] + u[2] * bw[2];
  const T m11 = w[0] * bw[0] + w[1] * bw[1] + w[2] * bw[2];
  const T half_diff = (m00 - m11) / T(2);
  const T y_min = (m00 + m11) / T(2) - std::sqrt(half_diff * half_diff + m01 * m01);
  return shift + scale * y_min;
}

/// Surface variation of the n points whose coordinates are x[idx[j].position],
/// y[...], z[...] (j < n), relative to `origin` (a point of the set; shifting by it keeps
/// the sums from cancelling far from 0): with d_j = q_j - origin in double,
///
///     mean = (1/n) sum_j d_j,   C = (1/n) sum_j d_j d_j^T - mean mean^T,
///     sigma = lambda_0 / tr(C)  (0 when tr(C) <= 0), clamped to [0, 1/3].
template <typename Scalar, typename Neighbor>
double surface_variation_of(const Scalar* x, const Scalar* y, const Scalar* z, const Neighbor* idx, std::size_t n,
                            const double (&origin)[3]) {
  double s0 = 0, s1 = 0, s2 = 0, c00 = 0, c01 = 0, c02 = 0, c11 = 0, c12 = 0, c22 = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(idx[j].position);
    const double d0 = static_cast<double>(x[i]) - origin[0];
    const double d1 = static_cast<double>(y[i]) - origin[1];
    const double d2 = static_cast<double>(z[i]) - origin[2];
    s0 += d0;
    s1 += d1;
    s2 += d2;
    c00 += d0 * d0;
    c01 += d0 * d1;
    c02 += d0 * d2;
    c11 += d1 * d1;
    c12 += d1 * d2;
    c22 += d2 * d2;
  }
  const double inv = 1.0 / static_cast<double>(n);
  const double m0 = s0 * inv, m1 = s1 * inv, m2 = s2 * inv;
  c00 = c00 * inv - m0 * m0;
  c01 = c01 * inv - m0 * m1;
  c02 = c02 * inv - m0 * m2;
  c11 = c11 * inv - m1 * m1;
  c12 = c12 * inv - m1 * m2;
  c22 = c22 * inv - m2 * m2;
  const double trace = c00 + c11 + c22;
  if (!(trace > 0)) return 0.0;
  const double lambda0 = std::max(0.0, symmetric3_smallest_eigenvalue(c00, c01, c02, c11, c12, c22));
  return std::min(lambda0 / trace, 1.0 / 3.0);
}

}  // namespace detail
}  // namespace heatpose
