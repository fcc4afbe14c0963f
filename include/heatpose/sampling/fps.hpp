// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file sampling/fps.hpp
/// Farthest point sampling (FPS): the keypoint selection of PVNet and of the heatmap paper.
///
/// Greedy: pick s_1, then s_{j+1} = argmax_i min_{l <= j} ||p_i - s_l||. Each point caches its
/// squared distance to the picked set, so K picks cost at most O(N K) time and O(N) memory,
/// with no allocation per pick; points are bucketed on a grid once (O(N)) and a pick skips
/// every bucket it provably cannot change, so typical cost is a few passes over N, exact. Ties go to the lowest index, and the first k picks of FPS(k + m)
/// equal FPS(k) (the greedy order never looks ahead).
///
/// Start (`FpsOptions::start_index`):
///  - `>= 0`: the first pick is that vertex (Open3D's FarthestPointDownSample uses 0);
///  - `-1` (default): PVNet's `init_center`, exactly: a virtual seed at the bounding-box
///    centre (lo + hi) / 2, never emitted, that stays in the picked set, so the first pick is
///    the point farthest from the centre and every later pick maximises the distance to the
///    picks and the centre. Ties go to the lowest index, as in PVNet (strict `>` scan); in
///    float the arithmetic is PVNet's too, so the picks are its picks. (One difference: when
///    fewer distinct points than k remain, PVNet repeats index 0, heatpose returns distinct
///    indices.)
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/sampling/detail/fps_kernel.hpp"

namespace heatpose {

struct FpsOptions {
  /// A vertex index to start from, or -1 for the virtual bounding-box-centre seed.
  Eigen::Index start_index = -1;
};

/// Reusable scratch memory: 4 scalars and 2 32-bit indices per point (one block, in huge
/// pages where Linux offers them). Passing the same workspace to repeated calls saves its
/// allocation and first touch (~10% of a call at N = 10^6 here; far more where the kernel
/// cannot give huge pages and each 4 KiB page faults alone). Not thread-safe: one per thread.
template <typename Scalar>
struct FpsWorkspace {
  detail::FpsScratch<Scalar> scratch;
};
using FpsWorkspaceF = FpsWorkspace<float>;
using FpsWorkspaceD = FpsWorkspace<double>;

/// The picks and, for each, its selection distance: the distance from the pick to the
/// previously picked set (with start_index -1 that set includes the virtual seed; +inf for a
/// first pick forced by start_index). Non-increasing after the first pick.
template <typename Scalar>
struct FpsResult {
  std::vector<Eigen::Index> indices;
  std::vector<Scalar> selection_distances;
};
using FpsResultF = FpsResult<float>;
using FpsResultD = FpsResult<double>;

namespace detail {

/// Folds the first 4 floor(n / 4) of n packed xyz triples into the box [lo, hi] and, per
/// axis, into the sum of x * 0 (NaN exactly when some coordinate is not finite); returns
/// how many points it took. Four points per step into 12 independent accumulators: ~2.7x
/// faster than a loop per point, whose min/max chains are serial. (Eigen arrays of 12 lanes
/// run faster still but cost every TU that calls FPS 0.5 s and 40 MB.)
template <typename Scalar>
Eigen::Index packed_box(const Scalar* xyz, Eigen::Index n, Scalar lo[3], Scalar hi[3], Scalar poison[3]) {
  constexpr int kLanes = 12;
  Scalar l[kLanes], u[kLanes], zero[kLanes];
  for (int t = 0; t < kLanes; ++t) {
    l[t] = lo[t % 3];
    u[t] = hi[t % 3];
    zero[t] = 0;
  }
  const Eigen::Index blocks = n / 4;
  for (Eigen::Index j = 0; j < blocks; ++j) {
    const Scalar* v = xyz + kLanes * j;
    for (int t = 0; t < kLanes; ++t) {
      l[t] = v[t] < l[t] ? v[t] : l[t];
      u[t] = v[t] > u[t] ? v[t] : u[t];
      zero[t] += v[t] * Scalar(0);
    }
  }
  for (int r = 0; r < 3; ++r) {
    lo[r] = std::min(std::min(l[r], l[r + 3]), std::min(l[r + 6], l[r + 9]));
    hi[r] = std::max(std::max(u[r], u[r + 3]), std::max(u[r + 6], u[r + 9]));
    poison[r] += (zero[r] + zero[r + 3]) + (zero[r + 6] + zero[r + 9]);
  }
  return 4 * blocks;
}

template <typename Derived>
Status validate_sampling_input(const Eigen::MatrixBase<Derived>& points, Eigen::Index k, const char* who,
                               Eigen::Matrix<typename Derived::Scalar, 3, 1>* box_lo = nullptr,
                               Eigen::Matrix<typename Derived::Scalar, 3, 1>* box_hi = nullptr) {
  if (points.rows() != 3) return Status(ErrorCode::InvalidArgument, std::string(who) + ": points must be 3xN");
  if (points.cols() == 0) return Status(ErrorCode::InvalidArgument, std::string(who) + ": no points");
  if (k < 0) return Status(ErrorCode::InvalidArgument, std::string(who) + ": k must be >= 0");
  if (k > points.cols()) {
    return Status(ErrorCode::InvalidArgument, std::string(who) + ": k = " + std::to_string(k) +
                                                  " exceeds the number of points " + std::to_string(points.cols()));
  }
  if (points.cols() >= Eigen::Index(0xffffffff))
    return Status(ErrorCode::InvalidArgument, std::string(who) + ": more than 2^32 - 2 points");
  // One pass over the points for both the finiteness check and the bounding box (at 10^6
  // points each pass is ~1-2 ms): x * 0 is NaN exactly when x is not finite.
  using Scalar = typename Derived::Scalar;
  const Eigen::Index n = points.cols();
  Scalar lo_r[3], hi_r[3], poison[3] = {0, 0, 0};
  for (int r = 0; r < 3; ++r) lo_r[r] = hi_r[r] = points(r, 0);
  Eigen::Index done = 0;  // xyz triples back to back in memory (a Matrix3X, a Map of one): by blocks
  if constexpr (bool(Derived::Flags & Eigen::DirectAccessBit) && !bool(Derived::Flags & Eigen::RowMajorBit)) {
    if (points.derived().innerStride() == 1 && points.derived().outerStride() == 3)
      done = packed_box(points.derived().data(), n, lo_r, hi_r, poison);
  }
  for (Eigen::Index i = done; i < n; ++i)
    for (int r = 0; r < 3; ++r) {
      const Scalar v = points(r, i);
      lo_r[r] = v < lo_r[r] ? v : lo_r[r];
      hi_r[r] = v > hi_r[r] ? v : hi_r[r];
      poison[r] += v * Scalar(0);
    }
  if (!(poison[0] == 0 && poison[1] == 0 && poison[2] == 0))
    return Status(ErrorCode::InvalidArgument, std::string(who) + ": non-finite point");
  // Squared distances of points this far apart overflow Scalar: every comparison would be
  // inf against inf, and the FPS bucket grid's cell size 0 x inf.
  const Eigen::Matrix<Scalar, 3, 1> lo(lo_r[0], lo_r[1], lo_r[2]), hi(hi_r[0], hi_r[1], hi_r[2]);
  Scalar diagonal2 = 0;
  for (int r = 0; r < 3; ++r) diagonal2 += (hi(r) - lo(r)) * (hi(r) - lo(r));
  if (!std::isfinite(static_cast<double>(diagonal2)))
    return Status(
        ErrorCode::InvalidArgument,
        std::string(who) + ": the points' coordinate range overflows their squared distances (scale them down)");
  if (box_lo) *box_lo = lo;  // the bounding box, for callers that need it (the FPS seed)
  if (box_hi) *box_hi = hi;
  return Status::ok();
}

}  // namespace detail

/// FPS with the selection distances (see the file comment). Errors (InvalidArgument): no
/// points, k > N, k < 0, start_index out of range, non-finite points.
template <typename Derived>
Expected<FpsResult<typename Derived::Scalar>> farthest_point_sampling_with_distances(
    const Eigen::MatrixBase<Derived>& points, Eigen::Index k, const FpsOptions& options,
    FpsWorkspace<typename Derived::Scalar>& workspace) {
  using Scalar = typename Derived::Scalar;
  Eigen::Matrix<Scalar, 3, 1> lo, hi, centre;
  const Status valid = detail::validate_sampling_input(points, k, "farthest_point_sampling", &lo, &hi);
  if (!valid) return valid.error();
  const Eigen::Index n = points.cols();
  if (options.start_index < -1 || options.start_index >= n) {
    return Error{ErrorCode::InvalidArgument, "farthest_point_sampling: start_index " +
                                                 std::to_string(options.start_index) + " is not -1 or a vertex index"};
  }
  FpsResult<Scalar> result;
  if (k == 0) return result;
  for (int r = 0; r < 3; ++r) centre(r) = (lo(r) + hi(r)) / Scalar(2);
  detail::farthest_point_kernel<Scalar>(points, centre, nullptr, options.start_index, /*keep_seed=*/true, k,
                                        result.indices, result.selection_distances, workspace.scratch, lo, hi);
  return result;
}

/// As above, with a temporary workspace.
template <typename Derived>
Expected<FpsResult<typename Derived::Scalar>> farthest_point_sampling_with_distances(
    const Eigen::MatrixBase<Derived>& points, Eigen::Index k, const FpsOptions& options = FpsOptions()) {
  FpsWorkspace<typename Derived::Scalar> workspace;
  return farthest_point_sampling_with_distances(points, k, options, workspace);
}

/// FPS reusing `workspace` across calls (same result as without).
template <typename Derived>
Expected<std::vector<Eigen::Index>> farthest_point_sampling(const Eigen::MatrixBase<Derived>& points, Eigen::Index k,
                                                            const FpsOptions& options,
                                                            FpsWorkspace<typename Derived::Scalar>& workspace) {
  auto result = farthest_point_sampling_with_distances(points, k, options, workspace);
  if (!result) return result.error();
  return std::move(result->indices);
}

/// FPS: the indices of k points of `points` (3xN, any Eigen expression), in pick order.
template <typename Derived>
Expected<std::vector<Eigen::Index>> farthest_point_sampling(const Eigen::MatrixBase<Derived>& points, Eigen::Index k,
                                                            const FpsOptions& options = FpsOptions()) {
  auto result = farthest_point_sampling_with_distances(points, k, options);
  if (!result) return result.error();
  return std::move(result->indices);
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_FPS(EXTERN, S)                                                            \
  EXTERN template Expected<FpsResult<S>> farthest_point_sampling_with_distances(                       \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, Eigen::Index, const FpsOptions&,  \
      FpsWorkspace<S>&);                                                                               \
  EXTERN template Expected<FpsResult<S>> farthest_point_sampling_with_distances(                       \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, Eigen::Index, const FpsOptions&); \
  EXTERN template Expected<std::vector<Eigen::Index>> farthest_point_sampling(                         \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, Eigen::Index, const FpsOptions&,  \
      FpsWorkspace<S>&);                                                                               \
  EXTERN template Expected<std::vector<Eigen::Index>> farthest_point_sampling(                         \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, Eigen::Index, const FpsOptions&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_FPS(extern, float)
HEATPOSE_INSTANTIATE_FPS(extern, double)
#endif

}  // namespace heatpose
