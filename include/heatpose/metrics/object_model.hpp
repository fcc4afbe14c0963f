// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file metrics/object_model.hpp
/// `ObjectModel<Scalar>`: one object prepared for scoring many poses. Holds its own copy of
/// the model points (object frame, model units), the exact diameter (max pairwise distance,
/// BOP's models_info "diameter"), whether the object is scored with ADD-S (LINEMOD: eggbox
/// and glue), the BOP symmetry transformations for MSSD / MSPD, and a kd-tree and a uniform
/// grid built ONCE over the object-frame points. ADD-S queries move the truth-posed points
/// into the estimate's object frame (see metrics/adds.hpp), so no index is built per pose.
///
///   auto model = heatpose::ObjectModelD::create(mesh.vertices, {/*symmetric=*/true});
///   if (!model) return fail(model.error().message);
///   auto e = model->add_or_adds(estimate, truth);            // ADD-S here: symmetric
///   bool ok = e && *e < model->threshold(0.1);                 // 10% of the diameter
///
/// To score as the HeatNet authors' code did (ADD over the 50 keypoints, see metrics/add.hpp)
/// build a second model from the keypoints with `diameter` set to the full model's.
///
/// ADD-S asks its N queries in the grid's cell order, so consecutive searches stay in cache.
/// Copying deep-copies the points and the grid and rebuilds the tree (O(N log N)); moving is
/// cheap and keeps both (the points live on the heap, so their address survives the move). A
/// moved-from model may only be assigned to or destroyed.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/metrics/detail/validate.hpp"
#include "heatpose/metrics/add.hpp"
#include "heatpose/metrics/adds.hpp"
#include "heatpose/metrics/bop.hpp"
#include "heatpose/metrics/errors.hpp"
#include "heatpose/spatial/kdtree.hpp"
#include "heatpose/spatial/uniform_grid.hpp"
#include "heatpose/spatial/points.hpp"

namespace heatpose {

template <typename Scalar>
struct ObjectModelOptions {
  /// Score with ADD-S in add_or_adds() (objects with indistinguishable views).
  bool symmetric = false;
  /// > 0: use this diameter (e.g. models_info.json's, or the full mesh's for a keypoint
  /// model); otherwise the exact diameter of the points is computed.
  Scalar diameter = Scalar(0);
  /// Symmetry transformations for mssd() / mspd(), from symmetry_transformations(); empty
  /// means the identity only.
  std::vector<Pose<Scalar>> symmetries;
  /// Kd-tree leaf size (32 measured fastest for ADD-S on 5k-40k-point models).
  int leaf_size = 32;
};

template <typename Scalar>
class ObjectModel {
 public:
  using Matrix3X = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;

  /// Copies `points` (3xN, object frame) and builds the tree. Errors: InvalidArgument for
  /// empty / non-3xN / non-finite points, a non-finite symmetry or options.diameter,
  /// leaf_size < 1; Degenerate when all points coincide and no diameter is given.
  template <typename Derived>
  static Expected<ObjectModel> create(const Eigen::MatrixBase<Derived>& points,
                                      ObjectModelOptions<Scalar> options = ObjectModelOptions<Scalar>());

  ObjectModel(const ObjectModel& other)
      : points_(other.points_ ? std::make_unique<Matrix3X>(*other.points_) : nullptr),
        tree_(points_ ? std::make_unique<KdTree<Scalar>>(*points_, other.leaf_size_) : nullptr),
        grid_(other.grid_ ? std::make_unique<UniformGrid<Scalar>>(*other.grid_) : nullptr),
        diameter_(other.diameter_),
        symmetric_(other.symmetric_),
        symmetries_(other.symmetries_),
        leaf_size_(other.leaf_size_) {}
  ObjectModel(ObjectModel&&) noexcept = default;
  ObjectModel& operator=(const ObjectModel& other) {
    if (this != &other) *this = ObjectModel(other);
    return *this;
  }
  ObjectModel& operator=(ObjectModel&&) noexcept = default;
  ~ObjectModel() = default;

  const Matrix3X& points() const { return *points_; }
  Eigen::Index size() const { return points_->cols(); }
  Scalar diameter() const { return diameter_; }
  bool symmetric() const { return symmetric_; }
  const std::vector<Pose<Scalar>>& symmetries() const { return symmetries_; }
  const KdTree<Scalar>& tree() const { return *tree_; }

  /// `fraction` * diameter: the ADD(-S) correctness threshold (LINEMOD: 0.1).
  Scalar threshold(Scalar fraction = Scalar(0.1)) const { return fraction * diameter_; }

  /// ADD over the model points (metrics/add.hpp). Errors: non-finite poses.
  Expected<Scalar> add(const Pose<Scalar>& estimate, const Pose<Scalar>& truth) const;

  /// ADD-S with the stored grid and tree (metrics/adds.hpp): N exact nearest-neighbour queries.
  Expected<Scalar> adds(const Pose<Scalar>& estimate, const Pose<Scalar>& truth) const;

  /// ADD-S when the model is symmetric, else ADD ("ADD(-S)" of the LINEMOD tables).
  Expected<Scalar> add_or_adds(const Pose<Scalar>& estimate, const Pose<Scalar>& truth) const {
    return symmetric_ ? adds(estimate, truth) : add(estimate, truth);
  }

  /// MSSD with the stored symmetries (metrics/bop.hpp).
  Expected<Scalar> mssd(const Pose<Scalar>& estimate, const Pose<Scalar>& truth) const;

  /// MSPD with the stored symmetries (metrics/bop.hpp), in pixels.
  template <template <typename> class CameraT>
  Expected<Scalar> mspd(const Pose<Scalar>& estimate, const Pose<Scalar>& truth, const CameraT<Scalar>& camera) const {
    return mspd_error(*points_, estimate, truth, camera, symmetries_);
  }

  /// Mean 2D projection error in pixels (metrics/errors.hpp).
  template <template <typename> class CameraT>
  Expected<Scalar> projection_error(const Pose<Scalar>& estimate, const Pose<Scalar>& truth,
                                    const CameraT<Scalar>& camera) const {
    return projection_error_2d(*points_, estimate, truth, camera);
  }

 private:
  ObjectModel() = default;

  std::unique_ptr<Matrix3X> points_;           // heap: the tree points here, and moves keep the address
  std::unique_ptr<KdTree<Scalar>> tree_;       // over *points_
  std::unique_ptr<UniformGrid<Scalar>> grid_;  // over the points too (ADD-S), unless they overflow
  Scalar diameter_ = 0;
  bool symmetric_ = false;
  std::vector<Pose<Scalar>> symmetries_;
  int leaf_size_ = 32;
};

template <typename Scalar>
auto ObjectModel<Scalar>::mssd(const Pose<Scalar>& estimate, const Pose<Scalar>& truth) const -> Expected<Scalar> {
  if (Status s = detail::validate_metric_poses(estimate, truth, "ObjectModel::mssd"); !s) return s.error();
  return detail::mssd_unchecked(*points_, estimate, truth, symmetries_);
}

template <typename Scalar>
auto ObjectModel<Scalar>::adds(const Pose<Scalar>& estimate, const Pose<Scalar>& truth) const -> Expected<Scalar> {
  if (Status s = detail::validate_metric_poses(estimate, truth, "ObjectModel::adds"); !s) return s.error();
  if (Status s = detail::validate_adds_estimate(estimate, "ObjectModel::adds"); !s) return s.error();
  if (grid_) return detail::adds_error_with_grid(*grid_, *points_, tree_.get(), estimate, truth);
  return detail::adds_error_with_tree(*tree_, estimate, truth);
}

template <typename Scalar>
auto ObjectModel<Scalar>::add(const Pose<Scalar>& estimate, const Pose<Scalar>& truth) const -> Expected<Scalar> {
  if (Status s = detail::validate_metric_poses(estimate, truth, "ObjectModel::add"); !s) return s.error();
  return detail::add_error_unchecked(*points_, estimate, truth);
}

/// Defined outside the class so that it is not implicitly inline: compiled mode's extern
/// template then keeps its body out of user translation units.
template <typename Scalar>
template <typename Derived>
Expected<ObjectModel<Scalar>> ObjectModel<Scalar>::create(const Eigen::MatrixBase<Derived>& points,
                                                          ObjectModelOptions<Scalar> options) {
  if (Status s = detail::validate_metric_points(points, "ObjectModel::create"); !s) return s.error();
  if (!std::isfinite(options.diameter))
    return Error{ErrorCode::InvalidArgument, "ObjectModel::create: the given diameter is not finite"};
  if (options.leaf_size < 1) return Error{ErrorCode::InvalidArgument, "ObjectModel::create: leaf_size must be >= 1"};
  for (const Pose<Scalar>& s : options.symmetries)
    if (!s.is_finite()) return Error{ErrorCode::InvalidArgument, "ObjectModel::create: a symmetry is not finite"};
  ObjectModel model;
  model.points_ = std::make_unique<Matrix3X>(points.template cast<Scalar>());
  model.diameter_ = options.diameter > Scalar(0) ? options.diameter : point_diameter(*model.points_);
  if (!(model.diameter_ > Scalar(0)))
    return Error{ErrorCode::Degenerate, "ObjectModel::create: all points coincide (diameter 0)"};
  model.symmetric_ = options.symmetric;
  model.symmetries_ = std::move(options.symmetries);
  model.leaf_size_ = options.leaf_size;
  model.tree_ = std::make_unique<KdTree<Scalar>>(*model.points_, model.leaf_size_);
  model.grid_ = std::make_unique<UniformGrid<Scalar>>(*model.points_, 1);
  if (model.grid_->size() == 0) model.grid_.reset();  // points the grid rejects (an overflowing range)
  return model;
}

using ObjectModelF = ObjectModel<float>;
using ObjectModelD = ObjectModel<double>;

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_OBJECT_MODEL(EXTERN, S)                                      \
  EXTERN template Expected<S> ObjectModel<S>::add(const Pose<S>&, const Pose<S>&) const;  \
  EXTERN template Expected<S> ObjectModel<S>::adds(const Pose<S>&, const Pose<S>&) const; \
  EXTERN template Expected<S> ObjectModel<S>::mssd(const Pose<S>&, const Pose<S>&) const; \
  EXTERN template Expected<ObjectModel<S>> ObjectModel<S>::create(                        \
      const Eigen::MatrixBase<Eigen::Matrix<S, 3, Eigen::Dynamic>>&, ObjectModelOptions<S>);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_OBJECT_MODEL(extern, float)
HEATPOSE_INSTANTIATE_OBJECT_MODEL(extern, double)
#endif

}  // namespace heatpose
