// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file solvers/detail/epnp.hpp
/// The EPnP core (Lepetit, Moreno-Noguer and Fua, IJCV 2009) on raw double arrays, so that
/// both the public `epnp()` and RANSAC's minimal EPnP hypotheses use it without copies.
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

#include "heatpose/core/detail/linalg.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/solvers/detail/common.hpp"
#include "heatpose/solvers/detail/p3p.hpp"

namespace heatpose {
namespace detail {
namespace solver {

// Linear algebra only EPnP uses (core/detail/linalg.hpp holds what several modules share).

/// The inverse of the lower-triangular L (from linalg::cholesky); the result is lower
/// triangular with zeros above the diagonal.
template <typename Scalar, int N>
Eigen::Matrix<Scalar, N, N> lower_inverse(const Eigen::Matrix<Scalar, N, N>& l) {
  Eigen::Matrix<Scalar, N, N> inv;
  for (int c = 0; c < N; ++c)
    for (int r = 0; r < N; ++r) {
      if (r < c) {
        inv(r, c) = Scalar(0);
        continue;
      }
      Scalar s = r == c ? Scalar(1) : Scalar(0);
      for (int k = c; k < r; ++k) s -= l(r, k) * inv(k, c);
      inv(r, c) = s / l(r, r);
    }
  return inv;
}

/// Least-squares solution of A x = b (R >= C, or underdetermined with zeros in the free
/// unknowns) by Householder QR with column pivoting: the basic solution, in which the
/// unknowns of columns whose pivot falls below C * eps * |largest pivot| are zero (the rank
/// rule of Eigen's ColPivHouseholderQR). Returns the numerical rank.
template <typename Scalar, int R, int C>
int least_squares(const Eigen::Matrix<Scalar, R, C>& matrix, const Eigen::Matrix<Scalar, R, 1>& rhs,
                  Eigen::Matrix<Scalar, C, 1>& x) {
  constexpr int D = R < C ? R : C;
  Scalar a[R][C];
  Scalar b[R];
  for (int r = 0; r < R; ++r) {
    b[r] = rhs(r);
    for (int c = 0; c < C; ++c) a[r][c] = matrix(r, c);
  }
  int perm[C];
  Scalar norm2[C];
  for (int c = 0; c < C; ++c) {
    perm[c] = c;
    norm2[c] = 0;
    for (int r = 0; r < R; ++r) norm2[c] += a[r][c] * a[r][c];
  }
  Scalar diag[D];
  Scalar max_pivot = 0;
  for (int k = 0; k < D; ++k) {
    // Pivot: the remaining column of largest norm (recomputed: sizes are tiny and this
    // avoids the downdating cancellation).
    int best = k;
    for (int c = k; c < C; ++c) {
      norm2[c] = 0;
      for (int r = k; r < R; ++r) norm2[c] += a[r][c] * a[r][c];
      if (norm2[c] > norm2[best]) best = c;
    }
    if (best != k) {
      for (int r = 0; r < R; ++r) std::swap(a[r][k], a[r][best]);
      std::swap(perm[k], perm[best]);
      std::swap(norm2[k], norm2[best]);
    }
    const Scalar norm = std::sqrt(norm2[k]);
    if (!(norm > Scalar(0))) {
      for (int j = k; j < D; ++j) diag[j] = 0;
      break;
    }
    // Householder reflector H = I - 2 v v^T / (v^T v) mapping column k below row k onto
    // alpha e_k, alpha of opposite sign to a[k][k] (no cancellation).
    const Scalar alpha = a[k][k] > 0 ? -norm : norm;
    Scalar vvec[R];
    for (int r = k; r < R; ++r) vvec[r] = a[r][k];
    vvec[k] -= alpha;
    Scalar vtv = 0;
    for (int r = k; r < R; ++r) vtv += vvec[r] * vvec[r];
    if (vtv > Scalar(0)) {
      for (int c = k + 1; c < C; ++c) {
        Scalar dot = 0;
        for (int r = k; r < R; ++r) dot += vvec[r] * a[r][c];
        const Scalar f = Scalar(2) * dot / vtv;
        for (int r = k; r < R; ++r) a[r][c] -= f * vvec[r];
      }
      Scalar dot = 0;
      for (int r = k; r < R; ++r) dot += vvec[r] * b[r];
      const Scalar f = Scalar(2) * dot / vtv;
      for (int r = k; r < R; ++r) b[r] -= f * vvec[r];
    }
    a[k][k] = alpha;
    for (int r = k + 1; r < R; ++r) a[r][k] = 0;
    diag[k] = alpha;
    if (k == 0) max_pivot = std::abs(alpha);
  }
  const Scalar threshold = std::numeric_limits<Scalar>::epsilon() * Scalar(D) * max_pivot;
  int rank = 0;
  while (rank < D && std::abs(diag[rank]) > threshold) ++rank;
  Scalar z[C];
  for (int c = 0; c < C; ++c) z[c] = 0;
  for (int i = rank - 1; i >= 0; --i) {
    Scalar s = b[i];
    for (int c = i + 1; c < rank; ++c) s -= a[i][c] * z[c];
    z[i] = s / a[i][i];
  }
  for (int c = 0; c < C; ++c) x(perm[c]) = z[c];
  return rank;
}

enum class EpnpFailure { None, TooFew, Coincident, Collinear, NoSolution, BehindCamera };

inline const char* to_string(EpnpFailure f) {
  switch (f) {
    case EpnpFailure::None: return "ok";
    case EpnpFailure::TooFew: return "needs at least 4 correspondences";
    case EpnpFailure::Coincident: return "object points are coincident";
    case EpnpFailure::Collinear: return "object points are collinear (pose not unique)";
    case EpnpFailure::NoSolution: return "no finite solution (degenerate image points)";
    case EpnpFailure::BehindCamera: return "most points end up behind the camera";
  }
  return "unknown";
}

/// What EPnP used, for tests and diagnostics.
struct EpnpInfo {
  bool planar = false;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< of the object points
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();    ///< thinnest principal axis (plane normal when planar)
  int best_candidate = -1;                             ///< winner: 0..3 = beta approximation N=1..4, 4 = P3P (n <= 5)
  double reprojection_rms = 0;                         ///< in normalised image units
};

/// Sum of squared reprojection errors in normalised units (a large constant per point at or
/// behind the camera) and the number of points in front.
HEATPOSE_COMPILE_ON_USE
double normalized_reprojection(const double* x, const double* uv, int n, const Pose<double>& pose, int* in_front_out) {
  double err = 0;
  int in_front = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = linalg::affine3(pose.R, x + 3 * i, pose.t);
    if (p(2) > 0) {
      ++in_front;
      const double ex = p(0) / p(2) - uv[2 * i], ey = p(1) / p(2) - uv[2 * i + 1];
      err += ex * ex + ey * ey;
    } else {
      err += 1e6;  // any pose with points behind loses to one without
    }
  }
  if (in_front_out) *in_front_out = in_front;
  return err;
}

/// The barycentric map of one EPnP problem: alpha(X) = [1 - sum(a); a], a = lin (X - c0), so
/// that X = cw alpha(X) for points in the span of the control points cw (exactly for the
/// general model; up to the out-of-plane residue for the planar one).
template <int NCP>
struct EpnpBarycentric {
  static constexpr int kControlPoints = NCP;
  Eigen::Matrix<double, 3, NCP> cw;
  Eigen::Vector3d c0;  ///< centroid of the object points
  double spread = 0;   ///< sum_i |X_i - c0|^2
  Eigen::Matrix<double, NCP - 1, 3> lin;

  Eigen::Matrix<double, NCP, 1> operator()(const double* x) const {
    const double d0 = x[0] - c0(0), d1 = x[1] - c0(1), d2 = x[2] - c0(2);
    Eigen::Matrix<double, NCP, 1> alpha;
    double sum = 0;
    for (int k = 0; k + 1 < NCP; ++k) {
      alpha(k + 1) = lin(k, 0) * d0 + lin(k, 1) * d1 + lin(k, 2) * d2;
      sum += alpha(k + 1);
    }
    alpha(0) = 1.0 - sum;
    return alpha;
  }
};

/// The sums EPnP needs, all O(n) in one pass. With B_i = [1 0 -x; 0 1 -y; -x -y x^2 + y^2],
/// block (j, k) of M^T M is sum_i a_ij a_ik B_i, so s1, sx, sy, sr (sum a a^T weighted by 1,
/// u, v, u^2 + v^2) give all of it; sum_a and sum_ax are the moments of the final rigid fit.
template <int NCP>
struct EpnpMoments {
  Eigen::Matrix<double, NCP, NCP> s1, sx, sy, sr;
  Eigen::Matrix<double, NCP, 1> sum_a;
  Eigen::Matrix<double, NCP, 3> sum_ax;
};

template <int NCP>
EpnpMoments<NCP> epnp_moments(const double* x, const double* uv, int n, const EpnpBarycentric<NCP>& bary) {
  using VecC = Eigen::Matrix<double, NCP, 1>;
  EpnpMoments<NCP> m;
  linalg::set_zero(m.s1);
  linalg::set_zero(m.sx);
  linalg::set_zero(m.sy);
  linalg::set_zero(m.sr);
  linalg::set_zero(m.sum_a);
  linalg::set_zero(m.sum_ax);
  for (int i = 0; i < n; ++i) {
    const VecC a = bary(x + 3 * i);
    const double u = uv[2 * i], v = uv[2 * i + 1];
    const double r = u * u + v * v;
    for (int c = 0; c < NCP; ++c)
      for (int k = 0; k < NCP; ++k) {
        const double aa = a(k) * a(c);
        m.s1(k, c) += aa;
        m.sx(k, c) += u * aa;
        m.sy(k, c) += v * aa;
        m.sr(k, c) += r * aa;
      }
    for (int k = 0; k < NCP; ++k) m.sum_a(k) += a(k);
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < NCP; ++k) m.sum_ax(k, c) += a(k) * x[3 * i + c];
  }
  return m;
}

/// The null space of M^T M, reduced (the default null-space policy of solver::epnp): for
/// given depths z of the control points, the x and y parts minimising |M c|^2 are P_x z and
/// P_y z (P_x = s1^-1 sx, P_y = s1^-1 sy), leaving the Schur complement S = sr - sx P_x -
/// sy P_y on z. s1 is well conditioned (the barycentric coordinates are whitened per axis),
/// so the 3NCP x 3NCP eigenproblem of the paper becomes the NCP x NCP generalised one
/// S z = lambda G z with G = I + P_x^T P_x + P_y^T P_y: the Rayleigh quotient |M c|^2 / |c|^2
/// on that subspace. Its eigenvectors, smallest first, play the role of EPnP's null
/// vectors; the exact solution lies in their span. (The tests compare it with the published
/// full eigen-decomposition.)
struct EpnpReducedNullSpace {
  template <int NCP>
  bool operator()(const EpnpMoments<NCP>& m, Eigen::Matrix<double, 3 * NCP, NCP>& nullv) const {
    using MatC = Eigen::Matrix<double, NCP, NCP>;
    MatC s1_l = m.s1;
    if (!linalg::cholesky(s1_l)) return false;
    MatC px = m.sx, py = m.sy;
    linalg::cholesky_solve(s1_l, px);
    linalg::cholesky_solve(s1_l, py);
    const MatC sxpx = linalg::mul(m.sx, px), sypy = linalg::mul(m.sy, py);
    const MatC pxpx = linalg::mul_tn(px, px), pypy = linalg::mul_tn(py, py);
    MatC schur, gram;
    for (int c = 0; c < NCP; ++c)
      for (int r = 0; r < NCP; ++r) {
        schur(r, c) = m.sr(r, c) - sxpx(r, c) - sypy(r, c);
        gram(r, c) = (r == c ? 1.0 : 0.0) + pxpx(r, c) + pypy(r, c);
      }
    // S z = lambda G z through G = L L^T: (L^-1 S L^-T) y = lambda y, z = L^-T y. G >= I, so
    // the explicit inverse of its Cholesky factor is well conditioned.
    if (!linalg::cholesky(gram)) return false;
    const MatC l_inv = lower_inverse(gram);
    const MatC reduced = linalg::mul_nt(linalg::mul(l_inv, schur), l_inv);  // symmetric: the upper triangle is read
    Eigen::Matrix<double, NCP, 1> values;
    MatC vectors;
    if (!linalg::symmetric_eigen(reduced, values, vectors)) return false;
    const MatC zv = linalg::mul_tn(l_inv, vectors);
    const MatC xv = linalg::mul(px, zv), yv = linalg::mul(py, zv);
    for (int c = 0; c < NCP; ++c)
      for (int j = 0; j < NCP; ++j) {
        nullv(3 * j, c) = xv(j, c);
        nullv(3 * j + 1, c) = yv(j, c);
        nullv(3 * j + 2, c) = zv(j, c);
        if (!std::isfinite(zv(j, c))) return false;
      }
    return true;
  }
};

/// The control-point distance constraints ||sum_k beta_k (v_k[a] - v_k[b])||^2 =
/// ||cw_a - cw_b||^2 as L beta~ = rho, beta~ = (beta_k beta_m)_{k <= m} in row-major order of
/// the upper triangle (product_index).
template <int NCP>
struct EpnpDistanceSystem {
  static constexpr int NB = NCP;                 ///< basis vectors kept (the whole reduced space)
  static constexpr int NP = NB * (NB + 1) / 2;   ///< beta products
  static constexpr int K = NCP * (NCP - 1) / 2;  ///< control-point distances
  Eigen::Matrix<double, K, NP> l_mat;
  Eigen::Matrix<double, K, 1> rho;
  static constexpr int product_index(int k, int m) { return k * NB - k * (k - 1) / 2 + (m - k); }
};

template <int NCP>
EpnpDistanceSystem<NCP> epnp_distance_system(const Eigen::Matrix<double, 3 * NCP, NCP>& nullv,
                                             const EpnpBarycentric<NCP>& bary) {
  using System = EpnpDistanceSystem<NCP>;
  constexpr int NB = System::NB;
  System sys;
  int row = 0;
  for (int a = 0; a < NCP; ++a)
    for (int b = a + 1; b < NCP; ++b, ++row) {
      double dv[NB][3];
      for (int k = 0; k < NB; ++k)
        for (int r = 0; r < 3; ++r) dv[k][r] = nullv(3 * a + r, k) - nullv(3 * b + r, k);
      for (int k = 0; k < NB; ++k)
        for (int m = k; m < NB; ++m)
          sys.l_mat(row, System::product_index(k, m)) =
              (k == m ? 1.0 : 2.0) * (dv[k][0] * dv[m][0] + dv[k][1] * dv[m][1] + dv[k][2] * dv[m][2]);
      double d2 = 0;
      for (int r = 0; r < 3; ++r) d2 += (bary.cw(r, a) - bary.cw(r, b)) * (bary.cw(r, a) - bary.cw(r, b));
      sys.rho(row) = d2;
    }
  return sys;
}

/// EPnP's starting betas: the approximations with N = 1, 2, 3 (general model only) and NB
/// null vectors, each from a least-squares fit of a subset of the products. Returns the count.
template <int NCP>
int epnp_beta_candidates(const EpnpDistanceSystem<NCP>& sys, double (&cand)[4][NCP]) {
  using System = EpnpDistanceSystem<NCP>;
  constexpr int NB = System::NB, K = System::K;
  // Columns of L for the products (k, m) listed in `pairs`, as the system of one approximation.
  auto columns = [&](auto& sub, const int(*pairs)[2]) {
    for (int c = 0; c < sub.cols(); ++c)
      for (int r = 0; r < K; ++r) sub(r, c) = sys.l_mat(r, System::product_index(pairs[c][0], pairs[c][1]));
  };
  int num_cand = 0;
  {  // N = 1: scale of v_1 from the control-point distances.
    double num = 0, den = 0;
    for (int r = 0; r < K; ++r) {
      const double lv = sys.l_mat(r, 0);
      num += std::sqrt(std::max(0.0, lv)) * std::sqrt(sys.rho(r));
      den += lv;
    }
    for (int k = 0; k < NB; ++k) cand[num_cand][k] = 0;
    cand[num_cand++][0] = den > 0 ? num / den : 0.0;
  }
  {  // N = 2: [b11 b12 b22] by least squares.
    static constexpr int pairs[3][2] = {{0, 0}, {0, 1}, {1, 1}};
    Eigen::Matrix<double, K, 3> l2;
    columns(l2, pairs);
    Eigen::Vector3d sol;
    least_squares(l2, sys.rho, sol);
    double* b = cand[num_cand++];
    for (int k = 0; k < NB; ++k) b[k] = 0;
    b[0] = std::sqrt(std::abs(sol(0)));
    b[1] = std::sqrt(std::abs(sol(2))) * (sol(1) * sol(0) < 0 ? -1.0 : 1.0);
  }
  if constexpr (NB == 4) {  // N = 3: [b11 b12 b22 b13 b23 b33], six equations.
    static constexpr int pairs[6][2] = {{0, 0}, {0, 1}, {1, 1}, {0, 2}, {1, 2}, {2, 2}};
    Eigen::Matrix<double, K, 6> l3;
    columns(l3, pairs);
    Eigen::Matrix<double, 6, 1> sol;
    least_squares(l3, sys.rho, sol);
    double* b = cand[num_cand++];
    for (int k = 0; k < NB; ++k) b[k] = 0;
    b[0] = std::sqrt(std::abs(sol(0)));
    b[1] = std::sqrt(std::abs(sol(2))) * (sol(1) * sol(0) < 0 ? -1.0 : 1.0);
    b[2] = b[0] != 0 ? sol(3) / b[0] : 0.0;
  }
  {  // N = NB: the linearisation [b11 b12 ... b1NB] (EPnP's first guess).
    static constexpr int pairs[4][2] = {{0, 0}, {0, 1}, {0, 2}, {0, 3}};
    Eigen::Matrix<double, K, NB> l4;
    columns(l4, pairs);
    Eigen::Matrix<double, NB, 1> sol;
    least_squares(l4, sys.rho, sol);
    double* b = cand[num_cand++];
    const double b0 = std::sqrt(std::abs(sol(0)));
    b[0] = b0;
    for (int k = 1; k < NB; ++k) b[k] = b0 > 0 ? sol(k) / b0 * (sol(0) < 0 ? -1.0 : 1.0) : 0.0;
  }
  return num_cand;
}

/// Gauss-Newton on the betas (at most 6 steps): r = L p(beta) - rho with p = (beta_k
/// beta_m)_{k<=m}; column k of J = dr/dbeta is sum_m (1 + [k == m]) beta_m L_(k,m) (dp/dbeta
/// is sparse).
template <int NCP>
void epnp_refine_betas(const EpnpDistanceSystem<NCP>& sys, double (&beta)[NCP]) {
  using System = EpnpDistanceSystem<NCP>;
  constexpr int NB = System::NB, K = System::K;
  for (int it = 0; it < 6; ++it) {
    double res[K];
    Eigen::Matrix<double, K, NB> jac;
    for (int r = 0; r < K; ++r) {
      res[r] = -sys.rho(r);
      for (int k = 0; k < NB; ++k) jac(r, k) = 0;
    }
    for (int k = 0; k < NB; ++k)
      for (int m = k; m < NB; ++m) {
        const int col = System::product_index(k, m);
        for (int r = 0; r < K; ++r) {
          const double l = sys.l_mat(r, col);
          res[r] += beta[k] * beta[m] * l;
          jac(r, k) += (k == m ? 2.0 * beta[m] : beta[m]) * l;
          if (k != m) jac(r, m) += beta[k] * l;
        }
      }
    Eigen::Matrix<double, NB, NB> jtj = linalg::mul_tn(jac, jac);
    if (!linalg::cholesky(jtj)) break;
    Eigen::Matrix<double, NB, 1> step;
    for (int k = 0; k < NB; ++k) {
      double s = 0;
      for (int r = 0; r < K; ++r) s += jac(r, k) * res[r];
      step(k) = s;
    }
    linalg::cholesky_solve(jtj, step);
    double step2 = 0;
    for (int k = 0; k < NB; ++k) step2 += step(k) * step(k);
    if (!std::isfinite(step2)) break;
    double beta2 = 0;
    for (int k = 0; k < NB; ++k) {
      beta[k] -= step(k);
      beta2 += beta[k] * beta[k];
    }
    if (step2 < 1e-20 * (1.0 + beta2)) break;
  }
}

/// The rigid-fit moments that do not depend on the betas: with pc_i = cc alpha_i,
///   sum (pc_i - cd)(X_i - c0)^T = cc (sum alpha X^T - sum alpha c0^T),  cd = cc mean(alpha),
///   sum |pc_i - cd|^2 = trace(cc C cc^T),  C = s1 - n mean(alpha) mean(alpha)^T.
template <int NCP>
struct EpnpFitMoments {
  double mean_a[NCP];
  Eigen::Matrix<double, NCP, 3> cross;
  Eigen::Matrix<double, NCP, NCP> centred;
};

template <int NCP>
EpnpFitMoments<NCP> epnp_fit_moments(const EpnpMoments<NCP>& moments, const EpnpBarycentric<NCP>& bary, int n) {
  EpnpFitMoments<NCP> f;
  const double inv_n = 1.0 / n;
  for (int k = 0; k < NCP; ++k) f.mean_a[k] = moments.sum_a(k) * inv_n;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < NCP; ++k) f.cross(k, c) = moments.sum_ax(k, c) - moments.sum_a(k) * bary.c0(c);
  for (int c = 0; c < NCP; ++c)
    for (int r = 0; r < NCP; ++r) f.centred(r, c) = moments.s1(r, c) - n * f.mean_a[r] * f.mean_a[c];
  return f;
}

/// The pose of one beta vector: camera-frame control points, the sign that puts most points
/// in front (the depth of pc_i is affine in X_i: z_i = g . (X_i - c0) + z0), and the rigid
/// fit of the object points to them in closed form from the moments. False when the fit fails.
template <int NCP>
bool epnp_pose_from_betas(const double* x, int n, const double (&beta)[NCP],
                          const Eigen::Matrix<double, 3 * NCP, NCP>& nullv, const EpnpBarycentric<NCP>& bary,
                          const EpnpFitMoments<NCP>& fit, Pose<double>& pose) {
  Eigen::Matrix<double, 3, NCP> cc;  // column j = sum_k beta_k v_k[j]
  for (int j = 0; j < NCP; ++j)
    for (int r = 0; r < 3; ++r) {
      double v = 0;
      for (int k = 0; k < NCP; ++k) v += nullv(3 * j + r, k) * beta[k];
      cc(r, j) = v;
    }
  const Eigen::Vector3d& x_mean = bary.c0;
  {
    const double z0 = cc(2, 0);
    double g[3] = {0, 0, 0};
    for (int k = 0; k + 1 < NCP; ++k)
      for (int r = 0; r < 3; ++r) g[r] += (cc(2, k + 1) - z0) * bary.lin(k, r);
    int behind = 0;
    for (int i = 0; i < n; ++i) {
      const double* xi = x + 3 * i;
      behind += g[0] * (xi[0] - x_mean(0)) + g[1] * (xi[1] - x_mean(1)) + g[2] * (xi[2] - x_mean(2)) + z0 < 0 ? 1 : 0;
    }
    if (2 * behind > n)
      for (int j = 0; j < NCP; ++j)
        for (int r = 0; r < 3; ++r) cc(r, j) = -cc(r, j);
  }
  const Eigen::Matrix3d h = linalg::mul(cc, fit.cross);
  Eigen::Vector3d cd;
  for (int r = 0; r < 3; ++r) {
    double v = 0;
    for (int j = 0; j < NCP; ++j) v += cc(r, j) * fit.mean_a[j];
    cd(r) = v;
  }
  const Eigen::Matrix<double, 3, NCP> cc_centred = linalg::mul(cc, fit.centred);
  double var_pc = 0;
  for (int j = 0; j < NCP; ++j)
    for (int r = 0; r < 3; ++r) var_pc += cc_centred(r, j) * cc(r, j);
  return solver::rigid_from_moments(h, x_mean, cd, bary.spread, var_pc,
                                    std::max(linalg::dot3(x_mean, x_mean), linalg::dot3(cd, cd)) * n, false, pose,
                                    nullptr) == RigidFitFailure::None &&
         pose.is_finite();
}

/// Control-point count NCP = 4 (general) or 3 (planar). x: 3xN object points, uv: 2xN
/// normalised image points. Allocates nothing: every per-point quantity is recomputed from
/// the barycentric map, and all else is fixed-size. `null_space(moments, nullv)` fills the
/// 3NCP x NCP basis, smallest eigenvalue first. Stages: moments, null space, distance
/// system, beta candidates, Gauss-Newton per candidate, pose per distinct beta, the lowest
/// reprojection error wins.
template <int NCP, typename NullSpace>
EpnpFailure epnp_with_control_points(const double* x, const double* uv, int n, const EpnpBarycentric<NCP>& bary,
                                     const NullSpace& null_space, Pose<double>& out, EpnpInfo* info) {
  const EpnpMoments<NCP> moments = solver::epnp_moments(x, uv, n, bary);
  Eigen::Matrix<double, 3 * NCP, NCP> nullv;
  if (!null_space(moments, nullv)) return EpnpFailure::NoSolution;
  const EpnpDistanceSystem<NCP> sys = solver::epnp_distance_system(nullv, bary);
  double cand[4][NCP];
  const int num_cand = solver::epnp_beta_candidates(sys, cand);
  const EpnpFitMoments<NCP> fit = solver::epnp_fit_moments(moments, bary, n);

  double best_err = std::numeric_limits<double>::infinity();
  bool any = false;
  double tried[4][NCP];
  int num_tried = 0;
  for (int c = 0; c < num_cand; ++c) {
    double beta[NCP];
    bool finite = true;
    for (int k = 0; k < NCP; ++k) {
      beta[k] = cand[c][k];
      finite = finite && std::isfinite(beta[k]);
    }
    if (!finite) continue;
    solver::epnp_refine_betas(sys, beta);
    // Starts that converged to a beta already tried cannot win; skip their rigid fit.
    double beta2 = 0;
    for (int k = 0; k < NCP; ++k) beta2 += beta[k] * beta[k];
    bool seen = false;
    for (int e = 0; e < num_tried && !seen; ++e) {
      double d2 = 0;
      for (int k = 0; k < NCP; ++k) d2 += (tried[e][k] - beta[k]) * (tried[e][k] - beta[k]);
      seen = d2 <= 1e-16 * beta2;
    }
    if (seen) continue;
    for (int k = 0; k < NCP; ++k) tried[num_tried][k] = beta[k];
    ++num_tried;
    Pose<double> pose;
    if (!solver::epnp_pose_from_betas(x, n, beta, nullv, bary, fit, pose)) continue;
    int in_front = 0;
    const double err = solver::normalized_reprojection(x, uv, n, pose, &in_front);
    if (2 * in_front <= n) continue;
    if (err < best_err) {
      best_err = err;
      out = pose;
      any = true;
      if (info) info->best_candidate = c;
    }
  }
  if (!any) return EpnpFailure::BehindCamera;
  if (info) info->reprojection_rms = std::sqrt(best_err / n);
  return EpnpFailure::None;
}

/// For n = 4, 5 a general object leaves a 4-dimensional null space whose betas the
/// linearisations above only approximate; P3P on the widest triple, disambiguated by all
/// points, is exact there. Replaces `out` when it reprojects better.
HEATPOSE_COMPILE_ON_USE
bool epnp_small_n_p3p(const double* x, const double* uv, int n, Pose<double>& out, bool have_out, EpnpInfo* info) {
  double best_area = -1;
  int best[3] = {0, 1, 2};
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      for (int c = b + 1; c < n; ++c) {
        Eigen::Vector3d ab, ac;
        for (int r = 0; r < 3; ++r) {
          ab(r) = x[3 * b + r] - x[3 * a + r];
          ac(r) = x[3 * c + r] - x[3 * a + r];
        }
        const Eigen::Vector3d nrm = linalg::cross(ab, ac);
        const double area = linalg::dot3(nrm, nrm);
        if (area > best_area) {
          best_area = area;
          best[0] = a;
          best[1] = b;
          best[2] = c;
        }
      }
  Eigen::Vector3d xs[3], ys[3];
  for (int k = 0; k < 3; ++k) {
    const double u = uv[2 * best[k]], v = uv[2 * best[k] + 1], len = std::sqrt(u * u + v * v + 1.0);
    xs[k] = Eigen::Vector3d(x[3 * best[k]], x[3 * best[k] + 1], x[3 * best[k] + 2]);
    ys[k] = Eigen::Vector3d(u / len, v / len, 1.0 / len);
  }
  Pose<double> poses[4];
  const int m = solver::p3p_ding(xs, ys, poses);
  double best_err =
      have_out ? solver::normalized_reprojection(x, uv, n, out, nullptr) : std::numeric_limits<double>::infinity();
  for (int k = 0; k < m; ++k) {
    int in_front = 0;
    const double err = solver::normalized_reprojection(x, uv, n, poses[k], &in_front);
    if (2 * in_front > n && err < best_err) {
      best_err = err;
      out = poses[k];
      if (info) info->best_candidate = 4;
    }
  }
  if (info && std::isfinite(best_err)) info->reprojection_rms = std::sqrt(best_err / n);
  return std::isfinite(best_err);
}

/// EPnP on n >= 4 points. x: 3xN object points, uv: 2xN normalised image points.
/// `planar_ratio`: the object is treated as planar when the thinnest principal axis is below
/// planar_ratio times the widest (standard deviations).
/// `null_space`: how the null space of M^T M is found (EpnpReducedNullSpace, or the tests'
/// published full eigen-decomposition).
template <typename NullSpace = EpnpReducedNullSpace>
EpnpFailure epnp(const double* x, const double* uv, int n, double planar_ratio, Pose<double>& out,
                 EpnpInfo* info = nullptr, const NullSpace& null_space = NullSpace()) {
  if (n < 4) return EpnpFailure::TooFew;
  Eigen::Vector3d c0, ev;  // centroid; principal variances, ascending
  Eigen::Matrix3d axes;
  if (!solver::principal_axes(x, n, c0, ev, axes)) return EpnpFailure::Coincident;
  if (!(ev(2) > 1e-24 * std::max(1.0, linalg::dot3(c0, c0)))) return EpnpFailure::Coincident;
  if (!(ev(1) > 1e-14 * ev(2))) return EpnpFailure::Collinear;
  const bool planar = ev(0) <= planar_ratio * planar_ratio * ev(2);
  if (info) {
    info->planar = planar;
    info->centroid = c0;
    info->normal = axes.col(0);
  }
  // Control points: the centroid and the principal axes scaled by their standard deviations,
  // widest first; lin = basis^-1 (the basis has orthogonal columns).
  auto control_points = [&](auto& bary) {
    constexpr int ncp = std::remove_reference_t<decltype(bary)>::kControlPoints;
    bary.c0 = c0;
    bary.spread = n * (ev(0) + ev(1) + ev(2));
    for (int r = 0; r < 3; ++r) bary.cw(r, 0) = c0(r);
    for (int k = 0; k + 1 < ncp; ++k) {
      const double sd = std::sqrt(ev(2 - k));
      for (int r = 0; r < 3; ++r) {
        bary.cw(r, k + 1) = c0(r) + sd * axes(r, 2 - k);
        bary.lin(k, r) = axes(r, 2 - k) / sd;
      }
    }
  };
  if (!planar) {
    EpnpBarycentric<4> bary;
    control_points(bary);
    const EpnpFailure f = solver::epnp_with_control_points<4>(x, uv, n, bary, null_space, out, info);
    if (n > 5) return f;
    return solver::epnp_small_n_p3p(x, uv, n, out, f == EpnpFailure::None, info) ? EpnpFailure::None : f;
  }
  EpnpBarycentric<3> bary;
  control_points(bary);
  return solver::epnp_with_control_points<3>(x, uv, n, bary, null_space, out, info);
}

}  // namespace solver
}  // namespace detail
}  // namespace heatpose
