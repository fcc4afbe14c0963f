// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file spatial/kdtree.hpp
/// `KdTree<Scalar>`: exact nearest, k-nearest, radius and farthest queries over 3xN points.
///
/// The tree splits each node at the median of its widest bounding-box axis (so its depth is
/// at most ceil(log2(N / leaf_size)) + 1, sorted or duplicated input included). Each inner
/// node keeps its split axis and the two children's extents along it (the left child's
/// largest and the right child's smallest coordinate), so a search carries, per axis, a lower
/// bound on the distance from the query to the current node's points and updates one axis per
/// level (Arya and Mount's incremental distance, as nanoflann does); a node is skipped when
/// the resulting squared distance cannot improve the current answer. Each node's bounding box
/// is kept apart, for the farthest-point search and the starts of the self-join's searches.
/// Build and search are iterative (explicit stacks), so no input causes deep recursion. Every
/// nearest-point query runs the one traversal, search(), with a result set that decides what
/// is kept (nearest, k-nearest, radius, and the self-join's buffered k-nearest), as nanoflann's
/// result sets do; farthest() has its own, over the boxes.
///
/// Lifetime rule: the tree keeps a pointer to the caller's matrix (for `points()`) and a
/// leaf-ordered copy for locality. The matrix must outlive the tree and must not be resized;
/// binding a temporary is a compile error. Returned indices are column indices of that matrix.
///
/// Non-finite points are never returned by nearest/k_nearest/radius_search (their distance
/// is NaN and never compares smaller); they do not cause undefined behaviour.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"

namespace heatpose {

/// One query result: a column index of the indexed points and its squared distance.
template <typename Scalar>
struct Neighbor {
  Eigen::Index index;
  Scalar squared_distance;
};

namespace detail {

/// Orders neighbours by distance, then by index (a strict weak order; NaN sorts last).
template <typename Scalar>
inline bool neighbor_less(const Neighbor<Scalar>& a, const Neighbor<Scalar>& b) {
  if (a.squared_distance < b.squared_distance) return true;
  if (b.squared_distance < a.squared_distance) return false;
  return a.index < b.index;
}
/// neighbor_less as a function object, which std::sort and the heap functions inline (a
/// function pointer they may call through).
struct NeighborLess {
  template <typename Scalar>
  bool operator()(const Neighbor<Scalar>& a, const Neighbor<Scalar>& b) const {
    return neighbor_less(a, b);
  }
};

/// A coordinate as a sort key with NaN mapped to +inf, so std::nth_element always sees a
/// strict weak order (NaN comparisons would break its bounds-free inner loops).
template <typename Scalar>
inline Scalar kdtree_sort_key(Scalar x) {
  return std::isnan(x) ? std::numeric_limits<Scalar>::infinity() : x;
}

}  // namespace detail

template <typename Scalar>
class KdTree {
  static_assert(std::is_floating_point<Scalar>::value, "KdTree<Scalar>: Scalar must be float or double");

 public:
  using Matrix3X = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

  /// Builds the tree in O(N log N). `leaf_size` (>= 1) bounds the points per leaf.
  explicit KdTree(const Matrix3X& points, int leaf_size = 16) : points_(&points) {
    HEATPOSE_ASSERT(leaf_size >= 1, "KdTree: leaf_size must be >= 1");
    leaf_size_ = std::max(1, leaf_size);
    build();
  }
  KdTree(Matrix3X&&, int = 16) = delete;  // the points must outlive the tree

  Eigen::Index size() const { return points_->cols(); }
  const Matrix3X& points() const { return *points_; }

  /// The closest point to `query` (squared Euclidean distance). Precondition: size() > 0.
  /// Does not allocate. If no point has a finite distance, returns {-1, +inf}.
  Neighbor<Scalar> nearest(const Vector3& query) const {
    HEATPOSE_ASSERT(size() > 0, "KdTree::nearest: empty tree");
    NearestSet set{order_.data(), {-1, std::numeric_limits<Scalar>::infinity()}};
    if (!nodes_.empty()) search(query, 0, set);
    return set.best;
  }

  /// The min(k, size()) closest points (fewer if some points are not finite), sorted by
  /// ascending distance (ties by index).
  /// Among points at exactly the same distance as the k-th, which are returned is
  /// unspecified. Reuses `out`'s capacity: no allocation once out.capacity() >= k.
  void k_nearest(const Vector3& query, int k, std::vector<Neighbor<Scalar>>& out) const {
    out.clear();
    HEATPOSE_ASSERT(k >= 0, "KdTree::k_nearest: k must be >= 0");
    if (k <= 0 || nodes_.empty()) return;
    const auto wanted = static_cast<std::size_t>(std::min<Eigen::Index>(k, size()));
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    if (wanted <= kSortedInsertMax) {
      KNearestSet<true> set{order_.data(), out, wanted, inf};
      search(query, 0, set);
    } else {
      KNearestSet<false> set{order_.data(), out, wanted, inf};
      search(query, 0, set);
      std::sort_heap(out.begin(), out.end(), detail::NeighborLess{});
    }
  }

  /// All points with squared distance <= radius^2, sorted by ascending distance (ties by
  /// index). A negative or NaN radius gives no points.
  void radius_search(const Vector3& query, Scalar radius, std::vector<Neighbor<Scalar>>& out) const {
    out.clear();
    if (!(radius >= Scalar(0)) || nodes_.empty()) return;
    RadiusSet set{order_.data(), out, radius * radius};
    search(query, 0, set);
    std::sort(out.begin(), out.end(), detail::NeighborLess{});
  }

  /// The point farthest from `query`, considering only points strictly farther than
  /// sqrt(min_squared_distance); returns {-1, min_squared_distance} when there is none.
  /// Used for the exact diameter (nodes whose farthest box corner is not beyond the bound
  /// are skipped). Does not allocate.
  Neighbor<Scalar> farthest(const Vector3& query, Scalar min_squared_distance = Scalar(-1)) const {
    FarthestSet set{order_.data(), {-1, min_squared_distance}};
    if (!nodes_.empty()) search_farthest(query, set);
    return set.best;
  }

  /// Column indices in leaf order (a permutation of 0..N-1): iterating queries in this
  /// order keeps consecutive searches in the same part of the tree.
  const std::vector<Eigen::Index>& leaf_order() const { return order_; }

  /// The points in leaf order, one contiguous array per axis (structure of arrays):
  /// leaf_coordinates(r)[pos] == points()(r, leaf_order()[pos]) for r in 0..2.
  const Scalar* leaf_coordinates(int axis) const {
    HEATPOSE_ASSERT(axis >= 0 && axis < 3, "KdTree::leaf_coordinates: axis must be 0, 1 or 2");
    return coords_.data() + static_cast<std::size_t>(axis) * stride_;
  }

  /// One result of for_each_k_nearest: a position in leaf order (the column
  /// leaf_order()[position] of points()) and its squared distance to the query.
  struct LeafNeighbor {
    Eigen::Index position;
    Scalar squared_distance;
  };

  /// The k nearest indexed points of every indexed point (the all-kNN self-join). Calls
  /// `visit(position, neighbors, count)` once per point, by ascending leaf-order position,
  /// where `neighbors[0..count)` (const LeafNeighbor*, unsorted, valid during the call only)
  /// are the first min(k, size()) points in the order (squared distance, column index):
  /// the query itself (distance 0) is included, and ties at the k-th distance go to the
  /// smaller column index, so the set equals that of a sort of all distances. count is
  /// smaller only when some points are not finite (never returned, as in k_nearest).
  ///
  /// Queries run in leaf order and each starts from a bound on its k-th distance: the
  /// largest distance from it to the previous query's k neighbours (k points lie within it).
  /// Candidates within the bound are kept unsorted and, when a buffer of 2k + 32 fills,
  /// cut to the k best (std::nth_element), which tightens the bound. Allocates once.
  template <typename Visit>
  void for_each_k_nearest(int k, Visit&& visit) const {
    HEATPOSE_ASSERT(k >= 0, "KdTree::for_each_k_nearest: k must be >= 0");
    const Eigen::Index n = size();
    if (n == 0) return;
    const std::size_t wanted = static_cast<std::size_t>(std::min<Eigen::Index>(std::max(k, 0), n));
    std::vector<LeafNeighbor> buffer(2 * wanted + 32);
    std::vector<Eigen::Index> previous(wanted);  // the last full answer's positions
    bool have_previous = false;
    const Scalar* x = leaf_coordinates(0);
    const Scalar* y = leaf_coordinates(1);
    const Scalar* z = leaf_coordinates(2);
    const Scalar largest = std::numeric_limits<Scalar>::max();
    // The leaves by position (their ranges tile 0..N-1 in leaf order).
    std::vector<std::int32_t> leaves;
    for (std::size_t v = 0; v < nodes_.size(); ++v)
      if (nodes_[v].left < 0) leaves.push_back(static_cast<std::int32_t>(v));
    std::sort(leaves.begin(), leaves.end(), [this](std::int32_t a, std::int32_t b) {
      return nodes_[static_cast<std::size_t>(a)].begin < nodes_[static_cast<std::size_t>(b)].begin;
    });
    std::size_t leaf = 0;
    for (Eigen::Index pos = 0; pos < n; ++pos) {
      const std::size_t i = static_cast<std::size_t>(pos);
      const Scalar q[3] = {x[i], y[i], z[i]};
      while (nodes_[static_cast<std::size_t>(leaves[leaf])].end <= pos) ++leaf;
      std::size_t count = 0;
      if (wanted > 0) {
        // Distances above `largest` (inf, NaN) are never kept, so the search never returns
        // a non-finite point.
        Scalar bound = largest;
        if (have_previous) {
          Scalar seed = 0;
          for (const Eigen::Index j : previous) seed = std::max(seed, squared_distance(j, q[0], q[1], q[2]));
          if (seed < bound) bound = seed;  // NaN (a non-finite query) keeps `largest`
        }
        // Start below the root: at the lowest node around the query whose box holds the
        // ball of squared radius `bound` strictly inside (the query lies in every box on its
        // leaf's path). A point outside that node's subtree is beyond one of its box's faces
        // (a split plane of an ancestor lies on or beyond each face), so farther than the
        // bound.
        std::int32_t start = leaves[leaf];
        while (start > 0 && !ball_inside(boxes_[static_cast<std::size_t>(start)], q, bound))
          start = parent_[static_cast<std::size_t>(start)];
        count = k_nearest_within(q, wanted, bound, buffer, start);
        // Fewer than k finite points within a finite seed cannot happen (the previous k
        // are finite); kept as a guard, e.g. for a query at overflowing distances.
        if (count < wanted && (bound < largest || start != 0)) count = k_nearest_within(q, wanted, largest, buffer, 0);
      }
      have_previous = count == wanted && wanted > 0;
      if (have_previous)
        for (std::size_t j = 0; j < wanted; ++j) previous[j] = buffer[j].position;
      visit(pos, static_cast<const LeafNeighbor*>(buffer.data()), count);
    }
  }

  /// Number of nodes (for tests and diagnostics) and depth of the deepest leaf (root = 1).
  std::size_t node_count() const { return nodes_.size(); }
  int depth() const { return depth_; }

 private:
  Scalar squared_distance(Eigen::Index i, const Vector3& q) const { return squared_distance(i, q[0], q[1], q[2]); }
  // Eigen's own 3-vector reduction: distances are bit-identical to what callers compute as
  // (p.col(i) - q).squaredNorm() (its summation order depends on Scalar and the SIMD target:
  // x^2 + (y^2 + z^2) for float, (x^2 + y^2) + z^2 for double with SSE2).
  Scalar squared_distance(Eigen::Index i, Scalar qx, Scalar qy, Scalar qz) const {
    const std::size_t j = static_cast<std::size_t>(i);
    return Vector3(coords_[j] - qx, coords_[stride_ + j] - qy, coords_[2 * stride_ + j] - qz).squaredNorm();
  }
  // What the searches read per node: 40 bytes for double (nanoflann's size), where a box is 48.
  struct Node {
    Scalar split_lo, split_hi;  // inner node: the left child's largest and the right child's
                                // smallest finite coordinate on `axis`
    std::int32_t left;          // first child (the second is left + 1), -1 for a leaf
    std::int32_t axis;          // inner node: the split axis
    Eigen::Index begin, end;    // range in coords_/order_
  };
  // A node's bounding box (finite coordinates only; 0 on an axis without one).
  struct Box {
    Vector3 lo, hi;
  };
  // A deferred node of search(): its per-axis lower bounds on |point - query| over the node's
  // points (`gap`) and the squared distance they give (`bound`).
  struct CellEntry {
    std::int32_t node;
    Scalar bound;
    Scalar gap[3];
  };
  struct StackEntry {
    std::int32_t node;
    Scalar bound;
  };
  // Median splits: depth <= 64 for any Eigen::Index-sized input. search() defers at most one
  // sibling per level; search_farthest() at most one sibling plus two fresh children.
  static constexpr int kMaxStack = 132;

  // The per-axis gaps from q to a box (0 inside it along that axis, and for a NaN coordinate).
  static void box_gaps(const Box& box, const Vector3& q, Scalar (&gap)[3]) {
    for (int r = 0; r < 3; ++r) {
      const Scalar below = box.lo[r] - q[r], above = q[r] - box.hi[r];
      gap[r] = below > Scalar(0) ? below : (above > Scalar(0) ? above : Scalar(0));
    }
  }
  // The squared distance that per-axis gaps bound. Each gap is at most the matching rounded
  // coordinate difference of any point it bounds (a gap is a rounded difference to a child's
  // extent, and rounding is monotone), and any summation order of three squares is within
  // 4 eps (relative) of the exact sum; shrinking by 16 eps (itself rounded) so keeps the bound
  // at or below the rounded distance of every such point, whatever order squared_distance's
  // reduction uses. That keeps pruning exact and for_each_k_nearest's inclusive tie rule,
  // without an Eigen vector here (which measured 20-40% slower in ADD-S's nearest searches).
  static Scalar gap_distance(const Scalar (&gap)[3]) {
    constexpr Scalar shrink = Scalar(1) - Scalar(16) * std::numeric_limits<Scalar>::epsilon();
    return (gap[0] * gap[0] + gap[1] * gap[1] + gap[2] * gap[2]) * shrink;
  }
  // Whether every point at squared distance <= bound from q (inside the box) is strictly
  // inside the box: (distance to each face)^2 > bound. False for NaN.
  static bool ball_inside(const Box& box, const Scalar (&q)[3], Scalar bound) {
    for (int r = 0; r < 3; ++r) {
      const Scalar gap = std::min(q[r] - box.lo[r], box.hi[r] - q[r]);
      if (!(gap * gap > bound) || !(gap > Scalar(0))) return false;
    }
    return true;
  }
  static Scalar box_max_distance(const Box& box, const Vector3& q) {
    Scalar d = 0;
    for (int r = 0; r < 3; ++r) {
      const Scalar gap = std::max(std::abs(q[r] - box.lo[r]), std::abs(box.hi[r] - q[r]));
      d += gap * gap;
    }
    return d;
  }

  // The one nearest-point traversal; what it keeps is up to a result set (nanoflann's
  // KNNResultSet / RadiusResultSet idea), which answers two questions:
  //   set.reaches(bound): can a node whose points lie at squared distance >= bound still
  //     change the answer (the set's current worst distance, strict or inclusive, tightening
  //     as candidates come in);
  //   set.add(position, d): a point at leaf-order `position`, squared distance d.
  // It descends depth first into the child on the query's side of the split (the left one on
  // a tie), deferring the other with its bound: the parent's per-axis gaps with the split
  // axis's raised to the distance from the query to that child's extent. The near child's gap
  // on that axis rises too when the query lies between the two children's extents. A deferred
  // node is checked again when popped (the answer may have tightened). Set::kBranchFreePush
  // defers without a branch, which the self-join's many short searches gain by.
  template <typename Set>
  void search(const Vector3& query, std::int32_t start, Set& set) const {
    const Scalar q[3] = {query[0], query[1], query[2]};
    CellEntry stack[kMaxStack];
    int top = 0;
    stack[0].node = start;
    box_gaps(boxes_[static_cast<std::size_t>(start)], query, stack[0].gap);
    stack[0].bound = gap_distance(stack[0].gap);
    top = 1;
    while (top > 0) {
      CellEntry cell = stack[--top];
      if (!set.reaches(cell.bound)) continue;
      for (;;) {
        const Node& node = nodes_[static_cast<std::size_t>(cell.node)];
        if (node.left < 0) {
          for (Eigen::Index i = node.begin; i < node.end; ++i) set.add(i, squared_distance(i, q[0], q[1], q[2]));
          break;
        }
        const int a = node.axis;
        const Scalar beyond_left = q[a] - node.split_lo;       // > 0: the query is past the left child
        const Scalar before_right = node.split_hi - q[a];      // > 0: ... and short of the right one
        const bool left_near = !(before_right < beyond_left);  // a NaN coordinate goes left
        const Scalar near_gap = left_near ? beyond_left : before_right;
        const Scalar far_gap = left_near ? before_right : beyond_left;
        HEATPOSE_ASSERT(top < kMaxStack, "KdTree: stack overflow");
        CellEntry& far = stack[top];
        far = cell;
        far.node = node.left + (left_near ? 1 : 0);
        if (far_gap > far.gap[a]) {  // false for NaN: the parent's gap stays, still a bound
          far.gap[a] = far_gap;
          far.bound = gap_distance(far.gap);
        }
        if constexpr (Set::kBranchFreePush) {
          top += set.reaches(far.bound) ? 1 : 0;
        } else if (set.reaches(far.bound)) {
          ++top;
        }
        cell.node = node.left + (left_near ? 0 : 1);
        if (near_gap > cell.gap[a]) {
          cell.gap[a] = near_gap;
          cell.bound = gap_distance(cell.gap);
          if (!set.reaches(cell.bound)) break;
        }
      }
    }
  }

  // farthest()'s traversal, over the boxes: a node's bound is its farthest corner; the child
  // with the farther corner is searched first (the right one on a tie), each child is pushed
  // only when reachable and checked again when popped.
  template <typename Set>
  void search_farthest(const Vector3& query, Set& set) const {
    StackEntry stack[kMaxStack];
    int top = 0;
    stack[top++] = {0, box_max_distance(boxes_[0], query)};
    while (top > 0) {
      const StackEntry entry = stack[--top];
      if (!set.reaches(entry.bound)) continue;
      const Node& node = nodes_[static_cast<std::size_t>(entry.node)];
      if (node.left < 0) {
        for (Eigen::Index i = node.begin; i < node.end; ++i)
          set.add(i, squared_distance(i, query[0], query[1], query[2]));
        continue;
      }
      const std::int32_t right = node.left + 1;
      const Scalar da = box_max_distance(boxes_[static_cast<std::size_t>(node.left)], query);
      const Scalar db = box_max_distance(boxes_[static_cast<std::size_t>(right)], query);
      HEATPOSE_ASSERT(top + 2 <= kMaxStack, "KdTree: stack overflow");
      if (da > db) {  // the second child goes below the first
        if (set.reaches(db)) stack[top++] = {right, db};
        if (set.reaches(da)) stack[top++] = {node.left, da};
      } else {
        if (set.reaches(da)) stack[top++] = {node.left, da};
        if (set.reaches(db)) stack[top++] = {right, db};
      }
    }
  }

  // The result sets. Each maps leaf-order positions to columns through `order` (order_).
  // nearest(): the first point met at the smallest distance (strict, so an equal one later
  // does not replace it).
  struct NearestSet {
    static constexpr bool kBranchFreePush = false;
    const Eigen::Index* order;
    Neighbor<Scalar> best;
    bool reaches(Scalar bound) const { return bound < best.squared_distance; }
    void add(Eigen::Index i, Scalar d) {
      if (d < best.squared_distance) best = {order[static_cast<std::size_t>(i)], d};
    }
  };
  // farthest(): the first point met at the largest distance above the floor it starts with.
  struct FarthestSet {
    const Eigen::Index* order;
    Neighbor<Scalar> best;
    bool reaches(Scalar bound) const { return bound > best.squared_distance; }
    void add(Eigen::Index i, Scalar d) {
      if (d > best.squared_distance) best = {order[static_cast<std::size_t>(i)], d};
    }
  };
  // k_nearest(): the `wanted` best so far; once full, only strictly nearer points and nodes
  // than the worst of them are taken. For k <= kSortedInsertMax (kSorted) they are kept sorted
  // by detail::neighbor_less, a candidate inserted from the back (nanoflann's KNNResultSet,
  // with our tie rule), the last the worst; the search meets near points first, so few
  // candidates move far: against the heap, 10000 queries on 1e5 surface points took 0.63x the
  // time at k = 10, 0.47x at k = 30, 0.67x at k = 256, but 2.5x at k = 1024. For larger k a
  // max-heap (detail::neighbor_less), whose top is the worst.
  static constexpr std::size_t kSortedInsertMax = 256;
  template <bool kSorted>
  struct KNearestSet {
    static constexpr bool kBranchFreePush = false;
    const Eigen::Index* order;
    std::vector<Neighbor<Scalar>>& out;
    std::size_t wanted;
    Scalar worst;
    bool reaches(Scalar bound) const { return bound < worst; }
    void add(Eigen::Index i, Scalar d) {
      if (!(d < worst)) return;
      const Neighbor<Scalar> candidate{order[static_cast<std::size_t>(i)], d};
      if constexpr (kSorted) {
        std::size_t j = out.size();
        if (j < wanted)
          out.push_back(candidate);
        else
          j = wanted - 1;  // the worst's slot
        Neighbor<Scalar>* o = out.data();
        for (; j > 0 && detail::neighbor_less(candidate, o[j - 1]); --j) o[j] = o[j - 1];
        o[j] = candidate;
        if (out.size() == wanted) worst = o[wanted - 1].squared_distance;
      } else {
        const detail::NeighborLess less;
        if (out.size() < wanted) {
          out.push_back(candidate);
          std::push_heap(out.begin(), out.end(), less);
        } else {
          std::pop_heap(out.begin(), out.end(), less);
          out.back() = candidate;
          std::push_heap(out.begin(), out.end(), less);
        }
        if (out.size() == wanted) worst = out.front().squared_distance;
      }
    }
  };
  // radius_search(): every point at squared distance <= r2 (inclusive, nodes too).
  struct RadiusSet {
    static constexpr bool kBranchFreePush = false;
    const Eigen::Index* order;
    std::vector<Neighbor<Scalar>>& out;
    Scalar r2;
    bool reaches(Scalar bound) const { return bound <= r2; }
    void add(Eigen::Index i, Scalar d) {
      if (d <= r2) out.push_back({order[static_cast<std::size_t>(i)], d});
    }
  };
  // for_each_k_nearest's: the first `wanted` points in the order (squared distance, column
  // index) among those at squared distance <= bound, unsorted in out[0..count). Candidates
  // within the bound are appended branch-free; when the buffer fills, std::nth_element keeps
  // the `wanted` best and the wanted-th becomes the bound. Inclusive bounds throughout, so a
  // point tied with the k-th distance but of smaller column is never pruned. A node's bound
  // never exceeds the distance of a point inside it (see gap_distance), so no such point is lost.
  struct BufferedKNearestSet {
    static constexpr bool kBranchFreePush = true;
    const Eigen::Index* order;
    LeafNeighbor* out;
    std::size_t capacity, wanted, count;
    Scalar bound;
    bool reaches(Scalar b) const { return b <= bound; }
    void add(Eigen::Index i, Scalar d) {
      out[count] = {i, d};  // kept only if within the bound
      count += d <= bound ? 1 : 0;
      if (count == capacity) {  // keep the k best; the k-th is the new bound
        keep_best();
        bound = out[wanted - 1].squared_distance;
      }
    }
    void keep_best() {
      const Eigen::Index* columns = order;
      const auto less = [columns](const LeafNeighbor& a, const LeafNeighbor& b) {
        return a.squared_distance < b.squared_distance ||
               (a.squared_distance == b.squared_distance &&
                columns[static_cast<std::size_t>(a.position)] < columns[static_cast<std::size_t>(b.position)]);
      };
      std::nth_element(out, out + static_cast<std::ptrdiff_t>(wanted) - 1, out + count, less);
      count = wanted;
    }
  };

  // for_each_k_nearest's search of one query, from node `start`; returns the count in buffer.
  std::size_t k_nearest_within(const Scalar (&q)[3], std::size_t wanted, Scalar bound,
                               std::vector<LeafNeighbor>& buffer, std::int32_t start) const {
    BufferedKNearestSet set{order_.data(), buffer.data(), buffer.size(), wanted, 0, bound};
    search(Vector3(q[0], q[1], q[2]), start, set);
    if (set.count > wanted) set.keep_best();
    return set.count;
  }

  // One point during the build: its sort keys (NaN mapped to +inf) next to its column, so
  // the selections compare contiguous values instead of reading the matrix through indices.
  struct BuildItem {
    Scalar key[3];
    Eigen::Index column;
  };

  void build() {
    const Eigen::Index n = points_->cols();
    nodes_.clear();
    boxes_.clear();
    parent_.clear();
    depth_ = 0;
    if (n == 0) return;
    const Matrix3X& p = *points_;
    std::vector<BuildItem> items(static_cast<std::size_t>(n));
    bool all_finite = true;  // then the boxes need no finiteness test per coordinate
    for (Eigen::Index i = 0; i < n; ++i) {
      items[static_cast<std::size_t>(i)] = {
          {detail::kdtree_sort_key(p(0, i)), detail::kdtree_sort_key(p(1, i)), detail::kdtree_sort_key(p(2, i))}, i};
      all_finite = all_finite && std::isfinite(p(0, i)) && std::isfinite(p(1, i)) && std::isfinite(p(2, i));
    }
    // Median splits: at most 2^ceil(log2(n / leaf_size)) leaves, twice that many nodes.
    std::size_t leaves = 1;
    while (static_cast<Eigen::Index>(leaves) * leaf_size_ < n) leaves *= 2;
    nodes_.reserve(2 * leaves);
    boxes_.reserve(nodes_.capacity());
    parent_.reserve(nodes_.capacity());
    nodes_.push_back(Node{0, 0, -1, 0, 0, n});
    boxes_.push_back(Box{Vector3(0, 0, 0), Vector3(0, 0, 0)});
    parent_.push_back(-1);
    struct Pending {
      std::int32_t node;
      int depth;
    };
    std::vector<Pending> pending{{0, 1}};
    while (!pending.empty()) {
      const Pending job = pending.back();
      pending.pop_back();
      depth_ = std::max(depth_, job.depth);
      const Eigen::Index begin = nodes_[static_cast<std::size_t>(job.node)].begin;
      const Eigen::Index end = nodes_[static_cast<std::size_t>(job.node)].end;
      const auto first = items.begin() + static_cast<std::ptrdiff_t>(begin);
      const auto last = items.begin() + static_cast<std::ptrdiff_t>(end);
      const Scalar inf = std::numeric_limits<Scalar>::infinity();
      Scalar lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
      if (all_finite) {
        for (auto it = first; it != last; ++it)
          for (int r = 0; r < 3; ++r) {
            lo[r] = std::min(lo[r], it->key[r]);
            hi[r] = std::max(hi[r], it->key[r]);
          }
      } else {
        for (auto it = first; it != last; ++it)
          for (int r = 0; r < 3; ++r) {
            const Scalar c = it->key[r];
            if (!std::isfinite(c)) continue;  // the box holds finite coordinates only
            lo[r] = std::min(lo[r], c);
            hi[r] = std::max(hi[r], c);
          }
      }
      for (int r = 0; r < 3; ++r)
        if (lo[r] > hi[r]) lo[r] = hi[r] = Scalar(0);  // no finite coordinate on this axis
      boxes_[static_cast<std::size_t>(job.node)] = Box{Vector3(lo[0], lo[1], lo[2]), Vector3(hi[0], hi[1], hi[2])};
      int axis = 0;
      const Scalar extent[3] = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
      if (extent[1] > extent[axis]) axis = 1;
      if (extent[2] > extent[axis]) axis = 2;
      if (end - begin <= leaf_size_) {
        // A leaf's points sorted along its widest axis: consecutive queries in leaf order are
        // then close, which for_each_k_nearest's seed bound relies on.
        std::sort(first, last, [axis](const BuildItem& u, const BuildItem& v) {
          return u.key[axis] < v.key[axis] || (!(v.key[axis] < u.key[axis]) && u.column < v.column);
        });
        continue;
      }
      const Eigen::Index mid = begin + (end - begin) / 2;
      std::nth_element(first, items.begin() + static_cast<std::ptrdiff_t>(mid), last,
                       [axis](const BuildItem& u, const BuildItem& v) { return u.key[axis] < v.key[axis]; });
      const auto left = static_cast<std::int32_t>(nodes_.size());
      nodes_.push_back(Node{0, 0, -1, 0, begin, mid});
      nodes_.push_back(Node{0, 0, -1, 0, mid, end});
      boxes_.push_back(Box{Vector3(0, 0, 0), Vector3(0, 0, 0)});
      boxes_.push_back(Box{Vector3(0, 0, 0), Vector3(0, 0, 0)});
      parent_.push_back(job.node);
      parent_.push_back(job.node);
      nodes_[static_cast<std::size_t>(job.node)].left = left;
      nodes_[static_cast<std::size_t>(job.node)].axis = axis;
      pending.push_back({left, job.depth + 1});
      pending.push_back({left + 1, job.depth + 1});
    }
    // The split extents, now that every child's box is known.
    for (Node& node : nodes_)
      if (node.left >= 0) {
        node.split_lo = boxes_[static_cast<std::size_t>(node.left)].hi[node.axis];
        node.split_hi = boxes_[static_cast<std::size_t>(node.left) + 1].lo[node.axis];
      }
    stride_ = static_cast<std::size_t>(n);
    order_.resize(stride_);
    coords_.resize(3 * stride_);
    for (std::size_t i = 0; i < stride_; ++i) {
      const Eigen::Index column = items[i].column;
      order_[i] = column;
      for (int r = 0; r < 3; ++r) coords_[static_cast<std::size_t>(r) * stride_ + i] = p(r, column);
    }
  }

  const Matrix3X* points_;
  int leaf_size_ = 16;
  int depth_ = 0;
  std::vector<Eigen::Index> order_;  // leaf order -> column of *points_
  std::vector<Scalar> coords_;       // the points in leaf order: all x, then all y, then all z
  std::size_t stride_ = 0;           // = N, the offset between the coordinate blocks
  std::vector<Node> nodes_;
  std::vector<Box> boxes_;            // boxes_[v]: node v's bounding box
  std::vector<std::int32_t> parent_;  // parent of each node, -1 for the root
};

using KdTreeF = KdTree<float>;
using KdTreeD = KdTree<double>;

}  // namespace heatpose
