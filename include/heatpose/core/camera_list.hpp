// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/camera_list.hpp
/// Compiled mode's camera list: HEATPOSE_FOR_EACH_CAMERA(M, EXTERN, S) expands
/// M(EXTERN, S, CameraT) for the pinhole and the two lens models, the camera types each entry
/// point that takes a camera is compiled for (the HEATPOSE_INSTANTIATE_*_CAMERA macros). In
/// compiled mode this header also brings in the lens models those instantiations name;
/// header-only, it adds only the macro.
#pragma once

#include "heatpose/config.hpp"
#include "heatpose/core/camera.hpp"
#if HEATPOSE_COMPILED_LIBRARY
#include "heatpose/core/fisheye_camera.hpp"
#include "heatpose/core/opencv_camera.hpp"
#endif

#define HEATPOSE_FOR_EACH_CAMERA(M, EXTERN, S) \
  M(EXTERN, S, PinholeCamera)                  \
  M(EXTERN, S, OpenCvCamera)                   \
  M(EXTERN, S, FisheyeCamera)
