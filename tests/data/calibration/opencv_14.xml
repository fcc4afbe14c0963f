<?xml version="1.0"?>
<opencv_storage>
<calibration_time>"Thu 01 Feb 2024 10:00:00 UTC"</calibration_time>
<nr_of_frames>25</nr_of_frames>
<image_width>1280</image_width>
<image_height>720</image_height>
<board_width>9</board_width>
<board_height>6</board_height>
<square_size>2.5000000000000001e-02</square_size>
<!-- flags: +fix_k4 +fix_k5 -->
<flags>6144</flags>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    9.0512345678901227e+02 0. 6.5555555555555554e+02 0.
    9.0498765432109872e+02 3.6544444444444440e+02 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>14</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    -1.0123456789012340e-01 2.1234567890123401e-02
    3.1234567890120002e-04 2.9876543210980003e-04
    -1.1234567890123000e-03 1.0123456789012299e-02
    -2.1234567890123001e-03 3.2345678901230001e-04
    1.1111111111110000e-04 -2.2222222222200001e-05
    3.3333333333300002e-05 -4.4444444444400001e-05
    1.2345678901233999e-03 -2.3456789012345001e-03</data></distortion_coefficients>
<avg_reprojection_error>2.3456789012340001e-01</avg_reprojection_error>
<per_view_reprojection_errors type_id="opencv-matrix">
  <rows>3</rows>
  <cols>1</cols>
  <dt>f</dt>
  <data>
    2.09999993e-01 2.50000000e-01 1.89999998e-01</data></per_view_reprojection_errors>
</opencv_storage>
