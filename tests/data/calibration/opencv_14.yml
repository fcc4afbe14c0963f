%YAML:1.0
---
calibration_time: "Thu 01 Feb 2024 10:00:00 UTC"
nr_of_frames: 25
image_width: 1280
image_height: 720
board_width: 9
board_height: 6
square_size: 2.5000000000000001e-02
# flags: +fix_k4 +fix_k5
flags: 6144
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 9.0512345678901227e+02, 0., 6.5555555555555554e+02, 0.,
       9.0498765432109872e+02, 3.6544444444444440e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 14
   cols: 1
   dt: d
   data: [ -1.0123456789012340e-01, 2.1234567890123401e-02,
       3.1234567890120002e-04, 2.9876543210980003e-04,
       -1.1234567890123000e-03, 1.0123456789012299e-02,
       -2.1234567890123001e-03, 3.2345678901230001e-04,
       1.1111111111110000e-04, -2.2222222222200001e-05,
       3.3333333333300002e-05, -4.4444444444400001e-05,
       1.2345678901233999e-03, -2.3456789012345001e-03 ]
avg_reprojection_error: 2.3456789012340001e-01
per_view_reprojection_errors: !!opencv-matrix
   rows: 3
   cols: 1
   dt: f
   data: [ 2.09999993e-01, 2.50000000e-01, 1.89999998e-01 ]
