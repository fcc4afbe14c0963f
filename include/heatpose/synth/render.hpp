// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file synth/render.hpp
/// A small z-buffer rasterizer for synthetic scenes: renders a triangle mesh at a pose into
/// depth, mask, face index and a Lambert-shaded grey image, so the whole geometry path can be
/// tested and benchmarked without a network or a dataset.
///
/// Conventions: the pose maps object to camera (p_cam = R p_obj + t); pixel (u, v) is sampled
/// at its centre, integer coordinates (README, "Conventions"); depth is camera-frame z in the
/// model's units (0 = no surface). Depth is interpolated perspective-correctly (1/z is affine
/// in screen space). Triangles with a vertex closer than `near` are skipped (no clipping):
/// meant for objects in front of the camera, as in pose benchmarks.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/core/tensor_view.hpp"

namespace heatpose {
namespace synth {

template <typename Scalar>
struct RasterOptions {
  int width = 640;
  int height = 480;
  Scalar near_plane = Scalar(1);  ///< triangles with a vertex at z < near are skipped
  /// Direction towards the light, camera frame (need not be normalised).
  Eigen::Matrix<Scalar, 3, 1> light_direction = Eigen::Matrix<Scalar, 3, 1>(Scalar(-0.3), Scalar(-0.5), Scalar(-1));
  Scalar ambient = Scalar(0.25);  ///< shade = ambient + (1 - ambient) |n . l|
  std::uint8_t background = 40;   ///< grey level where no surface is hit
};

/// Row-major images, width x height. `depth` is 0 and `face` is -1 where nothing is hit.
struct RenderedView {
  int width = 0;
  int height = 0;
  std::vector<float> depth;         ///< camera-frame z, model units
  std::vector<std::uint8_t> mask;   ///< 255 on the object, 0 elsewhere
  std::vector<int> face;            ///< index of the visible triangle
  std::vector<std::uint8_t> shade;  ///< Lambert-shaded grey image

  float depth_at(int u, int v) const { return depth[static_cast<std::size_t>(v * width + u)]; }
  /// The depth image as a [H, W] view (valid while this object lives).
  TensorView<const float, 2> depth_view() const { return TensorView<const float, 2>(depth.data(), {height, width}); }
  /// The tightest box (pixel-centre convention: edges at +-0.5 around the pixels) around the
  /// mask; w == 0 when the object is not visible.
  struct Bounds {
    double x = 0, y = 0, w = 0, h = 0;
  };
  Bounds mask_bounds() const {
    int u0 = width, v0 = height, u1 = -1, v1 = -1;
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u)
        if (mask[static_cast<std::size_t>(v * width + u)]) {
          u0 = std::min(u0, u);
          v0 = std::min(v0, v);
          u1 = std::max(u1, u);
          v1 = std::max(v1, v);
        }
    if (u1 < 0) return {};
    return {u0 - 0.5, v0 - 0.5, static_cast<double>(u1 - u0 + 1), static_cast<double>(v1 - v0 + 1)};
  }
};

/// Renders `faces` (3xF vertex indices) of `vertices` (3xN, object frame) at `cam_T_obj`.
/// Fails for invalid intrinsics, a non-finite pose, a non-positive image size or a face
/// index out of range.
template <typename Scalar>
Expected<RenderedView> render_mesh(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& vertices,
                                   const Eigen::Matrix<int, 3, Eigen::Dynamic>& faces, const Pose<Scalar>& cam_T_obj,
                                   const PinholeCamera<Scalar>& camera, const RasterOptions<Scalar>& options = {}) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  if (Status s = camera.validate(); !s) return s.error();
  if (!cam_T_obj.is_finite()) return Error{ErrorCode::InvalidArgument, "render_mesh: non-finite pose"};
  if (options.width <= 0 || options.height <= 0 || options.width > 16384 || options.height > 16384)
    return Error{ErrorCode::InvalidArgument, "render_mesh: image size must be in [1, 16384]"};
  const Eigen::Index n = vertices.cols();
  for (Eigen::Index f = 0; f < faces.cols(); ++f)
    for (int c = 0; c < 3; ++c)
      if (faces(c, f) < 0 || faces(c, f) >= n)
        return Error{ErrorCode::InvalidArgument, "render_mesh: face " + std::to_string(f) + " has vertex index " +
                                                     std::to_string(faces(c, f)) + " out of range"};

  RenderedView view;
  view.width = options.width;
  view.height = options.height;
  const std::size_t pixels = static_cast<std::size_t>(options.width) * static_cast<std::size_t>(options.height);
  view.depth.assign(pixels, 0.f);
  view.mask.assign(pixels, 0);
  view.face.assign(pixels, -1);
  view.shade.assign(pixels, options.background);
  std::vector<Scalar> zbuffer(pixels, std::numeric_limits<Scalar>::infinity());

  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> p_cam = cam_T_obj.apply(vertices);
  Vector3 light = options.light_direction;
  light = light.norm() > 0 ? Vector3(light.normalized()) : Vector3(0, 0, -1);

  for (Eigen::Index f = 0; f < faces.cols(); ++f) {
    const Vector3 a = p_cam.col(faces(0, f)), b = p_cam.col(faces(1, f)), c = p_cam.col(faces(2, f));
    if (!(a.z() >= options.near_plane && b.z() >= options.near_plane && c.z() >= options.near_plane)) continue;
    const auto pa = camera.project(a), pb = camera.project(b), pc = camera.project(c);
    const Scalar area = (pb.x() - pa.x()) * (pc.y() - pa.y()) - (pb.y() - pa.y()) * (pc.x() - pa.x());
    if (!(std::abs(area) > Scalar(1e-12))) continue;  // degenerate on screen (or NaN)
    Vector3 normal = (b - a).cross(c - a);
    const Scalar nn = normal.norm();
    const Scalar lambert = nn > 0 ? std::abs(normal.dot(light)) / nn : Scalar(0);
    const auto grey = static_cast<std::uint8_t>(
        std::lround(Scalar(255) * std::min(Scalar(1), options.ambient + (Scalar(1) - options.ambient) * lambert)));

    const Scalar min_x = std::min({pa.x(), pb.x(), pc.x()}), max_x = std::max({pa.x(), pb.x(), pc.x()});
    const Scalar min_y = std::min({pa.y(), pb.y(), pc.y()}), max_y = std::max({pa.y(), pb.y(), pc.y()});
    const int u0 = std::max(0, static_cast<int>(std::ceil(min_x)));
    const int u1 = std::min(options.width - 1, static_cast<int>(std::floor(max_x)));
    const int v0 = std::max(0, static_cast<int>(std::ceil(min_y)));
    const int v1 = std::min(options.height - 1, static_cast<int>(std::floor(max_y)));
    if (u0 > u1 || v0 > v1) continue;
    const Scalar inv_area = Scalar(1) / area;
    const Scalar iza = Scalar(1) / a.z(), izb = Scalar(1) / b.z(), izc = Scalar(1) / c.z();
    for (int v = v0; v <= v1; ++v) {
      const Scalar y = static_cast<Scalar>(v);
      for (int u = u0; u <= u1; ++u) {
        const Scalar x = static_cast<Scalar>(u);
        // Barycentric weights from edge functions, sign-normalised by the area.
        const Scalar w0 = ((pb.x() - x) * (pc.y() - y) - (pb.y() - y) * (pc.x() - x)) * inv_area;
        const Scalar w1 = ((pc.x() - x) * (pa.y() - y) - (pc.y() - y) * (pa.x() - x)) * inv_area;
        const Scalar w2 = Scalar(1) - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const Scalar z = Scalar(1) / (w0 * iza + w1 * izb + w2 * izc);
        const std::size_t i =
            static_cast<std::size_t>(v) * static_cast<std::size_t>(options.width) + static_cast<std::size_t>(u);
        if (z < zbuffer[i]) {
          zbuffer[i] = z;
          view.depth[i] = static_cast<float>(z);
          view.mask[i] = 255;
          view.face[i] = static_cast<int>(f);
          view.shade[i] = grey;
        }
      }
    }
  }
  return view;
}

/// Renders through a lens model (OpenCvCamera, FisheyeCamera): what that camera's raw,
/// distorted image shows. Each pixel's ray is its undistorted normalised point; the face it
/// hits is read from a pinhole rendering of the same intrinsics on a canvas covering every
/// ray (nearest sample, so silhouettes are placed to half a pinhole pixel), and the depth is
/// that face's plane intersected with the pixel's own ray (exact for the face). Pixels the
/// model cannot undistort, or whose ray leaves a canvas capped at 4x the image in each
/// direction, show background.
template <typename Scalar, template <typename> class CameraT, heatpose::detail::EnableIfDistorted<CameraT<Scalar>> = 0>
Expected<RenderedView> render_mesh(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& vertices,
                                   const Eigen::Matrix<int, 3, Eigen::Dynamic>& faces, const Pose<Scalar>& cam_T_obj,
                                   const CameraT<Scalar>& camera, const RasterOptions<Scalar>& options = {}) {
  if (Status s = camera.validate(); !s) return Error{s.error().code, "render_mesh: " + s.error().message};
  if (options.width <= 0 || options.height <= 0 || options.width > 16384 || options.height > 16384)
    return Error{ErrorCode::InvalidArgument, "render_mesh: image size must be in [1, 16384]"};
  const PinholeCamera<Scalar>& k = camera.pinhole();
  const std::size_t pixels = static_cast<std::size_t>(options.width) * static_cast<std::size_t>(options.height);
  std::vector<Eigen::Matrix<Scalar, 2, 1>> rays(pixels, Eigen::Matrix<Scalar, 2, 1>::Zero());
  std::vector<char> has_ray(pixels, 0);
  double lo_u = 0, hi_u = options.width - 1, lo_v = 0, hi_v = options.height - 1;
  for (int v = 0; v < options.height; ++v)
    for (int u = 0; u < options.width; ++u) {
      const std::size_t i =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(options.width) + static_cast<std::size_t>(u);
      if (!camera.undistort_point(Eigen::Matrix<Scalar, 2, 1>(static_cast<Scalar>(u), static_cast<Scalar>(v)), rays[i]))
        continue;
      has_ray[i] = 1;
      const double iu = static_cast<double>(k.fx * rays[i].x() + k.cx),
                   iv = static_cast<double>(k.fy * rays[i].y() + k.cy);
      lo_u = std::min(lo_u, iu), hi_u = std::max(hi_u, iu), lo_v = std::min(lo_v, iv), hi_v = std::max(hi_v, iv);
    }
  // The pinhole canvas: every ray's ideal px, 2 px margin, at most 4x the image per side.
  const double cap_u = 4.0 * options.width, cap_v = 4.0 * options.height;
  lo_u = std::max(lo_u, -cap_u), hi_u = std::min(hi_u, options.width + cap_u);
  lo_v = std::max(lo_v, -cap_v), hi_v = std::min(hi_v, options.height + cap_v);
  const int off_u = static_cast<int>(std::floor(lo_u)) - 2, off_v = static_cast<int>(std::floor(lo_v)) - 2;
  RasterOptions<Scalar> canvas = options;
  canvas.width = std::min(16384, static_cast<int>(std::ceil(hi_u)) + 3 - off_u);
  canvas.height = std::min(16384, static_cast<int>(std::ceil(hi_v)) + 3 - off_v);
  const PinholeCamera<Scalar> shifted{k.fx, k.fy, k.cx - static_cast<Scalar>(off_u), k.cy - static_cast<Scalar>(off_v)};
  auto base = render_mesh<Scalar>(vertices, faces, cam_T_obj, shifted, canvas);
  if (!base) return base;
  // Each face's plane n . p = offset in the camera frame, once per face.
  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> p_cam = cam_T_obj.apply(vertices);
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> normals(3, faces.cols());
  std::vector<Scalar> offsets(static_cast<std::size_t>(faces.cols()));
  for (Eigen::Index f = 0; f < faces.cols(); ++f) {
    const Eigen::Matrix<Scalar, 3, 1> a = p_cam.col(faces(0, f));
    normals.col(f) = (p_cam.col(faces(1, f)) - a).cross(p_cam.col(faces(2, f)) - a);
    offsets[static_cast<std::size_t>(f)] = normals.col(f).dot(a);
  }
  RenderedView view;
  view.width = options.width;
  view.height = options.height;
  view.depth.assign(pixels, 0.f);
  view.mask.assign(pixels, 0);
  view.face.assign(pixels, -1);
  view.shade.assign(pixels, options.background);
  for (std::size_t i = 0; i < pixels; ++i) {
    if (!has_ray[i]) continue;
    const long cu = std::lround(static_cast<double>(shifted.fx * rays[i].x() + shifted.cx));
    const long cv = std::lround(static_cast<double>(shifted.fy * rays[i].y() + shifted.cy));
    if (cu < 0 || cv < 0 || cu >= base->width || cv >= base->height) continue;
    const std::size_t j =
        static_cast<std::size_t>(cv) * static_cast<std::size_t>(base->width) + static_cast<std::size_t>(cu);
    const int f = base->face[j];
    if (f < 0) continue;
    // The face's plane n . p = offset met by the ray p = z (x, y, 1).
    const Eigen::Matrix<Scalar, 3, 1> n = normals.col(f);
    const Scalar denom = n.x() * rays[i].x() + n.y() * rays[i].y() + n.z();
    Scalar z = static_cast<Scalar>(base->depth[j]);
    if (std::abs(denom) > Scalar(1e-12) * n.norm()) {
      const Scalar exact = offsets[static_cast<std::size_t>(f)] / denom;
      if (std::isfinite(exact) && exact > 0) z = exact;
    }
    view.depth[i] = static_cast<float>(z);
    view.mask[i] = 255;
    view.face[i] = f;
    view.shade[i] = base->shade[j];
  }
  return view;
}

/// Duck-typed overload for any mesh with `vertices` (3xN) and `faces` (3xF int) members,
/// e.g. heatpose::Mesh<Scalar>.
template <typename MeshT, typename Scalar, template <typename> class CameraT>
auto render_mesh(const MeshT& mesh, const Pose<Scalar>& cam_T_obj, const CameraT<Scalar>& camera,
                 const RasterOptions<Scalar>& options = {})
    -> decltype(mesh.vertices, mesh.faces, Expected<RenderedView>(Error{})) {
  return render_mesh<Scalar>(mesh.vertices, mesh.faces, cam_T_obj, camera, options);
}

/// Per point (3xN, object frame): true when it projects inside the image and is not hidden
/// by the rendered surface, i.e. its depth is within `tolerance` (model units) of the z-buffer
/// at the nearest pixel (or in front of it). Self-occluded keypoints come out false.
template <typename Scalar, typename Derived, template <typename> class CameraT>
std::vector<bool> visible_points(const Eigen::MatrixBase<Derived>& points_obj, const Pose<Scalar>& cam_T_obj,
                                 const CameraT<Scalar>& camera, const RenderedView& view, Scalar tolerance) {
  std::vector<bool> visible(static_cast<std::size_t>(points_obj.cols()), false);
  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> p_cam = cam_T_obj.apply(points_obj);
  for (Eigen::Index i = 0; i < points_obj.cols(); ++i) {
    const Eigen::Matrix<Scalar, 3, 1> p = p_cam.col(i);
    if (!(p.z() > 0)) continue;
    const auto uv = camera.project(p);
    const long u = std::lround(uv.x()), v = std::lround(uv.y());
    if (!(u >= 0 && v >= 0 && u < view.width && v < view.height)) continue;
    // A point on the surface may fall on a background pixel at a silhouette: look at the
    // 3x3 neighbourhood and accept if any surface pixel there is not in front of it.
    bool ok = false;
    bool any_surface = false;
    for (long dv = -1; dv <= 1 && !ok; ++dv)
      for (long du = -1; du <= 1 && !ok; ++du) {
        const long uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= view.width || vv >= view.height) continue;
        const float d = view.depth_at(static_cast<int>(uu), static_cast<int>(vv));
        if (d <= 0) continue;
        any_surface = true;
        ok = p.z() <= static_cast<Scalar>(d) + tolerance;
      }
    visible[static_cast<std::size_t>(i)] = ok || !any_surface;
  }
  return visible;
}

}  // namespace synth
}  // namespace heatpose
