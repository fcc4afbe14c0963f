// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file heatpose.hpp
/// Umbrella header: the library, everything public from core to pipeline. The synthetic-data
/// tools (rasterizer, simulated network, procedural shapes) used by the tests, examples and
/// studies are not part of it: include heatpose/synth.hpp for those.
#pragma once

#include "heatpose/config.hpp"
#include "heatpose/version.hpp"

#include "heatpose/core/camera.hpp"
#include "heatpose/core/crop.hpp"
#include "heatpose/core/dlpack.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/fisheye_camera.hpp"
#include "heatpose/core/half.hpp"
#include "heatpose/core/opencv_camera.hpp"
#include "heatpose/core/pose.hpp"
#include "heatpose/core/tensor_view.hpp"

#include "heatpose/io/mesh.hpp"
#include "heatpose/io/mesh_types.hpp"
#include "heatpose/io/obj.hpp"
#include "heatpose/io/ply.hpp"

#include "heatpose/spatial/kdtree.hpp"
#include "heatpose/spatial/uniform_grid.hpp"
#include "heatpose/spatial/points.hpp"

#include "heatpose/sampling/cps.hpp"
#include "heatpose/sampling/curvature.hpp"
#include "heatpose/sampling/fps.hpp"
#include "heatpose/sampling/surface.hpp"

#include "heatpose/heatmap/codec.hpp"
#include "heatpose/heatmap/grid.hpp"
#include "heatpose/heatmap/decode.hpp"
#include "heatpose/heatmap/loss.hpp"
#include "heatpose/heatmap/render.hpp"

#include "heatpose/solvers/epnp.hpp"
#include "heatpose/solvers/p3p.hpp"
#include "heatpose/solvers/rigid.hpp"

#include "heatpose/refine/covariance.hpp"
#include "heatpose/refine/lm.hpp"
#include "heatpose/refine/refine_pose.hpp"
#include "heatpose/refine/robust_loss.hpp"

#include "heatpose/robust/pnp_ransac.hpp"
#include "heatpose/robust/estimators/absolute_pose.hpp"
#include "heatpose/robust/estimators/rigid_transform.hpp"
#include "heatpose/robust/ransac.hpp"
#include "heatpose/robust/rigid_ransac.hpp"

#include "heatpose/metrics/accuracy_table.hpp"
#include "heatpose/metrics/add.hpp"
#include "heatpose/metrics/adds.hpp"
#include "heatpose/metrics/bop.hpp"
#include "heatpose/metrics/bop_evaluation.hpp"
#include "heatpose/metrics/bop_results.hpp"
#include "heatpose/metrics/errors.hpp"
#include "heatpose/metrics/object_model.hpp"
#include "heatpose/metrics/recall.hpp"
#include "heatpose/metrics/vsd.hpp"

#include "heatpose/pipeline/estimate_pose.hpp"
#include "heatpose/pipeline/estimate_pose_rgbd.hpp"
#include "heatpose/pipeline/gate.hpp"
#include "heatpose/pipeline/keypoints.hpp"
#include "heatpose/pipeline/pose_from_keypoints.hpp"
