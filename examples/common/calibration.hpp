// Example-only helper: camera calibration files -> heatpose cameras. Not part of the library
// (the library reads no calibration format and depends on Eigen only): the parsing lives in
// calibration.cpp, built once into the static library heatpose_calibration with Debian's
// yaml-cpp (libyaml-cpp-dev) and tinyxml2 (libtinyxml2-dev); this header includes neither.
//
//   auto calibration = heatpose_examples::read_calibration("camera.yml");
//   if (!calibration) { std::cerr << calibration.error().message << "\n"; return 1; }
//   calibration->visit([&](const auto& camera) { run(camera); });  // Pinhole/OpenCv/FisheyeCameraD
//
// Formats (detected from the content: '<' first is XML, anything else YAML):
//  * OpenCV cv::FileStorage, YAML (`%YAML:1.0`, `!!opencv-matrix`) or XML (`<opencv_storage>`),
//    as OpenCV's calibration samples write them: `camera_matrix` and `distortion_coefficients`
//    (also `cameraMatrix`/`distCoeffs`, `K`/`D`, and the old tutorial's `Camera_Matrix`/
//    `Distortion_Coefficients`), each an opencv-matrix {rows, cols, dt, data} or a plain
//    sequence (a std::vector written by FileStorage); the size from `image_width`/
//    `image_height` when present. `fisheye_model: 1` (the calibration tutorial's key) makes
//    it a cv::fisheye calibration; without it a 4-value D is OpenCV's k1 k2 p1 p2, because
//    nothing else in an OpenCV file says which of the two models it holds.
//  * ROS camera_info YAML (camera_calibration_parsers, camera_calibration): image_width,
//    image_height, camera_name, camera_matrix, distortion_model, distortion_coefficients,
//    rectification_matrix, projection_matrix, each matrix {rows, cols, data}.
//    distortion_model: `plumb_bob` or `rational_polynomial` -> model "opencv" (any of the
//    counts OpenCV takes: 4, 5, 8, 12, 14), `equidistant` (or `fisheye`) -> "fisheye" (exactly
//    4); no distortion_model -> plumb_bob, as ROS assumes.
//
// The model: "pinhole" when the file has no distortion coefficients (none, or ROS's empty
// 1x0 D); "opencv" or "fisheye" otherwise, even when every coefficient is zero (the file's
// model is kept; `distortion_free()` tells). Pixel coordinates: OpenCV and ROS put integer
// pixel coordinates at pixel centres, as heatpose does, so K is used unchanged.
//
// Errors (never an exception): IoError when the file cannot be read; ParseError naming the
// file and the key for anything malformed: no camera matrix, a matrix whose rows x cols is
// not what the key needs (K 3x3, D 1xN or Nx1, R 3x3, P 3x4) or does not match its data, a
// value that is not a finite number, a K with skew or with K(1,0), K(2,0), K(2,1) != 0 or
// K(2,2) != 1 or non-positive focal lengths, a distortion count OpenCV does not know (not
// 4, 5, 8, 12 or 14), an unknown distortion_model, an equidistant model without exactly 4
// values, or coefficients the heatpose camera rejects (its validate()).
#pragma once

#include <string>
#include <vector>

#include "heatpose/core/camera.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/fisheye_camera.hpp"
#include "heatpose/core/opencv_camera.hpp"

namespace heatpose_examples {

struct Calibration {
  int width = 0;                  ///< image width in pixels; 0 when the file does not say
  int height = 0;                 ///< image height in pixels; 0 when the file does not say
  std::string model = "pinhole";  ///< "pinhole", "opencv" or "fisheye"
  std::string format;       ///< "opencv-xml"; "opencv-yaml" (OpenCV's %YAML:1.0 or !!opencv-matrix); else "ros-yaml"
  std::string camera_name;  ///< ROS camera_name; empty when absent
  heatpose::PinholeCameraD pinhole;
  std::vector<double> coefficients;   ///< as in the file (OpenCV's order; k1..k4 for fisheye); empty for pinhole
  std::vector<double> rectification;  ///< ROS rectification_matrix, 9 values row-major; empty when absent
  std::vector<double> projection;     ///< ROS projection_matrix, 12 values row-major; empty when absent

  /// True when the model is pinhole or every coefficient is zero.
  bool distortion_free() const {
    for (double c : coefficients)
      if (c != 0) return false;
    return true;
  }

  /// The camera as OpenCvCameraD: the file's coefficients, or four zeros for a pinhole file.
  /// Fails for a fisheye calibration (another lens model).
  heatpose::Expected<heatpose::OpenCvCameraD> opencv_camera() const {
    if (model == "fisheye")
      return heatpose::Error{heatpose::ErrorCode::InvalidArgument,
                             "Calibration::opencv_camera: the calibration is a fisheye (equidistant) model"};
    if (model == "pinhole") return heatpose::OpenCvCameraD(pinhole, std::vector<double>(4, 0.0));
    return heatpose::OpenCvCameraD(pinhole, coefficients);
  }

  /// The camera as FisheyeCameraD; fails unless the model is fisheye.
  heatpose::Expected<heatpose::FisheyeCameraD> fisheye_camera() const {
    if (model != "fisheye")
      return heatpose::Error{heatpose::ErrorCode::InvalidArgument,
                             "Calibration::fisheye_camera: the calibration is a " + model + " model, not fisheye"};
    return heatpose::FisheyeCameraD(pinhole, coefficients);
  }

  /// Calls f with the camera of the file's model (PinholeCameraD, OpenCvCameraD or
  /// FisheyeCameraD) and returns what it returns (the same type for all three).
  template <typename F>
  decltype(auto) visit(F&& f) const {
    if (model == "fisheye") return f(heatpose::FisheyeCameraD(pinhole, coefficients));
    if (model == "opencv") return f(heatpose::OpenCvCameraD(pinhole, coefficients));
    return f(pinhole);
  }
};

/// Reads an OpenCV FileStorage (YAML or XML) or ROS camera_info (YAML) calibration file.
heatpose::Expected<Calibration> read_calibration(const std::string& path);

/// The same from the file's text; `name` stands for the file in error messages.
heatpose::Expected<Calibration> parse_calibration(const std::string& text, const std::string& name);

}  // namespace heatpose_examples
