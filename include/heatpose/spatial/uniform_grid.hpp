// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file spatial/uniform_grid.hpp
/// `UniformGrid<Scalar>`: 3xN points bucketed into cubic cells of one size, for the exact
/// all-k-nearest self-join (every point's k nearest points), the query behind per-point
/// curvature.
///
/// The cell side h is chosen so that occupied cells hold about `points_per_cell` points
/// (from the bounding box, then rescaled by the measured occupancy, which works for surfaces
/// and solids alike); a counting sort puts the points in cell order, so a cell and each row
/// of cells are contiguous ranges. The queries of one cell share the candidates of the
/// 3x3x3 block around it. For each query the squared distances to the block's points come
/// from one branch-free loop; a threshold carried from the previous query (adjusted until it
/// holds k to k + 24 candidates) cuts them to a few dozen, which are ranked exactly. The
/// answer is accepted when the k-th distance is below the query's distance to the block's
/// inner faces (no point outside the block can be as close); otherwise the block grows by
/// one ring of cells until it is, or until it covers the grid. So every answer is exact.
///
/// The grid owns copies of the coordinates (cell order, structure of arrays) and never
/// refers to the caller's matrix after construction. k_nearest_cost() estimates the work of
/// a self-join, so callers can fall back to KdTree on inputs a uniform grid suits badly
/// (heavy clusters far apart, many duplicates).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/detail/huge_pages.hpp"

namespace heatpose {

template <typename Scalar>
class UniformGrid {
  static_assert(std::is_floating_point<Scalar>::value, "UniformGrid<Scalar>: Scalar must be float or double");

 public:
  using Matrix3X = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;

  /// One result of for_each_k_nearest: a position in cell order (the column order()[position]
  /// of the indexed points) and its squared distance to the query.
  struct CellNeighbor {
    Eigen::Index position;
    Scalar squared_distance;
  };

  /// Buckets `points` (3xN) into cells holding about `points_per_cell` points (values below
  /// 1 count as 1). O(N) time, 3 scalars, 1 index and (while building) 1 cell number per
  /// point, plus one 32-bit counter per cell (at most 4 N + 64 cells). Points that usable()
  /// rejects (not 3 rows, a non-finite coordinate, an overflowing range) give an empty grid:
  /// size() == 0, and every search finds nothing.
  template <typename Derived>
  explicit UniformGrid(const Eigen::MatrixBase<Derived>& points, int points_per_cell = 12) {
    static_assert(Derived::RowsAtCompileTime == 3 || Derived::RowsAtCompileTime == Eigen::Dynamic,
                  "UniformGrid: points must be 3xN");
    if (usable(points))
      build(points, std::max(1, points_per_cell));
    else
      build(Matrix3X(3, 0), 1);
  }

  /// Whether `points` can be gridded: fewer than 2^32 - 1 of them, all coordinates finite
  /// and the squared diagonal of their bounding box finite (squared distances then never
  /// overflow to inf).
  template <typename Derived>
  static bool usable(const Eigen::MatrixBase<Derived>& points) {
    if (points.rows() != 3) return false;
    if (points.cols() >= static_cast<Eigen::Index>(std::numeric_limits<std::uint32_t>::max() - 1)) return false;
    if (!points.allFinite()) return false;
    if (points.cols() == 0) return true;
    const Eigen::Matrix<Scalar, 3, 1> extent =
        (points.rowwise().maxCoeff() - points.rowwise().minCoeff()).template cast<Scalar>();
    return std::isfinite(extent.squaredNorm());
  }

  Eigen::Index size() const { return static_cast<Eigen::Index>(order_.size()); }
  /// Cell order -> column of the indexed points (a permutation of 0..N-1).
  const Eigen::Index* order() const { return order_.data(); }
  /// The points in cell order, one array per axis: coordinates(r)[pos] == points(r, order()[pos]).
  const Scalar* coordinates(int axis) const {
    HEATPOSE_ASSERT(axis >= 0 && axis < 3, "UniformGrid::coordinates: axis must be 0, 1 or 2");
    return coords_.data() + static_cast<std::size_t>(axis) * order_.size();
  }
  Scalar cell_size() const { return h_; }
  /// Cells per axis.
  std::array<int, 3> dimensions() const { return {dims_[0], dims_[1], dims_[2]}; }

  /// Estimated distance evaluations per point of a k-nearest self-join: the mean population
  /// of the 3x3x3 blocks its queries scan first. A KdTree search evaluates about 4-5 k points
  /// per query; a value far above that says the grid suits these points badly (clusters far
  /// apart, many duplicates).
  double k_nearest_cost() const {
    const std::size_t n = order_.size();
    if (n == 0) return 0.0;
    double total = 0;
    for (int gz = 0; gz < dims_[2]; ++gz)
      for (int gy = 0; gy < dims_[1]; ++gy)
        for (int gx = 0; gx < dims_[0]; ++gx) {
          const std::size_t id = cell_id(gx, gy, gz);
          const Eigen::Index population = start_[id + 1] - start_[id];
          if (population > 0)
            total += static_cast<double>(population) * static_cast<double>(block_population(gx, gy, gz, 1));
        }
    return total / static_cast<double>(n);
  }

  /// The squared distance from `query` (any point, inside the grid's box or not) to the
  /// nearest indexed point, when the block of cells within `radius` (>= 1, Chebyshev, in
  /// cells) of the query's cell (clamped into the grid) proves it: its distance is below the
  /// query's distance to the block's inner faces, so no point outside is as close. Then
  /// returns true; otherwise false (the nearest point is farther: widen the block or use a
  /// KdTree), also for an empty grid or a non-finite query. Distances are summed as
  /// (dx^2 + dy^2) + dz^2 (a vectorised minimum over the block's rows); Eigen's squaredNorm
  /// may differ in the last bit. Does not allocate.
  bool nearest_in_block(const Eigen::Matrix<Scalar, 3, 1>& query, int radius, Scalar& squared_distance) const {
    if (order_.size() == 0 || !query.allFinite()) return false;
    int cell[3];
    for (int r = 0; r < 3; ++r) cell[r] = clamp_cell(static_cast<double>(query[r] - lo_[r]) * inv_h_, dims_[r]);
    const Span span = span_around(cell, std::max(1, radius));
    const int(&from)[3] = span.from;
    const int(&to)[3] = span.to;
    const Scalar qx = query[0], qy = query[1], qz = query[2];
    const Scalar* x = coordinates(0);
    const Scalar* y = coordinates(1);
    const Scalar* z = coordinates(2);
    Scalar best = std::numeric_limits<Scalar>::infinity();
    for (int zz = from[2]; zz <= to[2]; ++zz)
      for (int yy = from[1]; yy <= to[1]; ++yy) {
        const auto b = static_cast<std::size_t>(start_[cell_id(from[0], yy, zz)]);
        const auto e = static_cast<std::size_t>(start_[cell_id(to[0], yy, zz) + 1]);
        Scalar m0 = best, m1 = best;  // two chains of minima
        std::size_t j = b;
        for (; j + 1 < e; j += 2) {
          const Scalar ax = x[j] - qx, ay = y[j] - qy, az = z[j] - qz;
          const Scalar bx = x[j + 1] - qx, by = y[j + 1] - qy, bz = z[j + 1] - qz;
          const Scalar da = (ax * ax + ay * ay) + az * az, db = (bx * bx + by * by) + bz * bz;
          m0 = da < m0 ? da : m0;
          m1 = db < m1 ? db : m1;
        }
        if (j < e) {
          const Scalar ax = x[j] - qx, ay = y[j] - qy, az = z[j] - qz;
          const Scalar da = (ax * ax + ay * ay) + az * az;
          m0 = da < m0 ? da : m0;
        }
        best = m1 < m0 ? m1 : m0;
      }
    if (!(best <= std::numeric_limits<Scalar>::max())) return false;  // an empty block
    if (!span.proves(query.data(), best)) return false;
    squared_distance = best;
    return true;
  }

  /// The k nearest points of every point (itself included), with KdTree::for_each_k_nearest's
  /// contract: `visit(position, neighbors, count)` once per point by ascending position, where
  /// `neighbors[0..count)` (const CellNeighbor*, unsorted, valid during the call only) are the
  /// first min(k, size()) points in the order (squared distance, column index) (ties at the
  /// k-th distance go to the smaller column). Squared distances are Eigen's
  /// (p_j - p_i).squaredNorm(), bit for bit. Allocates a few buffers once.
  template <typename Visit>
  void for_each_k_nearest(int k, Visit&& visit) const {
    HEATPOSE_ASSERT(k >= 0, "UniformGrid::for_each_k_nearest: k must be >= 0");
    const Eigen::Index n = size();
    const std::size_t wanted = static_cast<std::size_t>(std::min<Eigen::Index>(std::max(k, 0), n));
    std::vector<CellNeighbor> result(std::max<std::size_t>(wanted, 1));
    if (wanted == 0) {
      for (Eigen::Index pos = 0; pos < n; ++pos) visit(pos, static_cast<const CellNeighbor*>(result.data()), 0);
      return;
    }
    Block block, grown;  // the cell's 3x3x3 block; a larger one for queries that need it
    Scratch scratch;
    Scalar guess = h_ * h_;  // the threshold carried from query to query
    const Scalar* x = coordinates(0);
    const Scalar* y = coordinates(1);
    const Scalar* z = coordinates(2);
    for (int gz = 0; gz < dims_[2]; ++gz)
      for (int gy = 0; gy < dims_[1]; ++gy)
        for (int gx = 0; gx < dims_[0]; ++gx) {
          const std::size_t id = cell_id(gx, gy, gz);
          if (start_[id] == start_[id + 1]) continue;
          gather(gx, gy, gz, 1, block);
          grown.radius = 0;
          for (Eigen::Index pos = start_[id]; pos < start_[id + 1]; ++pos) {
            const std::size_t i = static_cast<std::size_t>(pos);
            const Scalar q[3] = {x[i], y[i], z[i]};
            const Block* use = &block;
            for (;;) {
              if (use->size() >= wanted && rank(*use, q, wanted, guess, scratch, result)) break;
              if (use->span.covers_grid) {  // fewer than k points in total cannot happen here
                HEATPOSE_ASSERT(false, "UniformGrid: the whole grid holds fewer than k points");
                break;
              }
              if (grown.radius <= use->radius) gather(gx, gy, gz, use->radius + 1, grown);
              use = &grown;
            }
            visit(pos, static_cast<const CellNeighbor*>(result.data()), wanted);
          }
        }
  }

 private:
  // The candidates of a block of cells: coordinates (structure of arrays), positions, and
  // the block's inner faces (+-inf where the block reaches the grid's side).
  // A block of cells: the index ranges per axis and its inner faces (+-inf where it reaches
  // the grid's side; the outer cells extend to infinity).
  struct Span {
    int from[3], to[3];
    Scalar lower[3], upper[3];
    bool covers_grid;
    // Whether a point at squared distance d from q (inside the block's cells) is provably
    // nearer than every point outside: d is below q's squared distance to each inner face.
    bool proves(const Scalar* q, Scalar d) const {
      if (covers_grid) return true;
      Scalar margin = std::numeric_limits<Scalar>::infinity();
      for (int r = 0; r < 3; ++r) margin = std::min(margin, std::min(q[r] - lower[r], upper[r] - q[r]));
      const Scalar shrink = Scalar(1) - Scalar(16) * std::numeric_limits<Scalar>::epsilon();
      return margin > Scalar(0) && d < margin * margin * shrink;
    }
  };
  // The candidates of a block: coordinates (structure of arrays) and positions.
  struct Block {
    std::vector<Scalar> x, y, z;
    std::vector<Eigen::Index> position;
    Span span{};
    int radius = 0;
    std::size_t size() const { return position.size(); }
  };
  // Per-query buffers of rank(), kept across queries.
  struct Scratch {
    std::vector<Scalar> distance, exact;
    std::vector<CellNeighbor> survivors, ties;
  };

  std::size_t cell_id(int gx, int gy, int gz) const {
    return (static_cast<std::size_t>(gz) * static_cast<std::size_t>(dims_[1]) + static_cast<std::size_t>(gy)) *
               static_cast<std::size_t>(dims_[0]) +
           static_cast<std::size_t>(gx);
  }

  Eigen::Index block_population(int gx, int gy, int gz, int radius) const {
    const int x0 = std::max(0, gx - radius), x1 = std::min(dims_[0] - 1, gx + radius);
    Eigen::Index total = 0;
    for (int zz = std::max(0, gz - radius); zz <= std::min(dims_[2] - 1, gz + radius); ++zz)
      for (int yy = std::max(0, gy - radius); yy <= std::min(dims_[1] - 1, gy + radius); ++yy)
        total += start_[cell_id(x1, yy, zz) + 1] - start_[cell_id(x0, yy, zz)];
    return total;
  }

  // A cell coordinate from (p - lo) / h, clamped into [0, dims - 1] (0 for NaN).
  static int clamp_cell(double u, int dims) {
    return u > 0 ? (u >= static_cast<double>(dims - 1) ? dims - 1 : static_cast<int>(u)) : 0;
  }

  // The block of cells within `radius` (Chebyshev) of `cell`, clipped to the grid.
  Span span_around(const int (&cell)[3], int radius) const {
    Span span{};
    span.covers_grid = true;
    for (int r = 0; r < 3; ++r) {
      span.from[r] = std::max(0, cell[r] - radius);
      span.to[r] = std::min(dims_[r] - 1, cell[r] + radius);
      span.covers_grid = span.covers_grid && span.from[r] == 0 && span.to[r] == dims_[r] - 1;
      // Cell assignment rounds (p - lo) / h, so a face is only known to within a few ulps of
      // the coordinates' magnitude: pull it towards the query by that much.
      span.lower[r] = span.from[r] > 0 ? lo_[r] + static_cast<Scalar>(span.from[r]) * h_ + slack_
                                       : -std::numeric_limits<Scalar>::infinity();
      span.upper[r] = span.to[r] < dims_[r] - 1 ? lo_[r] + static_cast<Scalar>(span.to[r] + 1) * h_ - slack_
                                                : std::numeric_limits<Scalar>::infinity();
    }
    return span;
  }

  // The points of the cells within `radius` (Chebyshev, in cells) of cell (gx, gy, gz): each
  // row of cells is one contiguous range in cell order.
  void gather(int gx, int gy, int gz, int radius, Block& out) const {
    out.x.clear();
    out.y.clear();
    out.z.clear();
    out.position.clear();
    out.radius = radius;
    const int cell[3] = {gx, gy, gz};
    out.span = span_around(cell, radius);
    const int(&from)[3] = out.span.from;
    const int(&to)[3] = out.span.to;
    for (int zz = from[2]; zz <= to[2]; ++zz)
      for (int yy = from[1]; yy <= to[1]; ++yy) {
        const Eigen::Index b = start_[cell_id(from[0], yy, zz)], e = start_[cell_id(to[0], yy, zz) + 1];
        const auto ub = static_cast<std::ptrdiff_t>(b), ue = static_cast<std::ptrdiff_t>(e);
        out.x.insert(out.x.end(), coordinates(0) + ub, coordinates(0) + ue);
        out.y.insert(out.y.end(), coordinates(1) + ub, coordinates(1) + ue);
        out.z.insert(out.z.end(), coordinates(2) + ub, coordinates(2) + ue);
        for (Eigen::Index j = b; j < e; ++j) out.position.push_back(j);
      }
  }

  // How many of d[0..m) are <= t. Counted in Scalar (GCC vectorises that form, not an
  // integer count of floating-point comparisons), in chunks whose counts stay exact.
  static std::size_t count_at_most(const Scalar* d, std::size_t m, Scalar t) {
    constexpr std::size_t chunk = std::size_t(1) << 20;  // < 2^24: exact in float
    std::size_t total = 0;
    for (std::size_t begin = 0; begin < m; begin += chunk) {
      const std::size_t end = std::min(m, begin + chunk);
      Scalar count = 0;
      for (std::size_t j = begin; j < end; ++j) count += d[j] <= t ? Scalar(1) : Scalar(0);
      total += static_cast<std::size_t>(count);
    }
    return total;
  }

  // The `wanted` nearest candidates of q in `block` into result[0..wanted), if the block
  // provably holds them (the k-th distance is below q's distance to every inner face).
  bool rank(const Block& block, const Scalar (&q)[3], std::size_t wanted, Scalar& guess, Scratch& scratch,
            std::vector<CellNeighbor>& result) const {
    const std::size_t m = block.size();
    scratch.distance.resize(m);
    Scalar* d = scratch.distance.data();
    const Scalar* bx = block.x.data();
    const Scalar* by = block.y.data();
    const Scalar* bz = block.z.data();
    // A threshold T with wanted to wanted + 24 candidates at or below it, starting from the
    // previous query's (T only grows past the largest distance when the block holds exactly
    // `wanted`). The first count comes with the distances, in one vectorised loop.
    Scalar threshold = guess > Scalar(0) ? guess : std::numeric_limits<Scalar>::min();
    std::size_t count = 0;
    {
      constexpr std::size_t chunk = std::size_t(1) << 20;  // counts in Scalar stay exact
      for (std::size_t begin = 0; begin < m; begin += chunk) {
        const std::size_t end = std::min(m, begin + chunk);
        Scalar partial = 0;
        for (std::size_t j = begin; j < end; ++j) {
          const Scalar dx = bx[j] - q[0], dy = by[j] - q[1], dz = bz[j] - q[2];
          d[j] = dx * dx + dy * dy + dz * dz;
          partial += d[j] <= threshold ? Scalar(1) : Scalar(0);
        }
        count += static_cast<std::size_t>(partial);
      }
    }
    for (int attempt = 0;; ++attempt) {
      if (count < wanted) {
        threshold *= Scalar(1.5);
        if (!(threshold <= std::numeric_limits<Scalar>::max())) threshold = std::numeric_limits<Scalar>::infinity();
      } else if (count > wanted + 24 && attempt < 48) {
        threshold *= Scalar(0.8);
      } else {
        break;
      }
      count = count_at_most(d, m, threshold);
    }
    // Every candidate whose exact distance can be <= the exact wanted-th: any summation order
    // of three squares is within 2 eps (relative, plus underflow) of the exact sum, so a
    // margin of 16 eps keeps them all (see kdtree.hpp's box_distance).
    const Scalar loose = threshold * (Scalar(1) + Scalar(16) * std::numeric_limits<Scalar>::epsilon()) +
                         Scalar(8) * std::numeric_limits<Scalar>::denorm_min();
    // The buffers only grow (no per-query initialisation).
    if (scratch.survivors.size() < m) scratch.survivors.resize(m);
    if (scratch.exact.size() < m) scratch.exact.resize(m);
    CellNeighbor* survivors = scratch.survivors.data();
    Scalar* exact = scratch.exact.data();
    std::size_t kept = 0;
    for (std::size_t j = 0; j < m; ++j) {  // branch-free compaction
      survivors[kept].position = static_cast<Eigen::Index>(j);
      kept += d[j] <= loose ? 1 : 0;
    }
    for (std::size_t s = 0; s < kept; ++s) {
      const auto j = static_cast<std::size_t>(survivors[s].position);
      exact[s] = Eigen::Matrix<Scalar, 3, 1>(bx[j] - q[0], by[j] - q[1], bz[j] - q[2]).squaredNorm();
      survivors[s] = {block.position[j], exact[s]};
    }
    // The wanted-th exact distance t, by a selection over the distances alone.
    const auto kth = static_cast<std::ptrdiff_t>(wanted) - 1;
    std::nth_element(exact, exact + kth, exact + kept);
    const Scalar t = exact[static_cast<std::size_t>(kth)];
    guess = t * Scalar(1.3);  // about 1.3 k candidates on a surface: usually one counting pass
    if (!block.span.proves(q, t)) return false;
    // Those below t, then of those at t the ones of smallest column.
    std::size_t below = 0;
    scratch.ties.clear();
    for (std::size_t s = 0; s < kept; ++s) {
      const CellNeighbor c = survivors[s];
      result[below] = c;  // below < wanted: fewer than `wanted` distances are below t
      below += c.squared_distance < t ? 1 : 0;
      if (c.squared_distance == t) scratch.ties.push_back(c);
    }
    const std::size_t need = wanted - below;
    if (scratch.ties.size() > need)
      std::nth_element(scratch.ties.begin(), scratch.ties.begin() + static_cast<std::ptrdiff_t>(need) - 1,
                       scratch.ties.end(), [this](const CellNeighbor& a, const CellNeighbor& b) {
                         return order_[static_cast<std::size_t>(a.position)] <
                                order_[static_cast<std::size_t>(b.position)];
                       });
    std::copy(scratch.ties.begin(), scratch.ties.begin() + static_cast<std::ptrdiff_t>(need),
              result.begin() + static_cast<std::ptrdiff_t>(below));
    return true;
  }

  template <typename Derived>
  void build(const Eigen::MatrixBase<Derived>& points, int points_per_cell) {
    const Eigen::Index n = points.cols();
    const auto un = static_cast<std::size_t>(n);
    dims_[0] = dims_[1] = dims_[2] = 1;
    lo_[0] = lo_[1] = lo_[2] = Scalar(0);
    h_ = Scalar(0);
    slack_ = Scalar(0);
    if (n == 0) {
      start_ = detail::HugePageArray<std::uint32_t>(2);
      start_[0] = start_[1] = 0;
      return;
    }
    // The grid spans the 0.2% to 99.8% range of each axis (from a sample of ~2000 points);
    // points beyond fall into the outer cells, which reach to infinity (their outer faces
    // never bound a query), so a few far points do not coarsen the cells of the rest.
    Scalar extent[3];
    Scalar magnitude = 0;
    const Eigen::Index stride = std::max<Eigen::Index>(1, n / 2048);
    std::vector<Scalar> sample(static_cast<std::size_t>((n + stride - 1) / stride));
    for (int r = 0; r < 3; ++r) {
      const Scalar min = static_cast<Scalar>(points.row(r).minCoeff());
      const Scalar max = static_cast<Scalar>(points.row(r).maxCoeff());
      magnitude = std::max(magnitude, std::max(std::abs(min), std::abs(max)));
      Scalar low = min, high = max;
      if (n >= 1000) {
        for (std::size_t j = 0; j < sample.size(); ++j)
          sample[j] = static_cast<Scalar>(points(r, static_cast<Eigen::Index>(j) * stride));
        const auto cut = static_cast<std::ptrdiff_t>(sample.size() / 500);
        std::nth_element(sample.begin(), sample.begin() + cut, sample.end());
        low = sample[static_cast<std::size_t>(cut)];
        std::nth_element(sample.begin(), sample.end() - 1 - cut, sample.end());
        high = sample[sample.size() - 1 - static_cast<std::size_t>(cut)];
      }
      lo_[r] = low;
      extent[r] = high - low;
    }
    const double largest = static_cast<double>(std::max(extent[0], std::max(extent[1], extent[2])));
    const double volume = std::max(static_cast<double>(extent[0]), largest * 1e-3) *
                          std::max(static_cast<double>(extent[1]), largest * 1e-3) *
                          std::max(static_cast<double>(extent[2]), largest * 1e-3);
    detail::HugePageArray<std::uint32_t> cell(un);
    const std::size_t max_cells = std::min<std::size_t>(4 * un + 64, std::numeric_limits<std::uint32_t>::max() - 1);
    // First guess: a solid filling the box; then rescale by the occupancy measured (a
    // surface fills fewer, fuller cells: its population per cell grows like h^2).
    double h = largest > 0 ? std::cbrt(volume * points_per_cell / static_cast<double>(n)) : 0.0;
    for (int attempt = 0; attempt < 4; ++attempt) {
      if (h > 0) {
        for (int r = 0; r < 3; ++r)
          dims_[r] = std::max(1, std::min(1024, static_cast<int>(std::ceil(static_cast<double>(extent[r]) / h))));
        while (static_cast<std::size_t>(dims_[0]) * static_cast<std::size_t>(dims_[1]) *
                   static_cast<std::size_t>(dims_[2]) >
               max_cells) {
          h *= 1.25;
          for (int r = 0; r < 3; ++r)
            dims_[r] = std::max(1, std::min(1024, static_cast<int>(std::ceil(static_cast<double>(extent[r]) / h))));
        }
      }
      const double inv_h = h > 0 ? 1.0 / h : 0.0;
      const std::size_t cells =
          static_cast<std::size_t>(dims_[0]) * static_cast<std::size_t>(dims_[1]) * static_cast<std::size_t>(dims_[2]);
      start_ = detail::HugePageArray<std::uint32_t>(cells + 1);
      std::memset(start_.data(), 0, (cells + 1) * sizeof(std::uint32_t));
      for (Eigen::Index i = 0; i < n; ++i) {
        std::size_t id = 0;
        for (int r = 2; r >= 0; --r) {
          const double u = static_cast<double>(static_cast<Scalar>(points(r, i)) - lo_[r]) * inv_h;
          const int c = clamp_cell(u, dims_[r]);
          id = id * static_cast<std::size_t>(dims_[r]) + static_cast<std::size_t>(c);
        }
        cell[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(id);
        ++start_[id + 1];
      }
      std::size_t occupied = 0;
      for (std::size_t c = 1; c <= cells; ++c) occupied += start_[c] > 0 ? 1 : 0;
      const double mean = static_cast<double>(n) / static_cast<double>(occupied);
      h_ = static_cast<Scalar>(h);
      inv_h_ = inv_h;
      if (h <= 0 || attempt == 3 || (mean < 1.5 * points_per_cell && mean > points_per_cell / 1.5)) break;
      const double rescaled = h * std::sqrt(points_per_cell / mean);
      if (!(rescaled > 0) || !std::isfinite(rescaled)) break;
      h = rescaled;
    }
    // The cells' faces are known to within the rounding of (p - lo) / h and of lo + c h (a
    // few ulps of the coordinates and of h at most, float h_ against the double h included).
    slack_ = Scalar(32) * std::numeric_limits<Scalar>::epsilon() * (magnitude + h_);
    // Counting sort in place: start_[c] runs from the cell's begin to its end while it is
    // filled, then every entry moves up one slot to become the next cell's begin.
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_ = detail::HugePageArray<Eigen::Index>(un);
    coords_ = detail::HugePageArray<Scalar>(3 * un);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto at = static_cast<std::size_t>(start_[cell[static_cast<std::size_t>(i)]]++);
      order_[at] = i;
      for (int r = 0; r < 3; ++r) coords_[static_cast<std::size_t>(r) * un + at] = static_cast<Scalar>(points(r, i));
    }
    for (std::size_t c = start_.size() - 1; c > 0; --c) start_[c] = start_[c - 1];
    start_[0] = 0;
  }

  // Huge-page arrays: on hosts where a first touch costs ~10 us per 4 KiB page, plain
  // vectors made page faults most of the build time at 10^5 points.
  detail::HugePageArray<Eigen::Index> order_;   // cell order -> column
  detail::HugePageArray<Scalar> coords_;        // the points in cell order: all x, all y, all z
  detail::HugePageArray<std::uint32_t> start_;  // cell c = positions [start_[c], start_[c + 1])
  int dims_[3] = {1, 1, 1};
  Scalar lo_[3] = {0, 0, 0};
  Scalar h_ = 0;
  double inv_h_ = 0;  // the 1 / h that assigned the cells
  Scalar slack_ = 0;
};

using UniformGridF = UniformGrid<float>;
using UniformGridD = UniformGrid<double>;

}  // namespace heatpose
