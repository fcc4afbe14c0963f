// heatpose-bop --make-sample: a small BOP-format dataset written by code (2 objects, an
// asymmetric box with a nose and a cylinder symmetric about z; 40 images of one scene, object 1
// twice in every fourth; depth images when libpng is found; estimates near the 10%-of-diameter
// limit in results.csv). Deterministic: the same files on every run. Part of tools/.
#pragma once

#include <filesystem>

#include "heatpose/core/expected.hpp"
#include "heatpose/io/mesh_types.hpp"

namespace heatpose_tools::bop {

/// The sample's two models, in mm.
heatpose::MeshD box_with_nose();  // asymmetric: a 80x50x30 box with a 20 mm bump on one face
heatpose::MeshD cylinder();       // symmetric about z: radius 30, height 90

/// Writes the sample under `dir` (created if missing): models/ and models_eval/ (PLY and
/// models_info.json), test/000001/ (scene_gt, scene_gt_info, scene_camera, depth/*.png),
/// test_targets_bop19.json and results.csv.
heatpose::Status write_sample(const std::filesystem::path& dir);

}  // namespace heatpose_tools::bop
