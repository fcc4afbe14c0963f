// nanoflann as a benchmark peer (bench_sampling, bench_metrics; HEATPOSE_HAVE_NANOFLANN): its
// duck-typed dataset adaptor over a 3xN matrix (no copy; the matrix must outlive it) and the
// tree type, with its default leaf size (10) and exact search.
#pragma once

#include <cstddef>

#include <Eigen/Core>
#include <nanoflann.hpp>

namespace heatpose_bench {

struct NanoflannCloud {
  const Eigen::Matrix3Xd& p;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(p.cols()); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return p(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(i));
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using NanoflannTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, NanoflannCloud>, NanoflannCloud, 3>;

}  // namespace heatpose_bench
