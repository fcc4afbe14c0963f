%YAML:1.0
---
calibration_time: "Thu 01 Feb 2024 10:00:00 UTC"
nr_of_frames: 25
image_width: 848
image_height: 800
board_width: 9
board_height: 6
square_size: 2.5000000000000001e-02
# flags: +fix_k4 +fix_k5
flags: 6144
fisheye_model: 1
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 2.8571828182845900e+02, 0., 4.2414213562373101e+02, 0.,
       2.8591415926535899e+02, 4.0027182818284592e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 4
   cols: 1
   dt: d
   data: [ -1.2345678901234501e-02, 5.4321098765432098e-02,
       -4.5678901234567797e-02, 8.7654321098765003e-03 ]
avg_reprojection_error: 2.3456789012340001e-01
per_view_reprojection_errors: !!opencv-matrix
   rows: 3
   cols: 1
   dt: f
   data: [ 2.09999993e-01, 2.50000000e-01, 1.89999998e-01 ]
