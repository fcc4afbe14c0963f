<?xml version="1.0"?>
<opencv_storage>
<calibration_time>"Thu 01 Feb 2024 10:00:00 UTC"</calibration_time>
<nr_of_frames>25</nr_of_frames>
<image_width>640</image_width>
<image_height>480</image_height>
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
    6.1234567890123446e+02 0. 3.1975319753197527e+02 0.
    6.1198765432109872e+02 2.4113579135791349e+02 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>5</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    -2.8712345678901230e-01 9.1234567890123394e-02
    1.2345678901233999e-03 -9.8765432109870007e-04
    -1.2345678901234501e-02</data></distortion_coefficients>
<avg_reprojection_error>2.3456789012340001e-01</avg_reprojection_error>
<per_view_reprojection_errors type_id="opencv-matrix">
  <rows>3</rows>
  <cols>1</cols>
  <dt>f</dt>
  <data>
    2.09999993e-01 2.50000000e-01 1.89999998e-01</data></per_view_reprojection_errors>
</opencv_storage>
