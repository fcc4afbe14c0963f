// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file synth/demo_setup.hpp
/// The demo drill as the examples, tests and benchmarks set it up, in one place: K
/// farthest-point keypoints on an area-uniform surface sample, the exact diameter, the
/// LINEMOD camera and the default heatmap codec.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/heatmap/codec.hpp"
#include "heatpose/io/mesh_types.hpp"
#include "heatpose/sampling/fps.hpp"
#include "heatpose/sampling/surface.hpp"
#include "heatpose/spatial/points.hpp"
#include "heatpose/synth/shapes.hpp"

namespace heatpose {
namespace synth {

template <typename Scalar>
struct DemoSetup {
  Mesh<Scalar> mesh;                                   ///< synth::demo_object(), mm
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> keypoints;  ///< 3xK, object frame
  Scalar diameter = 0;                                 ///< point_diameter of the vertices
  PinholeCamera<Scalar> camera = linemod_camera<Scalar>();
  HeatmapCodec<Scalar> codec;
};

/// The demo object with `num_keypoints` FPS keypoints chosen among `surface_samples` surface
/// samples drawn with `seed`.
template <typename Scalar>
Expected<DemoSetup<Scalar>> make_demo_setup(Eigen::Index num_keypoints, Eigen::Index surface_samples,
                                            std::uint64_t seed) {
  DemoSetup<Scalar> setup;
  setup.mesh = demo_object<Scalar>();
  const auto surface = sample_surface(setup.mesh, surface_samples, SurfaceSampleOptions{seed});
  if (!surface) return surface.error();
  const auto picks = farthest_point_sampling(surface->points, num_keypoints);
  if (!picks) return picks.error();
  setup.keypoints.resize(3, num_keypoints);
  for (Eigen::Index k = 0; k < num_keypoints; ++k)
    setup.keypoints.col(k) = surface->points.col((*picks)[static_cast<std::size_t>(k)]);
  setup.diameter = point_diameter(setup.mesh.vertices);
  return setup;
}

}  // namespace synth
}  // namespace heatpose
