%YAML:1.0
---
calibration_time: "Thu 01 Feb 2024 10:00:00 UTC"
nr_of_frames: 25
image_width: 1920
image_height: 1080
board_width: 9
board_height: 6
square_size: 2.5000000000000001e-02
# flags: +fix_k4 +fix_k5
flags: 6144
fisheye_model: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.4027182818284591e+03, 0., 9.6341421356237311e+02, 0.,
       1.4013141592653590e+03, 5.4173205080756895e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 8
   dt: d
   data: [ 4.1234567890123452e-01, -2.3456789012345599e-02,
       3.4567890123449998e-04, -4.5678901234560000e-04,
       -5.6789012345678002e-03, 7.8901234567890122e-01,
       6.7890123456789006e-02, -8.9012345678901005e-03 ]
avg_reprojection_error: 2.3456789012340001e-01
per_view_reprojection_errors: !!opencv-matrix
   rows: 3
   cols: 1
   dt: f
   data: [ 2.09999993e-01, 2.50000000e-01, 1.89999998e-01 ]
