// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file synth.hpp
/// Synthetic data for tests, examples and studies (not part of the umbrella header): the
/// z-buffer rasterizer, synthetic frames, the simulated heatmap network, procedural shapes
/// and random poses.
#pragma once

#include "heatpose/synth/demo_setup.hpp"
#include "heatpose/synth/network_sim.hpp"
#include "heatpose/synth/random.hpp"
#include "heatpose/synth/render.hpp"
#include "heatpose/synth/scene.hpp"
#include "heatpose/synth/shapes.hpp"
#include "heatpose/synth/training.hpp"
#include "heatpose/synth/view_sampling.hpp"
