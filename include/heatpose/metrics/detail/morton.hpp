// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/detail/morton.hpp
/// Space-filling-curve (Morton / Z-order) ordering of 3D points. ADD-S asks one
/// nearest-neighbour query per model point; asking them in Z-order makes consecutive
/// queries visit the same tree nodes and leaves (a rigid motion keeps neighbours
/// neighbours), which on a 40k-point model halves the time against the file order.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/detail/linalg.hpp"

namespace heatpose {
namespace detail {

/// Spreads the low 21 bits of x so that bit k moves to bit 3k.
inline std::uint64_t metrics_spread_bits(std::uint64_t x) {
  x &= 0x1fffffULL;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

/// The columns of `points` (finite, 3xN) reordered along the Z-order curve of their
/// bounding box (21 bits per axis).
template <typename Scalar>
Eigen::Matrix<Scalar, 3, Eigen::Dynamic> morton_sorted(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& points) {
  const Eigen::Index n = points.cols();
  if (n < 2) return points;
  Eigen::Matrix<Scalar, 3, 1> box_lo, box_hi;
  linalg_column_box(points, box_lo, box_hi);
  double lo[3], extent[3];
  for (int r = 0; r < 3; ++r) {
    lo[r] = static_cast<double>(box_lo(r));
    extent[r] = static_cast<double>(box_hi(r)) - lo[r];
  }
  std::vector<std::uint64_t> code(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    std::uint64_t c = 0;
    for (int r = 0; r < 3; ++r) {
      const double u = extent[r] > 0 ? (static_cast<double>(points(r, i)) - lo[r]) / extent[r] : 0.0;
      const auto cell = static_cast<std::uint64_t>(std::min(std::max(u, 0.0), 1.0) * 2097151.0);
      c |= metrics_spread_bits(cell) << r;
    }
    code[static_cast<std::size_t>(i)] = c;
  }
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index(0));
  std::sort(order.begin(), order.end(), [&code](Eigen::Index a, Eigen::Index b) {
    return code[static_cast<std::size_t>(a)] < code[static_cast<std::size_t>(b)];
  });
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> out(3, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int r = 0; r < 3; ++r) out(r, i) = points(r, order[static_cast<std::size_t>(i)]);
  return out;
}

}  // namespace detail
}  // namespace heatpose
