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
using SurfaceSamplesF = SurfaceSamples<float>;
using SurfaceSamplesD = SurfaceSamples<double>;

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

/// The most samples one sample_surface call draws (2^28: 6 GB of double points), so that an
/// absurd count is an error rather than an allocation failure.
constexpr Eigen::Index kMaxSurfaceSamples = Eigen::Index(1) << 28;

/// `count` points uniformly distributed over the surface of `mesh` (by area). Errors
/// (InvalidArgument): count < 0 or > kMaxSurfaceSamples, no faces, a face index out of range,
/// non-finite vertices, zero total area.
template <typename Scalar>
Expected<SurfaceSamples<Scalar>> sample_surface(const Mesh<Scalar>& mesh, Eigen::Index count,
                                                const SurfaceSampleOptions& options = SurfaceSampleOptions()) {
  if (count < 0) return Error{ErrorCode::InvalidArgument, "sample_surface: count must be >= 0"};
  if (count > kMaxSurfaceSamples)
    return Error{ErrorCode::InvalidArgument, "sample_surface: count " + std::to_string(count) +
                                                 " exceeds the maximum " + std::to_string(kMaxSurfaceSamples) +
                                                 " (2^28 samples)"};
  if (mesh.faces.cols() == 0) return Error{ErrorCode::InvalidArgument, "sample_surface: the mesh has no faces"};
  const Eigen::Index num_vertices = mesh.vertices.cols();
  for (Eigen::Index i = 0; i < mesh.faces.size(); ++i)
    if (mesh.faces.data()[i] < 0 || mesh.faces.data()[i] >= num_vertices)
      return Error{ErrorCode::InvalidArgument, "sample_surface: a face index is out of range"};
  for (Eigen::Index i = 0; i < mesh.vertices.size(); ++i)
    if (!std::isfinite(mesh.vertices.data()[i]))
      return Error{ErrorCode::InvalidArgument, "sample_surface: non-finite vertex"};
  // Corners of face f in double (element loops: no Eigen expression family to compile).
  auto corners = [&mesh](Eigen::Index f, double(&v)[3][3]) {
    for (int k = 0; k < 3; ++k)
      for (int r = 0; r < 3; ++r) v[k][r] = static_cast<double>(mesh.vertices(r, mesh.faces(k, f)));
  };
  // Cumulative areas in double: a float running sum over 10^6 faces loses small faces.
  std::vector<double> cumulative(static_cast<std::size_t>(mesh.faces.cols()));
  double total = 0;
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    double v[3][3];
    corners(f, v);
    const double e[3] = {v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]};
    const double g[3] = {v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]};
    const double n[3] = {e[1] * g[2] - e[2] * g[1], e[2] * g[0] - e[0] * g[2], e[0] * g[1] - e[1] * g[0]};
    total += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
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
    double v[3][3];
    corners(f, v);
    const double wa = 1 - s, wb = s * (1 - r2), wc = s * r2;
    for (int r = 0; r < 3; ++r) out.points(r, i) = static_cast<Scalar>(wa * v[0][r] + wb * v[1][r] + wc * v[2][r]);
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
