// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/bop.hpp
/// The BOP Challenge's symmetry-aware errors (Hodan et al., "BOP Challenge 2020 on 6D
/// Object Localization", ECCVW 2020), written to bop_toolkit's definitions:
///
///  - symmetry_transformations(): bop_toolkit `misc.get_symmetry_transformations` - the
///    identity plus the discrete symmetries of models_info.json, each combined with the
///    continuous symmetries discretised into ceil(pi / max_sym_disc_step) rotations.
///  - mssd_error():  MSSD = min_{S} max_i || (R_e x_i + t_e) - (R_g S x_i + t_g) ||
///    (`pose_error.mssd`), in model units;
///  - mspd_error():  MSPD = min_{S} max_i || pi(R_e x_i + t_e) - pi(R_g S x_i + t_g) ||
///    (`pose_error.mspd`), in pixels;
///  - cou_mask(), cou_box(): 1 - IoU of two masks / boxes (`cou_mask`, `cou_bb`);
///  - bop_mssd_thresholds(), bop_mspd_thresholds(): the BOP19 correctness thresholds,
///    to be averaged with average_recall() (metrics/recall.hpp).
///
/// A symmetry S = {R_s, t_s} maps the object onto itself: x -> R_s x + t_s (object frame).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/camera_list.hpp"
#include "heatpose/core/crop.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/metrics/detail/validate.hpp"

namespace heatpose {

/// A continuous rotational symmetry (models_info.json "symmetries_continuous"): the object
/// is invariant to any rotation about the line through `offset` along `axis` (object frame).
template <typename Scalar>
struct ContinuousSymmetry {
  Eigen::Matrix<Scalar, 3, 1> axis = Eigen::Matrix<Scalar, 3, 1>::UnitZ();
  Eigen::Matrix<Scalar, 3, 1> offset = Eigen::Matrix<Scalar, 3, 1>::Zero();
};

/// bop_toolkit's default discretisation step (eval_calc_errors: max_sym_disc_step = 0.01):
/// the fraction of the diameter that the vertex farthest from the axis travels between
/// consecutive discretised rotations.
inline constexpr double kBopMaxSymDiscStep = 0.01;

/// The symmetry transformations of an object, as bop_toolkit's get_symmetry_transformations:
/// D = {identity} + `discrete`; C = {rotation by 2 pi k / n about each continuous axis,
/// k = 0..n-1}, n = ceil(pi / max_sym_disc_step), with t = offset - R offset; the result is
/// D when C is empty, else every c o d (R = R_c R_d, t = R_c t_d + t_c), d outer, c inner.
/// With one continuous symmetry and the default step: 315 transformations per discrete one.
/// Errors (InvalidArgument): a discrete transform that is not finite or whose R is not a
/// rotation (||R^T R - I|| > 1e-3 or det <= 0, loose because models_info.json stores ~6
/// digits), a zero or non-finite axis or offset, a step that is not in (0, pi] or that would
/// give more than 1e6 rotations.
template <typename Scalar>
Expected<std::vector<Pose<Scalar>>> symmetry_transformations(
    const std::vector<Pose<Scalar>>& discrete, const std::vector<ContinuousSymmetry<Scalar>>& continuous = {},
    double max_sym_disc_step = kBopMaxSymDiscStep) {
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  constexpr double pi = 3.14159265358979323846;
  for (std::size_t k = 0; k < discrete.size(); ++k) {
    const Pose<Scalar>& d = discrete[k];
    const bool rotation = d.is_finite() &&
                          (d.R.transpose() * d.R - Matrix3::Identity()).cwiseAbs().maxCoeff() <= Scalar(1e-3) &&
                          d.R.determinant() > Scalar(0);
    if (!rotation)
      return Error{ErrorCode::InvalidArgument, "symmetry_transformations: discrete symmetry " + std::to_string(k) +
                                                   " is not a finite rigid transform"};
  }
  std::vector<Pose<Scalar>> cont;
  if (!continuous.empty()) {
    if (!(max_sym_disc_step > 0.0 && max_sym_disc_step <= pi) || pi / max_sym_disc_step > 1e6)
      return Error{ErrorCode::InvalidArgument,
                   "symmetry_transformations: max_sym_disc_step must be in [pi/1e6, pi] (got " +
                       std::to_string(max_sym_disc_step) + ")"};
    const int steps = static_cast<int>(std::ceil(pi / max_sym_disc_step));
    const double step = 2.0 * pi / steps;
    for (std::size_t k = 0; k < continuous.size(); ++k) {
      const ContinuousSymmetry<Scalar>& c = continuous[k];
      const Scalar axis_norm = c.axis.norm();
      if (!c.axis.allFinite() || !c.offset.allFinite() || !(axis_norm > Scalar(0)))
        return Error{ErrorCode::InvalidArgument, "symmetry_transformations: continuous symmetry " + std::to_string(k) +
                                                     " has a zero or non-finite axis/offset"};
      const Vector3 axis = c.axis / axis_norm;
      for (int i = 0; i < steps; ++i) {
        const Matrix3 R = Eigen::AngleAxis<Scalar>(static_cast<Scalar>(i * step), axis).toRotationMatrix();
        cont.emplace_back(R, c.offset - R * c.offset);
      }
    }
  }
  std::vector<Pose<Scalar>> all_discrete;
  all_discrete.reserve(discrete.size() + 1);
  all_discrete.push_back(Pose<Scalar>::identity());
  all_discrete.insert(all_discrete.end(), discrete.begin(), discrete.end());
  if (cont.empty()) return all_discrete;
  std::vector<Pose<Scalar>> out;
  out.reserve(all_discrete.size() * cont.size());
  for (const Pose<Scalar>& d : all_discrete)
    for (const Pose<Scalar>& c : cont) out.emplace_back(c.R * d.R, c.R * d.t + c.t);
  return out;
}

namespace detail {

/// The identity alone, for callers that pass no symmetries.
template <typename Scalar>
const std::vector<Pose<Scalar>>& identity_symmetry() {
  static const std::vector<Pose<Scalar>> only_identity{Pose<Scalar>::identity()};
  return only_identity;
}

/// MSSD without input checks (points already Scalar, 3xN, N > 0).
template <typename Scalar>
Scalar mssd_unchecked(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& points, const Pose<Scalar>& estimate,
                      const Pose<Scalar>& truth, const std::vector<Pose<Scalar>>& symmetries) {
  const std::vector<Pose<Scalar>>& syms = symmetries.empty() ? identity_symmetry<Scalar>() : symmetries;
  Scalar best = std::numeric_limits<Scalar>::infinity();
  for (const Pose<Scalar>& s : syms) {
    // (R_e - R_g R_s) x + (t_e - R_g t_s - t_g): est minus the symmetric gt point.
    const Eigen::Matrix<Scalar, 3, 3> dR = estimate.R - truth.R * s.R;
    const Eigen::Matrix<Scalar, 3, 1> dt = estimate.t - truth.R * s.t - truth.t;
    const Scalar best_sq = best * best;
    Scalar worst_sq = 0;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      worst_sq = std::max(worst_sq, (dR * points.col(i) + dt).squaredNorm());
      if (worst_sq >= best_sq) break;  // this symmetry cannot lower the minimum (exact prune)
    }
    if (worst_sq < best_sq) best = std::sqrt(worst_sq);
  }
  return best;
}

}  // namespace detail

/// MSSD (see the file comment); `symmetries` from symmetry_transformations() (an empty list
/// means the identity only, i.e. the maximum point distance). Errors (InvalidArgument):
/// empty / non-3xN / non-finite points or poses, a non-finite symmetry.
template <typename Derived, typename Scalar>
Expected<Scalar> mssd_error(const Eigen::MatrixBase<Derived>& points, const Pose<Scalar>& estimate,
                            const Pose<Scalar>& truth, const std::vector<Pose<Scalar>>& symmetries = {}) {
  if (Status s = detail::validate_metric_points(points, "mssd_error"); !s) return s.error();
  if (Status s = detail::validate_metric_poses(estimate, truth, "mssd_error"); !s) return s.error();
  for (const Pose<Scalar>& s : symmetries)
    if (!s.is_finite()) return Error{ErrorCode::InvalidArgument, "mssd_error: a symmetry is not finite"};
  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> model = points.template cast<Scalar>();
  return detail::mssd_unchecked(model, estimate, truth, symmetries);
}

/// MSPD (see the file comment), in pixels. An estimate that puts a point at z <= 0 gives
/// +infinity; a true pose (under any symmetry) that does is an InvalidArgument error, as are
/// the input errors of mssd_error and an invalid camera.
template <typename Derived, typename Scalar, template <typename> class CameraT>
Expected<Scalar> mspd_error(const Eigen::MatrixBase<Derived>& points, const Pose<Scalar>& estimate,
                            const Pose<Scalar>& truth, const CameraT<Scalar>& camera,
                            const std::vector<Pose<Scalar>>& symmetries = {}) {
  if (Status s = detail::validate_metric_points(points, "mspd_error"); !s) return s.error();
  if (Status s = detail::validate_metric_poses(estimate, truth, "mspd_error"); !s) return s.error();
  if (Status s = camera.validate(); !s) return Error{s.error().code, "mspd_error: " + s.error().message};
  for (const Pose<Scalar>& s : symmetries)
    if (!s.is_finite()) return Error{ErrorCode::InvalidArgument, "mspd_error: a symmetry is not finite"};
  const std::vector<Pose<Scalar>>& syms = symmetries.empty() ? detail::identity_symmetry<Scalar>() : symmetries;
  const Eigen::Index n = points.cols();
  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> model = points.template cast<Scalar>();
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> uv_est(2, n);
  bool estimate_behind = false;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Matrix<Scalar, 3, 1> p = estimate.R * model.col(i) + estimate.t;
    if (!(p.z() > Scalar(0))) estimate_behind = true;
    uv_est.col(i) = camera.project(p);
  }
  Scalar best = std::numeric_limits<Scalar>::infinity();
  for (const Pose<Scalar>& s : syms) {
    const Eigen::Matrix<Scalar, 3, 3> R = truth.R * s.R;
    const Eigen::Matrix<Scalar, 3, 1> t = truth.R * s.t + truth.t;
    Scalar worst_sq = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Matrix<Scalar, 3, 1> p = R * model.col(i) + t;
      if (!(p.z() > Scalar(0)))
        return Error{ErrorCode::InvalidArgument,
                     "mspd_error: the true pose puts point " + std::to_string(i) + " at or behind the camera"};
      // No pruning here: every symmetric true pose is checked for z <= 0.
      worst_sq = std::max(worst_sq, (uv_est.col(i) - camera.project(p)).squaredNorm());
    }
    best = std::min(best, std::sqrt(worst_sq));
  }
  if (estimate_behind) return std::numeric_limits<Scalar>::infinity();
  return best;
}

/// 1 - |A and B| / |A or B| of two masks of equal size (any Eigen array/matrix whose
/// coefficients convert to bool; bop_toolkit `cou_mask`); 1 when both are empty.
/// Errors (InvalidArgument): different sizes.
template <typename DerivedA, typename DerivedB>
Expected<double> cou_mask(const Eigen::DenseBase<DerivedA>& mask_est, const Eigen::DenseBase<DerivedB>& mask_gt) {
  if (mask_est.rows() != mask_gt.rows() || mask_est.cols() != mask_gt.cols())
    return Error{ErrorCode::InvalidArgument, "cou_mask: the masks differ in size (" + std::to_string(mask_est.rows()) +
                                                 "x" + std::to_string(mask_est.cols()) + " vs " +
                                                 std::to_string(mask_gt.rows()) + "x" + std::to_string(mask_gt.cols()) +
                                                 ")"};
  Eigen::Index inter = 0, uni = 0;
  for (Eigen::Index c = 0; c < mask_est.cols(); ++c)
    for (Eigen::Index r = 0; r < mask_est.rows(); ++r) {
      const bool a = static_cast<bool>(mask_est(r, c)), b = static_cast<bool>(mask_gt(r, c));
      inter += (a && b) ? 1 : 0;
      uni += (a || b) ? 1 : 0;
    }
  return uni > 0 ? 1.0 - static_cast<double>(inter) / static_cast<double>(uni) : 1.0;
}

/// 1 - IoU of two boxes {x, y, w, h} (bop_toolkit `cou_bb`: boxes that do not overlap with
/// positive area give 1). Boxes with a non-finite value or negative size give 1.
template <typename Scalar>
Scalar cou_box(const Box<Scalar>& a, const Box<Scalar>& b) {
  const bool valid = std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.w) && std::isfinite(a.h) &&
                     std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.w) && std::isfinite(b.h) && a.w >= 0 &&
                     a.h >= 0 && b.w >= 0 && b.h >= 0;
  if (!valid) return Scalar(1);
  const Scalar w = std::min(a.x + a.w, b.x + b.w) - std::max(a.x, b.x);
  const Scalar h = std::min(a.y + a.h, b.y + b.h) - std::max(a.y, b.y);
  if (!(w > 0 && h > 0)) return Scalar(1);
  const Scalar inter = w * h;
  return Scalar(1) - inter / (a.w * a.h + b.w * b.h - inter);
}

/// BOP19's MSSD thresholds in model units: numpy.arange(0.05, 0.51, 0.05) times the
/// diameter, for `e < th` tests on one object. bop_toolkit tests e / diameter < fraction
/// instead, which rounds differently on ties: for its exact numbers score with
/// metrics/bop_evaluation.hpp (normalised errors, bop19_correct_thresholds()).
template <typename Scalar>
std::vector<Scalar> bop_mssd_thresholds(Scalar diameter) {
  std::vector<Scalar> th;
  for (int k = 1; k <= 10; ++k) th.push_back(static_cast<Scalar>(0.05 + (k - 1) * 0.05) * diameter);
  return th;
}

/// BOP19's MSPD thresholds in px of an image `image_width` wide: 5, 10, ..., 50 times
/// image_width / 640 (bop_toolkit scales the errors by 640 / width instead; see above).
template <typename Scalar>
std::vector<Scalar> bop_mspd_thresholds(Scalar image_width) {
  std::vector<Scalar> th;
  for (int k = 1; k <= 10; ++k) th.push_back(static_cast<Scalar>(5 * k) * image_width / Scalar(640));
  return th;
}

/// Compiled mode: see HEATPOSE_INSTANTIATE_BOP; the camera overloads, per camera model.
#define HEATPOSE_INSTANTIATE_BOP_CAMERA(EXTERN, S, C)                                                   \
  EXTERN template Expected<S> mspd_error(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, \
                                         const Pose<S>&, const Pose<S>&, const C<S>&, const std::vector<Pose<S>>&);
/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_BOP(EXTERN, S)                                                             \
  EXTERN template Expected<std::vector<Pose<S>>> symmetry_transformations(                              \
      const std::vector<Pose<S>>&, const std::vector<ContinuousSymmetry<S>>&, double);                  \
  EXTERN template Expected<S> mssd_error(const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, \
                                         const Pose<S>&, const Pose<S>&, const std::vector<Pose<S>>&);  \
  EXTERN template S cou_box(const Box<S>&, const Box<S>&);                                              \
  EXTERN template std::vector<S> bop_mssd_thresholds(S);                                                \
  EXTERN template std::vector<S> bop_mspd_thresholds(S);                                                \
  HEATPOSE_FOR_EACH_CAMERA(HEATPOSE_INSTANTIATE_BOP_CAMERA, EXTERN, S)
/// Compiled mode: cou_mask on two Eigen::Array<bool> masks (not per Scalar).
#define HEATPOSE_INSTANTIATE_COU_MASK(EXTERN)                                      \
  EXTERN template Expected<double> cou_mask(                                       \
      const Eigen::DenseBase<Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>>&, \
      const Eigen::DenseBase<Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>>&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_COU_MASK(extern)
HEATPOSE_INSTANTIATE_BOP(extern, float)
HEATPOSE_INSTANTIATE_BOP(extern, double)
#endif

}  // namespace heatpose
