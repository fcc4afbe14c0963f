// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/detail/linalg.hpp
/// Small dense decompositions written as plain loops on fixed-size Eigen storage: symmetric
/// eigen-decomposition (cyclic Jacobi), 3x3 SVD (one-sided Jacobi), Cholesky, and
/// least squares by column-pivoted Householder QR.
///
/// Why not Eigen's own: each of Eigen's fixed-size decompositions costs 3-6 s and ~300 MB of
/// compiler time per translation unit and per size (SelfAdjointEigenSolver<Matrix<12,12>>,
/// ColPivHouseholderQR<Matrix<6,6>>, LDLT<Matrix<6,6>>, JacobiSVD<Matrix3d>...), which made
/// a TU including heatpose take minutes. These loops compile in milliseconds, allocate
/// nothing, and at these sizes run as fast; Jacobi is also the more accurate method for the
/// small eigenvalues EPnP needs. Only element access of Eigen matrices is used here.
#pragma once

#include <cmath>
#include <algorithm>
#include <limits>
#include <utility>

#include <Eigen/Core>

namespace heatpose {
namespace detail {
namespace linalg {

/// m = 0, as a loop (setZero() instantiates a nullary expression per matrix type).
template <typename Scalar, int R, int C>
void set_zero(Eigen::Matrix<Scalar, R, C>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = Scalar(0);
}

/// Whether every entry is finite, as a loop.
template <typename Scalar, int R, int C>
bool all_finite(const Eigen::Matrix<Scalar, R, C>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i)
    if (!std::isfinite(m.data()[i])) return false;
  return true;
}

/// Products of fixed-size matrices as plain loops: a b, a^T b and a b^T. Each Eigen product
/// expression instantiates dozens of templates; at these sizes the loops are as fast.
template <typename Scalar, int R, int K, int C>
Eigen::Matrix<Scalar, R, C> mul(const Eigen::Matrix<Scalar, R, K>& a, const Eigen::Matrix<Scalar, K, C>& b) {
  Eigen::Matrix<Scalar, R, C> out;
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < R; ++r) {
      Scalar s = 0;
      for (int k = 0; k < K; ++k) s += a(r, k) * b(k, c);
      out(r, c) = s;
    }
  return out;
}

template <typename Scalar, int K, int R, int C>
Eigen::Matrix<Scalar, R, C> mul_tn(const Eigen::Matrix<Scalar, K, R>& a, const Eigen::Matrix<Scalar, K, C>& b) {
  Eigen::Matrix<Scalar, R, C> out;
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < R; ++r) {
      Scalar s = 0;
      for (int k = 0; k < K; ++k) s += a(k, r) * b(k, c);
      out(r, c) = s;
    }
  return out;
}

template <typename Scalar, int R, int K, int C>
Eigen::Matrix<Scalar, R, C> mul_nt(const Eigen::Matrix<Scalar, R, K>& a, const Eigen::Matrix<Scalar, C, K>& b) {
  Eigen::Matrix<Scalar, R, C> out;
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < R; ++r) {
      Scalar s = 0;
      for (int k = 0; k < K; ++k) s += a(r, k) * b(c, k);
      out(r, c) = s;
    }
  return out;
}

/// A = V diag(values) V^T for symmetric A (only the upper triangle is read): eigenvalues in
/// ascending order, eigenvectors as the columns of V (orthonormal). Cyclic Jacobi rotations
/// until every off-diagonal entry is negligible against its two diagonal entries (or below
/// eps^2 |A|_F); quadratic convergence makes that a handful of sweeps, and `max_sweeps`
/// bounds it regardless. Returns false only for non-finite input.
template <typename Scalar, int N>
bool symmetric_eigen(const Eigen::Matrix<Scalar, N, N>& matrix, Eigen::Matrix<Scalar, N, 1>& values,
                     Eigen::Matrix<Scalar, N, N>& vectors, int max_sweeps = 64) {
  static_assert(N > 0, "linalg::symmetric_eigen: fixed size only");
  Scalar a[N][N];
  for (int r = 0; r < N; ++r)
    for (int c = r; c < N; ++c) a[r][c] = a[c][r] = matrix(r, c);
  Scalar v[N][N];
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) v[r][c] = r == c ? Scalar(1) : Scalar(0);
  bool finite = true;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) finite = finite && std::isfinite(a[r][c]);
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  Scalar frobenius2 = 0;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) frobenius2 += a[r][c] * a[r][c];
  const Scalar negligible = eps * eps * std::sqrt(frobenius2);
  bool converged = !finite;
  for (int sweep = 0; sweep < max_sweeps && !converged; ++sweep) {
    converged = true;
    for (int p = 0; p < N - 1; ++p)
      for (int q = p + 1; q < N; ++q) {
        const Scalar apq = a[p][q];
        // Negligible against both diagonal entries: dropping it changes no eigenvalue by
        // more than round-off (the classical Jacobi stopping rule).
        if (std::abs(apq) <= eps * Scalar(0.5) * std::sqrt(std::abs(a[p][p]) * std::abs(a[q][q])) ||
            std::abs(apq) <= negligible) {
          a[p][q] = a[q][p] = Scalar(0);
          continue;
        }
        converged = false;
        // Rotation in the (p, q) plane zeroing a[p][q]: t = tan(phi) is the smaller root of
        // t^2 + 2 theta t - 1 = 0 with theta = cot(2 phi) = (a_qq - a_pp) / (2 a_pq).
        const Scalar theta = (a[q][q] - a[p][p]) / (Scalar(2) * apq);
        const Scalar abs_theta = std::abs(theta);
        Scalar t = abs_theta > Scalar(1) / eps
                       ? Scalar(0.5) / theta
                       : (theta >= 0 ? Scalar(1) : Scalar(-1)) / (abs_theta + std::sqrt(theta * theta + Scalar(1)));
        const Scalar c = Scalar(1) / std::sqrt(t * t + Scalar(1)), s = t * c;
        for (int k = 0; k < N; ++k) {  // A <- A J
          const Scalar akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < N; ++k) {  // A <- J^T A
          const Scalar apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        a[p][q] = a[q][p] = Scalar(0);
        for (int k = 0; k < N; ++k) {  // V <- V J
          const Scalar vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  // Ascending order (selection sort: N <= 12).
  int order[N];
  for (int i = 0; i < N; ++i) order[i] = i;
  for (int i = 0; i < N; ++i) {
    int best = i;
    for (int j = i + 1; j < N; ++j)
      if (a[order[j]][order[j]] < a[order[best]][order[best]]) best = j;
    std::swap(order[i], order[best]);
  }
  for (int i = 0; i < N; ++i) {
    values(i) = a[order[i]][order[i]];
    for (int r = 0; r < N; ++r) vectors(r, i) = v[r][order[i]];
  }
  return finite;
}

/// The longest cross product of two rows of m into `out` (unnormalised), returning its
/// squared length: for a rank-2 matrix, the direction of its kernel, from the best-conditioned
/// pair of rows.
template <typename Scalar>
Scalar longest_row_cross(const Scalar (&m)[3][3], Scalar (&out)[3]) {
  Scalar best = -1;
  for (int i = 0; i < 3; ++i) {
    const Scalar* u = m[(i + 1) % 3];
    const Scalar* w = m[(i + 2) % 3];
    const Scalar x[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const Scalar n2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    if (n2 > best) {
      best = n2;
      for (int r = 0; r < 3; ++r) out[r] = x[r];
    }
  }
  return best;
}

/// a . b for 3-vectors, summed as Eigen's a.dot(b) sums: a0 b0 + (a1 b1 + a2 b2).
template <typename Scalar>
Scalar dot3(const Eigen::Matrix<Scalar, 3, 1>& a, const Eigen::Matrix<Scalar, 3, 1>& b) {
  return a(0) * b(0) + (a(1) * b(1) + a(2) * b(2));
}

/// R x for a 3-vector stored at x.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 1> rotate3(const Eigen::Matrix<Scalar, 3, 3>& rotation, const Scalar* x) {
  Eigen::Matrix<Scalar, 3, 1> out;
  for (int r = 0; r < 3; ++r) out(r) = rotation(r, 0) * x[0] + rotation(r, 1) * x[1] + rotation(r, 2) * x[2];
  return out;
}

/// R x + t for a 3-vector stored at x: a rigid map of one point, as a loop.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 1> affine3(const Eigen::Matrix<Scalar, 3, 3>& rotation, const Scalar* x,
                                    const Eigen::Matrix<Scalar, 3, 1>& t) {
  Eigen::Matrix<Scalar, 3, 1> out;
  for (int r = 0; r < 3; ++r) out(r) = rotation(r, 0) * x[0] + rotation(r, 1) * x[1] + rotation(r, 2) * x[2] + t(r);
  return out;
}

/// det(m) = m.col(0) . (m.col(1) x m.col(2)).
template <typename Scalar>
Scalar det3(const Eigen::Matrix<Scalar, 3, 3>& m) {
  return m(0, 0) * (m(1, 1) * m(2, 2) - m(2, 1) * m(1, 2)) - m(0, 1) * (m(1, 0) * m(2, 2) - m(2, 0) * m(1, 2)) +
         m(0, 2) * (m(1, 0) * m(2, 1) - m(2, 0) * m(1, 1));
}

/// a x b, without Eigen/Geometry.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 1> cross(const Eigen::Matrix<Scalar, 3, 1>& a, const Eigen::Matrix<Scalar, 3, 1>& b) {
  return Eigen::Matrix<Scalar, 3, 1>(a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0));
}

/// h = U diag(sv) V^T for a 3x3 h: singular values descending and >= 0, U and V orthogonal
/// (U's columns for zero singular values completed by cross products). One-sided Jacobi
/// (Hestenes): plane rotations on the right orthogonalise the columns of h; their norms are
/// the singular values, to high relative accuracy. Returns false for non-finite input.
template <typename Scalar>
bool svd3(const Eigen::Matrix<Scalar, 3, 3>& h, Eigen::Matrix<Scalar, 3, 3>& u, Eigen::Matrix<Scalar, 3, 1>& sv,
          Eigen::Matrix<Scalar, 3, 3>& v) {
  Scalar w[3][3], vv[3][3];  // w[col][row]: the columns being orthogonalised
  bool finite = true;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      w[c][r] = h(r, c);
      vv[c][r] = r == c ? Scalar(1) : Scalar(0);
      finite = finite && std::isfinite(w[c][r]);
    }
  if (!finite) return false;
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  for (int sweep = 0; sweep < 64; ++sweep) {
    bool rotated = false;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        Scalar alpha = 0, beta = 0, gamma = 0;
        for (int r = 0; r < 3; ++r) {
          alpha += w[p][r] * w[p][r];
          beta += w[q][r] * w[q][r];
          gamma += w[p][r] * w[q][r];
        }
        if (gamma == Scalar(0) || std::abs(gamma) <= eps * std::sqrt(alpha * beta)) continue;
        rotated = true;
        const Scalar zeta = (beta - alpha) / (Scalar(2) * gamma);
        const Scalar t = (zeta >= 0 ? Scalar(1) : Scalar(-1)) / (std::abs(zeta) + std::sqrt(Scalar(1) + zeta * zeta));
        const Scalar c = Scalar(1) / std::sqrt(Scalar(1) + t * t), s = c * t;
        for (int r = 0; r < 3; ++r) {
          const Scalar wp = w[p][r], wq = w[q][r];
          w[p][r] = c * wp - s * wq;
          w[q][r] = s * wp + c * wq;
          const Scalar vp = vv[p][r], vq = vv[q][r];
          vv[p][r] = c * vp - s * vq;
          vv[q][r] = s * vp + c * vq;
        }
      }
    if (!rotated) break;
  }
  Scalar norms[3];
  for (int c = 0; c < 3; ++c) norms[c] = std::sqrt(w[c][0] * w[c][0] + w[c][1] * w[c][1] + w[c][2] * w[c][2]);
  int order[3] = {0, 1, 2};
  if (norms[order[0]] < norms[order[1]]) std::swap(order[0], order[1]);
  if (norms[order[1]] < norms[order[2]]) std::swap(order[1], order[2]);
  if (norms[order[0]] < norms[order[1]]) std::swap(order[0], order[1]);
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  Vector3 cols[3];
  const Scalar tiny = std::numeric_limits<Scalar>::min() / eps;
  for (int i = 0; i < 3; ++i) {
    const int c = order[i];
    sv(i) = norms[c];
    for (int r = 0; r < 3; ++r) v(r, i) = vv[c][r];
    cols[i] = Vector3(w[c][0], w[c][1], w[c][2]);
  }
  // U's columns: the normalised orthogonalised columns; those of (numerically) zero singular
  // values are completed to an orthonormal basis.
  const Scalar keep = norms[order[0]] * eps * Scalar(8);
  int rank = 0;
  for (int i = 0; i < 3; ++i)
    if (sv(i) > keep && sv(i) > tiny) rank = i + 1;
  for (int i = 0; i < rank; ++i) cols[i] /= sv(i);
  if (rank == 0) cols[0] = Vector3(1, 0, 0);
  if (rank <= 1) {
    // Any unit vector orthogonal to cols[0]: cross with the axis it is least aligned with.
    const Vector3& a = cols[0];
    const Vector3 axis = std::abs(a(0)) <= std::abs(a(1)) && std::abs(a(0)) <= std::abs(a(2)) ? Vector3(1, 0, 0)
                         : std::abs(a(1)) <= std::abs(a(2))                                   ? Vector3(0, 1, 0)
                                                                                              : Vector3(0, 0, 1);
    cols[1] = linalg::cross(a, axis).normalized();
  }
  if (rank <= 2) cols[2] = linalg::cross(cols[0], cols[1]);
  for (int i = 0; i < 3; ++i) u.col(i) = cols[i];
  return true;
}

/// The rotation nearest to `m` in the Frobenius norm (argmax over SO(3) of trace(R^T m)):
/// U diag(1, 1, det(U V^T)) V^T. Returns false for non-finite input.
template <typename Scalar>
bool nearest_rotation(const Eigen::Matrix<Scalar, 3, 3>& m, Eigen::Matrix<Scalar, 3, 3>& rotation) {
  Eigen::Matrix<Scalar, 3, 3> u, v;
  Eigen::Matrix<Scalar, 3, 1> sv;
  if (!linalg::svd3(m, u, sv, v)) return false;
  if (linalg::det3(Eigen::Matrix<Scalar, 3, 3>(u * v.transpose())) < 0) u.col(2) = -u.col(2);
  rotation = u * v.transpose();
  return true;
}

/// In-place Cholesky A = L L^T of a symmetric positive-definite matrix (lower triangle read
/// and written; the strict upper triangle is left as it was). False when a pivot is not
/// positive and finite.
template <typename Scalar, int N>
bool cholesky(Eigen::Matrix<Scalar, N, N>& a) {
  for (int j = 0; j < N; ++j) {
    Scalar d = a(j, j);
    for (int k = 0; k < j; ++k) d -= a(j, k) * a(j, k);
    if (!(d > Scalar(0)) || !std::isfinite(d)) return false;
    const Scalar ljj = std::sqrt(d);
    a(j, j) = ljj;
    for (int i = j + 1; i < N; ++i) {
      Scalar s = a(i, j);
      for (int k = 0; k < j; ++k) s -= a(i, k) * a(j, k);
      a(i, j) = s / ljj;
    }
  }
  return true;
}

/// Solves L L^T x = b in place (b becomes x), L from linalg::cholesky.
template <typename Scalar, int N, int M>
void cholesky_solve(const Eigen::Matrix<Scalar, N, N>& l, Eigen::Matrix<Scalar, N, M>& b) {
  for (int m = 0; m < b.cols(); ++m) {
    for (int i = 0; i < N; ++i) {  // L y = b
      Scalar s = b(i, m);
      for (int k = 0; k < i; ++k) s -= l(i, k) * b(k, m);
      b(i, m) = s / l(i, i);
    }
    for (int i = N - 1; i >= 0; --i) {  // L^T x = y
      Scalar s = b(i, m);
      for (int k = i + 1; k < N; ++k) s -= l(k, i) * b(k, m);
      b(i, m) = s / l(i, i);
    }
  }
}

}  // namespace linalg
}  // namespace detail
}  // namespace heatpose
