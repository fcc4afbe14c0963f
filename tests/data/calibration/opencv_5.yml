%YAML:1.0
---
calibration_time: "Thu 01 Feb 2024 10:00:00 UTC"
nr_of_frames: 25
image_width: 640
image_height: 480
board_width: 9
board_height: 6
square_size: 2.5000000000000001e-02
# flags: +fix_k4 +fix_k5
flags: 6144
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 6.1234567890123446e+02, 0., 3.1975319753197527e+02, 0.,
       6.1198765432109872e+02, 2.4113579135791349e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -2.8712345678901230e-01, 9.1234567890123394e-02,
       1.2345678901233999e-03, -9.8765432109870007e-04,
       -1.2345678901234501e-02 ]
avg_reprojection_error: 2.3456789012340001e-01
per_view_reprojection_errors: !!opencv-matrix
   rows: 3
   cols: 1
   dt: f
   data: [ 2.09999993e-01, 2.50000000e-01, 1.89999998e-01 ]
