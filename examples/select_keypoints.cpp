// select_keypoints: picks K 3D keypoints on a CAD model with FPS and with CPS, writes them as
// text and PLY, and draws both sets over the model in three orthographic views (PNG), like
// the FPS-vs-CPS figure of the heatmap paper.
//
//   select_keypoints [MODEL.ply|MODEL.obj] [K] [--out DIR] [--prefix NAME] [--demo]
//
// Without a model (or with --demo) it uses the procedural toy drill (synth/shapes.hpp) and
// also writes it as DIR/demo_object.ply. The model is sampled densely and uniformly by area
// first, as PVNet does, so uneven CAD tessellation does not bias the picks.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "common/args.hpp"
#include "common/draw.hpp"
#include "common/image.hpp"
#include "heatpose/io/mesh.hpp"
#include "heatpose/sampling/cps.hpp"
#include "heatpose/sampling/fps.hpp"
#include "heatpose/sampling/surface.hpp"
#include "heatpose/spatial/points.hpp"
#include "heatpose/synth/shapes.hpp"

namespace {

using heatpose_examples::Canvas;
using heatpose_examples::Rgb;

bool write_text(const std::string& path, const Eigen::Matrix3Xd& points, const std::vector<Eigen::Index>& picks) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  std::fprintf(f, "# x y z (model units), one keypoint per line, in selection order\n");
  for (const Eigen::Index i : picks) std::fprintf(f, "%.6f %.6f %.6f\n", points(0, i), points(1, i), points(2, i));
  return std::fclose(f) == 0;
}

bool write_points_ply(const std::string& path, const Eigen::Matrix3Xd& points, const std::vector<Eigen::Index>& picks,
                      Rgb colour) {
  heatpose::MeshD m;
  m.vertices.resize(3, static_cast<Eigen::Index>(picks.size()));
  m.colors.resize(3, static_cast<Eigen::Index>(picks.size()));
  for (std::size_t j = 0; j < picks.size(); ++j) {
    m.vertices.col(static_cast<Eigen::Index>(j)) = points.col(picks[j]);
    m.colors.col(static_cast<Eigen::Index>(j)) << colour.r / 255.0, colour.g / 255.0, colour.b / 255.0;
  }
  return static_cast<bool>(heatpose::write_ply(path, m, heatpose::PlyFormat::Ascii));
}

// One orthographic view: axes (u, v) of the object frame, depth axis w (nearer = darker),
// with its name and the two axes drawn in the lower-left corner.
Canvas draw_view(const Eigen::Matrix3Xd& surface, const Eigen::Matrix3Xd& points, const std::vector<Eigen::Index>& fps,
                 const std::vector<Eigen::Index>& cps, int u, int v, int w, double half_extent,
                 const std::string& name) {
  const int size = 420;
  Canvas canvas(size, size);
  const double scale = (size / 2 - 20) / half_extent;
  auto px = [&](const Eigen::Vector3d& p) { return size / 2 + scale * p[u]; };
  auto py = [&](const Eigen::Vector3d& p) { return size / 2 - scale * p[v]; };
  for (Eigen::Index i = 0; i < surface.cols(); i += 2) {
    const Eigen::Vector3d p = surface.col(i);
    const double t = 0.5 + 0.5 * p[w] / half_extent;  // front points darker
    const auto g = static_cast<std::uint8_t>(120 + 100 * (1 - t));
    canvas.blend(static_cast<int>(std::lround(px(p))), static_cast<int>(std::lround(py(p))), Rgb{g, g, g}, 0.6);
  }
  for (const Eigen::Index i : fps)
    canvas.circle(px(points.col(i)), py(points.col(i)), 5, heatpose_examples::kRed, true);
  for (const Eigen::Index i : cps) {
    canvas.circle(px(points.col(i)), py(points.col(i)), 6, heatpose_examples::kBlue);
    canvas.circle(px(points.col(i)), py(points.col(i)), 5, heatpose_examples::kBlue);
  }
  const char axis_names[] = {'x', 'y', 'z'};
  canvas.text(8, 8, name, heatpose_examples::kBlack, 2);
  const int ox = 18, oy = size - 18;
  canvas.line(ox, oy, ox + 40, oy, heatpose_examples::kBlack, 2);
  canvas.line(ox, oy, ox, oy - 40, heatpose_examples::kBlack, 2);
  canvas.text(ox + 46, oy - 6, std::string(1, axis_names[u]), heatpose_examples::kBlack, 2);
  canvas.text(ox - 4, oy - 60, std::string(1, axis_names[v]), heatpose_examples::kBlack, 2);
  return canvas;
}

}  // namespace

int main(int argc, char** argv) {
  std::string model, k_text = "50", out = ".", prefix = "keypoints";
  bool demo = false;
  heatpose_examples::Args args(
      "select_keypoints",
      "Picks K 3D keypoints on a CAD model with FPS and with CPS (curvature, WeightedFps) and\n"
      "writes them as text and PLY, with a picture of both sets in three views.\n"
      "  select_keypoints model.ply 32      select_keypoints --demo 32");
  args.positional("MODEL", model, "a .ply or .obj mesh or point cloud (none: the demo drill)")
      .positional("K", k_text, "number of keypoints (default: 50)")
      .option("--out", out, "folder for the outputs (created if missing)", "DIR")
      .option("--prefix", prefix, "file name prefix of the outputs", "NAME")
      .flag("--demo", demo, "use the procedural demo drill and write it as demo_object.ply");
  if (const int exit_code = args.parse(argc, argv); exit_code >= 0) return exit_code;
  if (demo && !model.empty()) {  // `--demo 32`: the one positional is K
    if (k_text != "50") {
      std::fprintf(stderr, "select_keypoints: give a MODEL or --demo, not both\n");
      return 2;
    }
    k_text = model;
    model.clear();
  }
  if (model.empty()) demo = true;
  long long k_value = 0;
  std::string why;
  if (!heatpose_examples::parse_integer(k_text, 1, 100000, k_value, why)) {
    std::fprintf(stderr, "select_keypoints: K: %s (run with --help for the usage)\n", why.c_str());
    return 2;
  }
  const int k = static_cast<int>(k_value);
  if (!heatpose_examples::make_output_dir("select_keypoints", out)) return 1;
  const std::string base = out + "/" + prefix;
  heatpose::MeshD mesh;
  if (demo) {
    mesh = heatpose::synth::demo_object<double>();
    const std::string path = heatpose_examples::shown_path(out + "/demo_object.ply");
    if (heatpose::Status written = heatpose::write_ply(path, mesh); !written) {
      std::fprintf(stderr, "select_keypoints: %s\n", written.error().message.c_str());
      return 1;
    }
    std::printf("demo object: %ld vertices, %ld faces (written to %s)\n", static_cast<long>(mesh.num_vertices()),
                static_cast<long>(mesh.num_faces()), path.c_str());
  } else {
    auto read = heatpose::read_mesh<double>(model);
    if (!read) {
      std::fprintf(stderr, "%s\n", read.error().message.c_str());
      return 1;
    }
    mesh = std::move(*read);
  }
  // Dense even surface points; a point cloud without faces is used as is.
  Eigen::Matrix3Xd points = mesh.vertices;
  if (mesh.num_faces() > 0) {
    auto surface = heatpose::sample_surface(mesh, 20000, {1});
    if (!surface) {
      std::fprintf(stderr, "%s\n", surface.error().message.c_str());
      return 1;
    }
    points = std::move(surface->points);
  }
  const double diameter = heatpose::point_diameter(mesh.vertices);
  auto fps = heatpose::farthest_point_sampling(points, k);
  heatpose::CpsOptions cps_options;  // WeightedFps: what the paper's public code does
  auto cps = heatpose::curvature_point_sampling(points, k, cps_options);
  if (!fps || !cps) {
    std::fprintf(stderr, "%s\n", (!fps ? fps.error() : cps.error()).message.c_str());
    return 1;
  }
  std::printf("model diameter %.2f, %ld surface points, K = %d\n", diameter, static_cast<long>(points.cols()), k);
  bool ok = write_text(base + "_fps.txt", points, *fps) && write_text(base + "_cps.txt", points, *cps) &&
            write_points_ply(base + "_fps.ply", points, *fps, heatpose_examples::kRed) &&
            write_points_ply(base + "_cps.ply", points, *cps, heatpose_examples::kBlue);
  const heatpose::BoundingBox<double> box = heatpose::bounding_box(points);
  const Eigen::Matrix3Xd centred = points.colwise() - box.center();
  const double half = 0.5 * box.size().maxCoeff() * 1.05;
  const int views[3][3] = {{0, 1, 2}, {0, 2, 1}, {1, 2, 0}};  // top (x-y), front (x-z), side (y-z)
  const char* view_names[3] = {"top (x-y)", "front (x-z)", "side (y-z)"};
  Canvas views_row(3 * 420 + 40, 430);
  for (int i = 0; i < 3; ++i) {
    const Canvas view =
        draw_view(centred, centred, *fps, *cps, views[i][0], views[i][1], views[i][2], half, view_names[i]);
    views_row.paste(view, 10 + i * 430, 0);
  }
  const std::string name = demo ? std::string("the demo drill") : std::filesystem::path(model).filename().string();
  const Canvas figure = heatpose_examples::captioned(
      views_row, std::to_string(k) + " keypoints on " + name + ", orthographic views of the centred model",
      {{heatpose_examples::Marker::Disc, heatpose_examples::kRed, "FPS (farthest point sampling)"},
       {heatpose_examples::Marker::Ring, heatpose_examples::kBlue, "CPS (curvature, WeightedFps)"}},
      "grey: surface points, darker = nearer the viewer");
  ok = ok && figure.write_png(base + "_views.png");
  if (!ok) {
    std::fprintf(stderr, "select_keypoints: could not write the output files in %s\n",
                 heatpose_examples::shown_path(out).c_str());
    return 1;
  }
  const std::string shown = heatpose_examples::shown_path(base);
  std::printf("wrote %s_fps.txt, _cps.txt, _fps.ply, _cps.ply and _views.png (red discs: FPS, blue rings: CPS)\n",
              shown.c_str());
  return 0;
}
