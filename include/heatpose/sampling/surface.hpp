// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file sampling/surface.hpp
/// Area-weighted uniform sampling of a triangle mesh's surface, so FPS/CPS can run on dense,
/// even surface points instead of uneven CAD vertices (as PVNet does).
///
/// A face f is chosen with probability area_f / sum(area); inside it the point
/// (1 - sqrt(r1)) a + sqrt(r1)(1 - r2) b + sqrt(r1) r2 c with r1, r2 ~ U[0, 1) is uniform
/// (Osada et al., "Shape distributions", 2002). Deterministic for a given seed (own
/// splitmix64 generator: the same points on every platform and standard library).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/io/mesh_types.hpp"

namespace heatpose {

struct SurfaceSampleOptions {
  std::uint64_t seed = 0;
};

/// Points on the surface, with the face each came from.
template <typename Scalar>
struct SurfaceSamples {
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> points;  ///< 3xN, object frame
  std::vector<int> face_indices;                    ///< one per point
};

namespace detail {

/// splitmix64 (Steele, Lea, Flood 2014): tiny, fast, platform-independent.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
};

}  // namespace detail

/// `count` points uniformly distributed over the surface of `mesh` (by area). Errors
/// (InvalidArgument): no faces, a face index out of range, non-finite vertices, zero total area.
template <typename Scalar>
Expected<SurfaceSamples<Scalar>> sample_surface(const Mesh<Scalar>& mesh, Eigen::Index count,
                                               const SurfaceSampleOptions& options = SurfaceSampleOptions()) {
  if (count < 0) return Error{ErrorCode::InvalidArgument, "sample_surface: count must be >= 0"};
  if (mesh.faces.cols() == 0) return Error{ErrorCode::InvalidArgument, "sample_surface: the mesh has no faces"};
  if (mesh.faces.minCoeff() < 0 || mesh.faces.maxCoeff() >= mesh.vertices.cols())
    return Error{ErrorCode::InvalidArgument, "sample_surface: a face index is out of range"};
  if (!mesh.vertices.allFinite()) return Error{ErrorCode::InvalidArgument, "sample_surface: non-finite vertex"};
  // Cumulative areas in double: a float running sum over 10^6 faces loses small faces.
  std::vector<double> cumulative(static_cast<std::size_t>(mesh.faces.cols()));
  double total = 0;
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)).template cast<double>();
    const Eigen::Vector3d b = mesh.vertices.col(mesh.faces(1, f)).template cast<double>();
    const Eigen::Vector3d c = mesh.vertices.col(mesh.faces(2, f)).template cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[static_cast<std::size_t>(f)] = total;
  }
  if (!(total > 0)) return Error{ErrorCode::Degenerate, "sample_surface: the mesh has zero surface area"};
  SurfaceSamples<Scalar> out;
  out.points.resize(3, count);
  out.face_indices.resize(static_cast<std::size_t>(count));
  detail::SplitMix64 rng{options.seed};
  for (Eigen::Index i = 0; i < count; ++i) {
    const double target = rng.uniform() * total;
    auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
    if (it == cumulative.end()) --it;
    const auto f = static_cast<Eigen::Index>(it - cumulative.begin());
    const double s = std::sqrt(rng.uniform()), r2 = rng.uniform();
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)).template cast<double>();
    const Eigen::Vector3d b = mesh.vertices.col(mesh.faces(1, f)).template cast<double>();
    const Eigen::Vector3d c = mesh.vertices.col(mesh.faces(2, f)).template cast<double>();
    out.points.col(i) = ((1 - s) * a + s * (1 - r2) * b + s * r2 * c).template cast<Scalar>();
    out.face_indices[static_cast<std::size_t>(i)] = static_cast<int>(f);
  }
  return out;
}

/// Compiled mode (CMake HEATPOSE_COMPILED=ON, which gives users HEATPOSE_COMPILED_LIBRARY=1):
/// these instantiations, for S = float and double, are compiled once into heatpose_compiled
/// (src/), and user translation units only declare them. EXTERN is `extern` or empty.
#define HEATPOSE_INSTANTIATE_SURFACE(EXTERN, S) \
  EXTERN template Expected<SurfaceSamples<S>> sample_surface(const Mesh<S>&, Eigen::Index, const SurfaceSampleOptions&);
#if HEATPOSE_COMPILED_LIBRARY
HEATPOSE_INSTANTIATE_SURFACE(extern, float)
HEATPOSE_INSTANTIATE_SURFACE(extern, double)
#endif

}  // namespace heatpose
