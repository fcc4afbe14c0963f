// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file refine/refine_pose.hpp
/// `refine_pose`: Levenberg-Marquardt refinement of a pose p_cam = R p_obj + t on
///
///     C(R, t) = 1/2 sum_i w_i rho(r_i^T Lambda_i r_i) + 1/2 sum_i wd_i rho_d(||R X_i + t - P_i||^2)
///     r_i = pi(R X_i + t) - u_i      (pixels, pinhole projection pi)
///
/// with optional per-point weights w_i (e.g. heatmap peak values), 2x2 information matrices
/// Lambda_i (inverse keypoint covariances, px^-2), a robust loss rho (refine/robust_loss.hpp),
/// and optional depth residuals: per point a measured camera-frame point P_i (e.g. the
/// keypoint lifted with a depth map) weighted by wd_i, for joint RGB-D refinement.
/// A step rotates the camera-frame points about their centroid c and translates them,
/// (R, t) <- (exp([w]x) R, exp([w]x)(t - c) + c + dt), which keeps rotation and translation
/// nearly decoupled; LM damping follows Marquardt (scaled diagonal). Computed in double for
/// both Scalar types.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/camera_list.hpp"
#include "heatpose/core/detail/correspondences.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/refine/lm.hpp"
#include "heatpose/refine/robust_loss.hpp"

namespace heatpose {

/// Optional per-point inputs. Every pointer is a non-owning view of N entries (N = number of
/// correspondences) that must stay valid during the call; null = absent.
template <typename Scalar>
struct PointTerms {
  /// Per-point weight >= 0 (heatmap confidence). RANSAC also orders PROSAC sampling by it.
  const Scalar* weights = nullptr;
  /// Per-point 2x2 information matrix (inverse covariance in px^2), symmetric PSD.
  const Eigen::Matrix<Scalar, 2, 2>* information = nullptr;
  /// Per-point measured camera-frame 3D point (depth residual R X + t - P).
  const Eigen::Matrix<Scalar, 3, 1>* depth_points = nullptr;
  /// Per-point weight of the depth residual (1 / sigma^2 in model units^-2); 0 = no depth for
  /// that point. Null with depth_points given = all weights 1.
  const Scalar* depth_weights = nullptr;
};
using PointTermsF = PointTerms<float>;
using PointTermsD = PointTerms<double>;

namespace detail {
namespace refine {

/// The double buffers behind a RefineProblem made from public inputs.
struct RefineBuffers {
  Matrix3Xd_ x;
  Matrix2Xd_ uv;
  Eigen::VectorXd weights, depth_weights;
  std::vector<Eigen::Matrix2d> information;
  Matrix3Xd_ depth_points;
};

template <typename Scalar>
Status fill_terms(const char* who, Eigen::Index n, const PointTerms<Scalar>& terms, RefineBuffers& buf,
                  RefineProblem& pb) {
  const auto name = [who] { return std::string(who); };
  if (terms.weights) {
    buf.weights.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double w = static_cast<double>(terms.weights[i]);
      if (!(w >= 0) || !std::isfinite(w))
        return Status(ErrorCode::InvalidArgument,
                      name() + ": weight " + std::to_string(i) + " is negative or not finite");
      buf.weights(i) = w;
    }
    pb.weights = buf.weights.data();
  }
  if (terms.information) {
    buf.information.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& src = terms.information[i];
      const double m00 = static_cast<double>(src(0, 0)), m01 = static_cast<double>(src(0, 1));
      const double m10 = static_cast<double>(src(1, 0)), m11 = static_cast<double>(src(1, 1));
      const double det = m00 * m11 - m01 * m10;
      const double norm2 = m00 * m00 + m01 * m01 + m10 * m10 + m11 * m11;
      if (!std::isfinite(norm2) || m00 < 0 || m11 < 0 || det < -1e-12 * (1.0 + norm2) ||
          std::abs(m01 - m10) > 1e-6 * (std::abs(m00) + std::abs(m11) + 1e-300))
        return Status(ErrorCode::InvalidArgument, name() + ": information matrix " + std::to_string(i) +
                                                      " is not symmetric positive semi-definite");
      Eigen::Matrix2d& sym = buf.information[static_cast<std::size_t>(i)];
      sym(0, 0) = m00, sym(1, 1) = m11, sym(0, 1) = sym(1, 0) = 0.5 * (m01 + m10);
    }
    pb.information = buf.information.data();
  }
  if (terms.depth_points) {
    buf.depth_points.resize(3, n);
    buf.depth_weights.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double wd = terms.depth_weights ? static_cast<double>(terms.depth_weights[i]) : 1.0;
      if (!(wd >= 0) || !std::isfinite(wd))
        return Status(ErrorCode::InvalidArgument,
                      name() + ": depth weight " + std::to_string(i) + " is negative or not finite");
      buf.depth_weights(i) = wd;
      const auto& p = terms.depth_points[i];
      bool finite = true;
      for (int r = 0; r < 3; ++r) finite = finite && std::isfinite(static_cast<double>(p(r)));
      if (wd > 0 && !finite)
        return Status(ErrorCode::InvalidArgument, name() + ": depth point " + std::to_string(i) + " is not finite");
      for (int r = 0; r < 3; ++r) buf.depth_points(r, i) = wd > 0 ? static_cast<double>(p(r)) : 0.0;
    }
    pb.depth_points = buf.depth_points.data();
    pb.depth_weights = buf.depth_weights.data();
  }
  return Status::ok();
}

}  // namespace refine
}  // namespace detail

namespace detail {
namespace refine {
/// refine_pose's body; `distortion` as in RefineProblem (null: pinhole).
template <typename D3, typename D2, typename Scalar>
Expected<RefineResult<Scalar>> pose_solve(const Eigen::MatrixBase<D3>& points,
                                          const Eigen::MatrixBase<D2>& image_points,
                                          const PinholeCamera<Scalar>& camera, const Pose<Scalar>& initial,
                                          const RefineOptions<Scalar>& options, const PointTerms<Scalar>& terms,
                                          const Eigen::Matrix2d* distortion) {
  if (const Status s = detail::check_pnp_input("refine_pose", points, image_points, camera, 1); !s) return s.error();
  if (!initial.is_finite()) return Error{ErrorCode::InvalidArgument, "refine_pose: initial pose is not finite"};
  if (const Status s = options.validate("refine_pose"); !s) return s.error();
  detail::refine::RefineBuffers buf;
  buf.x = points.template cast<double>();
  buf.uv = image_points.template cast<double>();
  RefineProblem pb = RefineProblem::reprojection(buf.x.data(), buf.uv.data(), static_cast<int>(points.cols()), camera);
  pb.distortion = distortion;
  if (const Status s = detail::refine::fill_terms("refine_pose", points.cols(), terms, buf, pb); !s) return s.error();
  Pose<double> start = initial.template cast<double>();
  start.normalize();
  return refine_lm(pb, start, options.template cast<double>()).template cast<Scalar>();
}
}  // namespace refine
}  // namespace detail

/// Refines `initial` (object -> camera) on the 2D-3D correspondences (3xN object points,
/// 2xN pixels) and the optional `terms`. Fails (no pose) on an invalid camera, non-finite
/// input or a non-finite initial pose; otherwise returns a pose whose cost is not higher
/// than the initial one (LM only accepts decreasing steps).
template <typename D3, typename D2, typename Scalar>
Expected<RefineResult<Scalar>> refine_pose(const Eigen::MatrixBase<D3>& points,
                                           const Eigen::MatrixBase<D2>& image_points,
                                           const PinholeCamera<Scalar>& camera, const Pose<Scalar>& initial,
                                           const RefineOptions<Scalar>& options = {},
                                           const PointTerms<Scalar>& terms = {}) {
  return detail::refine::pose_solve(points, image_points, camera, initial, options, terms, nullptr);
}

/// refine_pose through a lens model (OpenCvCamera, FisheyeCamera), on raw image px: the
/// cost is the reprojection error in image px (terms' information in image px) through each
/// point's lens Jacobian at its undistorted position, the first-order form of projecting
/// through the model (on a strong barrel lens near a corner the two poses differ by 2% of
/// their error, and neither is more accurate: benchmarks/README, "Lens distortion").
template <typename D3, typename D2, template <typename> class CameraT, typename Scalar,
          detail::EnableIfDistorted<CameraT<Scalar>> = 0>
Expected<RefineResult<Scalar>> refine_pose(const Eigen::MatrixBase<D3>& points,
                                           const Eigen::MatrixBase<D2>& image_points, const CameraT<Scalar>& camera,
                                           const Pose<Scalar>& initial, const RefineOptions<Scalar>& options = {},
                                           const PointTerms<Scalar>& terms = {}) {
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> ideal;
  std::vector<Eigen::Matrix2d> jacobians;
  if (Status s = detail::lens::to_ideal("refine_pose", points, image_points, camera, 1, ideal, jacobians); !s)
    return s.error();
  return detail::refine::pose_solve(points, ideal, camera.pinhole(), initial, options, terms, jacobians.data());
}

/// Compiled mode: see HEATPOSE_INSTANTIATE_REFINE; the camera overloads, per camera model.
#define HEATPOSE_INSTANTIATE_REFINE_CAMERA(EXTERN, S, C)                                                               \
  EXTERN template Expected<RefineResult<S>> refine_pose(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, \
                                                        const Eigen::MatrixBase<Eigen::Matrix<S, 2, Eigen::Dynamic>>&, \
                                                        const C<S>&, const Pose<S>&, const RefineOptions<S>&,          \
                                                        const PointTerms<S>&);
/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_REFINE(EXTERN, S) HEATPOSE_FOR_EACH_CAMERA(HEATPOSE_INSTANTIATE_REFINE_CAMERA, EXTERN, S)
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_REFINE(extern, float)
HEATPOSE_INSTANTIATE_REFINE(extern, double)
#endif

}  // namespace heatpose
