// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file sampling/detail/fps_kernel.hpp
/// The farthest-point kernel shared by FPS and weighted FPS (CPS): cached squared distances
/// to the picked set, updated per pick in one blocked pass that also finds the argmax.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <new>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "heatpose/core/detail/huge_pages.hpp"

namespace heatpose {
namespace detail {

/// The points in structure-of-arrays form, bucketed by a uniform grid (counting sort,
/// stable: inside a bucket the input order is kept), each bucket with the tight box of its
/// points. The per-point arrays (and the kernel's cached distances and weights) are carved
/// from one ScratchArena block.
///
/// Large clouds are sorted in two levels, like a two-digit radix sort. A scatter straight
/// into ~8k cells of 128 points (10^6 points) writes ~40k places at once, more cache lines
/// than L2 holds, and slows down whenever L3 is contended (benchmarks/README.md, "FPS at
/// 10^6: two sort levels"). So the cells are first grouped into runs of consecutive cells of
/// ~8192 points (~120 groups: few enough write streams for L1), and each group, now small
/// enough for L2, is then sorted into its cells in place through a small buffer.
///
/// Why not spatial/uniform_grid.hpp's UniformGrid (the other uniform grid): FPS was run on
/// it (the grid's cell order, occupied cells as buckets, their tight boxes and first cached
/// distances computed after it) and measured 1.45-4.2x slower (bench_sampling fps rows,
/// release build, medians of 7 interleaved runs, with the grid's points_per_cell at 3x
/// the kernel's per_cell so the bucket counts come closest: 94/277/2700 against 59/172/2303 at
/// 10^4/10^5/10^6 points; 2.1-5.9x at the same per_cell). The build is the difference:
/// UniformGrid costs 0.11/1.75/25.8 ms against 0.04/0.41/10.9 ms for this one, because it
/// allocates fresh huge-page arrays per construction (these live in FpsWorkspace's arena,
/// reused across calls, beside the kernel's cached distances and weights), sizes its cells
/// with up to four counting passes and a percentile sample (here one or two passes), keeps
/// 8-byte column indices, and scatters in one level. FPS also needs what the grid does not
/// keep: each bucket's tight box (the pruning bound per pick; a grid cell's cube is looser)
/// and its largest cached distance, updated as picks come in.
template <typename Scalar>
struct FpsBuckets {
  using Array = Eigen::Map<Eigen::Array<Scalar, Eigen::Dynamic, 1>, Eigen::Aligned64>;
  Array x{nullptr, 0}, y{nullptr, 0}, z{nullptr, 0};  // bucket order
  Array min_d2{nullptr, 0}, weights2{nullptr, 0};     // the kernel's, bucket order
  std::uint32_t* original = nullptr;                  // bucket order -> input index (N < 2^32 - 1)
  std::vector<Eigen::Index> begin;                    // bucket b = [begin[b], begin[b + 1])
  std::vector<Scalar> lo[3], hi[3];                   // bucket boxes, one array per axis

  /// Points per group of the first sort level (see above).
  static constexpr Eigen::Index kGroupPoints = 8192;
  /// Up to this many bytes of sorted coordinates and indices, one level (measured here: at
  /// 10^5 double points one level buckets in 0.54 ms against 0.95; from 2 to 7 x 10^5 the two
  /// trade places with the compiler flags; at 10^6 two levels are steadier).
  static constexpr std::size_t kDirectBytes = std::size_t(8) << 20;

  /// (Re)builds from `p` (bounding box [box_lo, box_hi]) in `arena`'s memory (reused when
  /// large enough); `weighted` also carves the weights array.
  /// min_d2 gets each point's squared distance to `from`, summed as (dx^2 + dy^2) + dz^2
  /// like the kernel's updates; input column `column` (if >= 0) has its bucket-order
  /// position recorded in `column_position`.
  template <typename Derived>
  void build(const Eigen::MatrixBase<Derived>& p, bool weighted, ScratchArena& arena,
             const Eigen::Matrix<Scalar, 3, 1>& box_lo, const Eigen::Matrix<Scalar, 3, 1>& box_hi,
             const Eigen::Matrix<Scalar, 3, 1>& from, Eigen::Index column) {
    std::uint32_t* cell = carve(p.cols(), weighted, arena);
    for (int r = 0; r < 3; ++r) {
      lo[r].clear();
      hi[r].clear();
    }
    begin.clear();
    size_cells(p, box_lo, box_hi, cell);
    const bool direct = make_groups(static_cast<std::size_t>(p.cols()));
    scatter(p, cell, direct);
    sort_groups(direct, from);
    begin.push_back(p.cols());
    column_position = -1;
    if (column >= 0) {
      const std::uint32_t target = static_cast<std::uint32_t>(column);
      for (Eigen::Index j = count[cell[column]]; column_position < 0; ++j)
        if (original[j] == target) column_position = j;
    }
  }
  std::size_t size() const { return lo[0].size(); }
  Eigen::Index column_position = -1;  // see build()

 private:
  /// The arrays of n points in `arena`'s block; returns the per-point cell array (input order).
  std::uint32_t* carve(Eigen::Index n, bool weighted, ScratchArena& arena) {
    const auto un = static_cast<std::size_t>(n);
    const std::size_t scalars = arena_bytes<Scalar>(un);
    unsigned char* block = arena.reserve((weighted ? 5 : 4) * scalars + 2 * arena_bytes<std::uint32_t>(un));
    auto next = [&](std::size_t bytes) {
      unsigned char* at = block;
      block += bytes;
      return at;
    };
    new (&x) Array(reinterpret_cast<Scalar*>(next(scalars)), n);
    new (&y) Array(reinterpret_cast<Scalar*>(next(scalars)), n);
    new (&z) Array(reinterpret_cast<Scalar*>(next(scalars)), n);
    new (&min_d2) Array(reinterpret_cast<Scalar*>(next(scalars)), n);
    new (&weights2) Array(weighted ? reinterpret_cast<Scalar*>(next(scalars)) : nullptr, weighted ? n : 0);
    original = reinterpret_cast<std::uint32_t*>(next(arena_bytes<std::uint32_t>(un)));
    return reinterpret_cast<std::uint32_t*>(next(arena_bytes<std::uint32_t>(un)));
  }

  /// The cell of a point, from its coordinates converted to Scalar (the sorted copies are
  /// those, so the second level recomputes exactly the first level's cells).
  std::uint32_t cell_of(Scalar vx, Scalar vy, Scalar vz) const {
    const int bx = std::min(dims_[0] - 1, static_cast<int>(static_cast<double>(vx - box_lo_[0]) * inv_h_));
    const int by = std::min(dims_[1] - 1, static_cast<int>(static_cast<double>(vy - box_lo_[1]) * inv_h_));
    const int bz = std::min(dims_[2] - 1, static_cast<int>(static_cast<double>(vz - box_lo_[2]) * inv_h_));
    return (static_cast<std::uint32_t>(bz) * static_cast<std::uint32_t>(dims_[1]) + static_cast<std::uint32_t>(by)) *
               static_cast<std::uint32_t>(dims_[0]) +
           static_cast<std::uint32_t>(bx);
  }

  /// The grid: cell size and dims, each point's cell, and `count[c + 1]` points per cell.
  template <typename Derived>
  void size_cells(const Eigen::MatrixBase<Derived>& p, const Eigen::Matrix<Scalar, 3, 1>& box_lo,
                  const Eigen::Matrix<Scalar, 3, 1>& box_hi, std::uint32_t* cell) {
    const Eigen::Index n = p.cols();
    box_lo_ = box_lo;
    const Scalar extent[3] = {box_hi(0) - box_lo(0), box_hi(1) - box_lo(1), box_hi(2) - box_lo(2)};
    const double largest = static_cast<double>(std::max(extent[0], std::max(extent[1], extent[2])));
    // A surface of N points fills ~6 G^2 cells of a G^3 grid: aim for `per_cell` points per
    // cell; a solid cloud fills G^3 cells, so coarsen if the cells come out too sparse.
    // Small clouds get smaller cells (31 points at 10^4, 128 from 4 x 10^4 on): every pick
    // tests every cell's box, so more cells pay only while N is small (measured at 10^4:
    // 0.15 ms against 0.21 with 128). G^3 <= N keeps the cell counters within N.
    const double per_cell = std::min(128.0, std::max(16.0, static_cast<double>(n) / 320.0));
    for (int attempt = 0; attempt < 2; ++attempt) {
      const double cap = std::floor(std::cbrt(static_cast<double>(n)));
      const double g = std::min(cap, attempt == 0 ? std::sqrt(static_cast<double>(n) / (6.0 * per_cell))
                                                  : std::cbrt(static_cast<double>(n) / (0.75 * per_cell)));
      const double h = largest > 0 && g >= 1 ? largest / std::floor(g) : 0;
      inv_h_ = h > 0 ? 1.0 / h : 0.0;
      for (int r = 0; r < 3; ++r)
        dims_[r] =
            h > 0 ? std::max(1, std::min(1024, static_cast<int>(std::ceil(static_cast<double>(extent[r]) / h)))) : 1;
      const auto cells =
          static_cast<std::size_t>(dims_[0]) * static_cast<std::size_t>(dims_[1]) * static_cast<std::size_t>(dims_[2]);
      count.assign(cells + 1, 0);
      for (Eigen::Index i = 0; i < n; ++i) {
        cell[i] = cell_of(static_cast<Scalar>(p(0, i)), static_cast<Scalar>(p(1, i)), static_cast<Scalar>(p(2, i)));
        ++count[static_cast<std::size_t>(cell[i]) + 1];
      }
      std::size_t occupied = 0;
      for (std::size_t c = 1; c <= cells; ++c) occupied += count[c] > 0;
      if (attempt == 0 && n > 4096 && static_cast<double>(occupied) > static_cast<double>(n) / (0.375 * per_cell))
        continue;
      break;
    }
  }

  /// Groups of consecutive cells: one closes once it holds kGroupPoints, and a cell that
  /// large alone is a group of its own, so a group of several cells holds < 2 kGroupPoints.
  /// A cloud whose sorted copy fits in kDirectBytes is one group, sorted straight into its
  /// cells by level 1 (its scatter then stays in cache): returns whether it is. Turns
  /// `count` into cell starts.
  bool make_groups(std::size_t un) {
    const std::size_t cells = count.size() - 1;
    const bool direct = un * (3 * sizeof(Scalar) + sizeof(std::uint32_t)) <= kDirectBytes;
    group_first.assign(1, 0);
    if (!direct) {
      group_of.resize(cells);
      Eigen::Index in_group = 0;
      for (std::size_t c = 0; c < cells; ++c) {
        const Eigen::Index m = count[c + 1];
        if (in_group >= kGroupPoints || (m >= kGroupPoints && in_group > 0)) {
          group_first.push_back(static_cast<std::uint32_t>(c));
          in_group = 0;
        }
        in_group += m;
        group_of[c] = static_cast<std::uint32_t>(group_first.size() - 1);
      }
    }
    group_first.push_back(static_cast<std::uint32_t>(cells));
    for (std::size_t c = 1; c <= cells; ++c) count[c] += count[c - 1];  // count[c] = start of cell c
    return direct;
  }

  /// Where level 1 parks each point's cell when grouped: the top 4n bytes of min_d2. Level 2
  /// writes min_d2 group by group from the bottom, and the bytes of group g's distances end
  /// below where the cells of any later group start. memcpy, so no aliasing question.
  unsigned char* parked() {
    static_assert(sizeof(Scalar) >= sizeof(std::uint32_t), "a cell index must fit in a Scalar");
    return reinterpret_cast<unsigned char*>(min_d2.data()) +
           (sizeof(Scalar) - sizeof(std::uint32_t)) * static_cast<std::size_t>(min_d2.size());
  }

  /// Level 1: scatter into the groups, or straight into the cells (stable).
  template <typename Derived>
  void scatter(const Eigen::MatrixBase<Derived>& p, const std::uint32_t* cell, bool direct) {
    const Eigen::Index n = p.cols();
    if (direct) {
      slot.assign(count.begin(), count.end() - 1);
    } else {
      slot.resize(group_first.size() - 1);
      for (std::size_t g = 0; g + 1 < group_first.size(); ++g) slot[g] = count[group_first[g]];
    }
    auto put = [&](Eigen::Index at, Eigen::Index i) {
      x[at] = static_cast<Scalar>(p(0, i));
      y[at] = static_cast<Scalar>(p(1, i));
      z[at] = static_cast<Scalar>(p(2, i));
      original[at] = static_cast<std::uint32_t>(i);
    };
    if (direct) {
      for (Eigen::Index i = 0; i < n; ++i) put(slot[cell[i]]++, i);
    } else {
      unsigned char* park = parked();
      for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Index at = slot[group_of[cell[i]]]++;
        put(at, i);
        std::memcpy(park + sizeof(std::uint32_t) * static_cast<std::size_t>(at), cell + i, sizeof(std::uint32_t));
      }
    }
  }

  /// Level 2 of one group of several cells: sorted into its cells through the buffer (stable).
  void sort_group(std::size_t c0, std::size_t c1) {
    const Eigen::Index s0 = count[c0], s1 = count[c1], len = s1 - s0;
    const auto ulen = static_cast<std::size_t>(len);
    buffer_xyz.resize(3 * ulen);
    buffer_index.resize(2 * ulen);  // input indices, then cells
    Scalar* bx = buffer_xyz.data();
    Scalar* by = bx + len;
    Scalar* bz = by + len;
    std::uint32_t* bi = buffer_index.data();
    std::uint32_t* bc = bi + len;
    std::copy(&x[s0], &x[s0] + len, bx);
    std::copy(&y[s0], &y[s0] + len, by);
    std::copy(&z[s0], &z[s0] + len, bz);
    std::copy(original + s0, original + s1, bi);
    std::memcpy(bc, parked() + sizeof(std::uint32_t) * static_cast<std::size_t>(s0), sizeof(std::uint32_t) * ulen);
    slot.resize(std::max(slot.size(), c1 - c0));
    for (std::size_t c = c0; c < c1; ++c) slot[c - c0] = count[c];
    for (Eigen::Index j = 0; j < len; ++j) {
      const Eigen::Index at = slot[bc[j] - c0]++;
      x[at] = bx[j];
      y[at] = by[j];
      z[at] = bz[j];
      original[at] = bi[j];
    }
  }

  /// Per group: level 2, then its cells' boxes and first cached distances while the group is
  /// still in cache.
  void sort_groups(bool direct, const Eigen::Matrix<Scalar, 3, 1>& from) {
    const Scalar f0 = from(0), f1 = from(1), f2 = from(2);
    for (std::size_t g = 0; g + 1 < group_first.size(); ++g) {
      const std::size_t c0 = group_first[g], c1 = group_first[g + 1];
      if (!direct && c1 - c0 > 1 && count[c1] > count[c0]) sort_group(c0, c1);
      for (std::size_t c = c0; c < c1; ++c) {
        const Eigen::Index b0 = count[c], len_c = count[c + 1] - b0;
        if (len_c == 0) continue;
        begin.push_back(b0);
        const auto cx = x.segment(b0, len_c), cy = y.segment(b0, len_c), cz = z.segment(b0, len_c);
        lo[0].push_back(cx.minCoeff());
        lo[1].push_back(cy.minCoeff());
        lo[2].push_back(cz.minCoeff());
        hi[0].push_back(cx.maxCoeff());
        hi[1].push_back(cy.maxCoeff());
        hi[2].push_back(cz.maxCoeff());
        min_d2.segment(b0, len_c) = (cx - f0).square() + (cy - f1).square() + (cz - f2).square();
      }
    }
  }

  int dims_[3] = {1, 1, 1};
  double inv_h_ = 0;
  Eigen::Matrix<Scalar, 3, 1> box_lo_ = Eigen::Matrix<Scalar, 3, 1>::Zero();
  std::vector<Eigen::Index> count, slot;
  std::vector<std::uint32_t> group_of, group_first, buffer_index;
  std::vector<Scalar> buffer_xyz;
};

/// Scratch memory of the FPS kernel (see FpsWorkspace in sampling/fps.hpp).
template <typename Scalar>
struct FpsScratch {
  ScratchArena arena;
  FpsBuckets<Scalar> buckets;
  std::vector<Scalar> bucket_max_d2, bucket_best_score;
  std::vector<Eigen::Index> bucket_best;
};

/// Greedy farthest-point selection, exact, with bucket pruning: a pick s can only lower the
/// cached distances of a bucket whose box is closer to s than the bucket's largest cached
/// distance, so far buckets are skipped whole (the idea of bucket-based FPS, e.g. QuickFPS,
/// Han et al. 2023). The arithmetic per point is that of the plain loop, so the picks are
/// identical to the textbook algorithm.
///  - first >= 0 forces the first pick; otherwise the first pick maximises the squared
///    distance to `seed` (times weights2). With keep_seed the seed then stays in the picked
///    set for every later pick (PVNet's init_center: its min-distance array starts at the
///    squared distance to the seed and is only ever lowered); otherwise it is forgotten.
///  - weights2 (optional, input order, all > 0): the score is min_d2 * weights2, so the
///    argmax is that of distance * weight.
/// Picked points get a cached distance of -1, so they are never picked twice, even when all
/// distances are 0. Ties go to the lowest index. `picks` and `scores` get k entries (score =
/// sqrt of the winning squared score; +inf for a forced first pick).
template <typename Scalar, typename Derived>
void farthest_point_kernel(const Eigen::MatrixBase<Derived>& points, const Eigen::Matrix<Scalar, 3, 1>& seed,
                           const Eigen::Array<Scalar, Eigen::Dynamic, 1>* weights2_input, Eigen::Index first,
                           bool keep_seed, Eigen::Index k, std::vector<Eigen::Index>& picks,
                           std::vector<Scalar>& scores, FpsScratch<Scalar>& scratch,
                           const Eigen::Matrix<Scalar, 3, 1>& box_lo, const Eigen::Matrix<Scalar, 3, 1>& box_hi) {
  const Eigen::Index n = points.cols();
  picks.clear();
  scores.clear();
  picks.reserve(static_cast<std::size_t>(k));
  scores.reserve(static_cast<std::size_t>(k));
  const bool weighted = weights2_input != nullptr;
  // The cached distances start as those to the first pick (a forced one) or to the seed,
  // filled while the points are bucketed (one pass over them less).
  const Eigen::Matrix<Scalar, 3, 1> first_point =
      first >= 0 ? Eigen::Matrix<Scalar, 3, 1>(points.col(first).template cast<Scalar>()) : seed;
  scratch.buckets.build(points, weighted, scratch.arena, box_lo, box_hi, first_point, first);
  FpsBuckets<Scalar>& buckets = scratch.buckets;
  const std::size_t nb = buckets.size();
  auto& weights2 = buckets.weights2;
  auto& min_d2 = buckets.min_d2;
  if (weighted)
    for (Eigen::Index j = 0; j < n; ++j) weights2[j] = (*weights2_input)[buckets.original[j]];
  auto& bucket_max_d2 = scratch.bucket_max_d2;
  auto& bucket_best_score = scratch.bucket_best_score;
  auto& bucket_best = scratch.bucket_best;  // bucket-order index of the bucket's best score
  bucket_max_d2.assign(nb, Scalar(0));
  bucket_best_score.assign(nb, Scalar(0));
  bucket_best.assign(nb, -1);  // found on demand (best_in)
  // A bucket's largest cached distance and best score (vectorised reductions); the index
  // of its best is found only when needed (the global winner, or a tie), -1 until then.
  auto rescan = [&](std::size_t b) {
    const Eigen::Index b0 = buckets.begin[b], len = buckets.begin[b + 1] - b0;
    const auto d = min_d2.segment(b0, len);
    bucket_max_d2[b] = d.maxCoeff();
    bucket_best_score[b] = weighted ? (d * weights2.segment(b0, len)).maxCoeff() : bucket_max_d2[b];
    bucket_best[b] = -1;
  };
  auto best_in = [&](std::size_t b) {
    if (bucket_best[b] < 0) {
      const Eigen::Index b0 = buckets.begin[b], b1 = buckets.begin[b + 1];
      const Scalar best = bucket_best_score[b];
      for (Eigen::Index j = b0; j < b1; ++j)
        if ((weighted ? min_d2[j] * weights2[j] : min_d2[j]) == best) {
          bucket_best[b] = j;  // first in bucket = lowest input index (stable bucketing)
          break;
        }
    }
    return bucket_best[b];
  };
  auto global_best = [&](Scalar& score) {
    std::size_t best = 0;
    for (std::size_t b = 1; b < nb; ++b) {
      const Scalar s = bucket_best_score[b];
      if (s > bucket_best_score[best] ||
          (s == bucket_best_score[best] && buckets.original[best_in(b)] < buckets.original[best_in(best)])) {
        best = b;
      }
    }
    score = bucket_best_score[best];
    return best_in(best);
  };
  Eigen::Index pick = -1;
  Scalar score = std::numeric_limits<Scalar>::infinity();
  Eigen::Index step = 0;
  if (first >= 0) {
    // The forced first pick, whose update of every cached distance the build already made
    // (min(inf, d) = d): emit it, mark it, and find the second pick.
    picks.push_back(first);
    scores.push_back(score);
    if (k == 1) return;
    min_d2[buckets.column_position] = Scalar(-1);
    for (std::size_t b = 0; b < nb; ++b) rescan(b);
    pick = global_best(score);
    step = 1;
  } else {
    for (std::size_t b = 0; b < nb; ++b) rescan(b);
    pick = global_best(score);
    if (!keep_seed) {
      // The seed is forgotten: unknown (infinite) cached distances, so every bucket is
      // visited by the second pick. With a kept seed the rescan above is exact.
      for (Eigen::Index j = 0; j < n; ++j) min_d2[j] = std::numeric_limits<Scalar>::infinity();
      std::fill(bucket_max_d2.begin(), bucket_max_d2.end(), std::numeric_limits<Scalar>::infinity());
    }
  }
  for (; step < k; ++step) {
    picks.push_back(buckets.original[pick]);
    scores.push_back(std::isinf(score) ? score : std::sqrt(std::max(score, Scalar(0))));
    if (step + 1 == k) break;
    const Scalar q[3] = {buckets.x[pick], buckets.y[pick], buckets.z[pick]};
    min_d2[pick] = Scalar(-1);
    for (std::size_t b = 0; b < nb; ++b) {
      const Eigen::Index b0 = buckets.begin[b];
      const bool holds_pick = pick >= b0 && pick < buckets.begin[b + 1];
      if (!holds_pick) {
        // Lower bound of the new squared distance over the bucket's box, summed in the
        // per-point order with the same rounding direction, so skipping is exact.
        Scalar bound = 0;
        for (int r = 0; r < 3; ++r) {
          const Scalar below = buckets.lo[r][b] - q[r], above = q[r] - buckets.hi[r][b];
          const Scalar gap = below > Scalar(0) ? below : (above > Scalar(0) ? above : Scalar(0));
          bound += gap * gap;
        }
        if (!(bound < bucket_max_d2[b])) continue;
      }
      const Eigen::Index len = buckets.begin[b + 1] - b0;
      auto d = min_d2.segment(b0, len);
      d = d.min((buckets.x.segment(b0, len) - q[0]).square() + (buckets.y.segment(b0, len) - q[1]).square() +
                (buckets.z.segment(b0, len) - q[2]).square());
      rescan(b);
    }
    pick = global_best(score);
  }
}

}  // namespace detail
}  // namespace heatpose
