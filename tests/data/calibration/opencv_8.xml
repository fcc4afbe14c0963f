<?xml version="1.0"?>
<opencv_storage>
<calibration_time>"Thu 01 Feb 2024 10:00:00 UTC"</calibration_time>
<nr_of_frames>25</nr_of_frames>
<image_width>1920</image_width>
<image_height>1080</image_height>
<board_width>9</board_width>
<board_height>6</board_height>
<square_size>2.5000000000000001e-02</square_size>
<!-- flags: +fix_k4 +fix_k5 -->
<flags>6144</flags>
<fisheye_model>0</fisheye_model>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    1.4027182818284591e+03 0. 9.6341421356237311e+02 0.
    1.4013141592653590e+03 5.4173205080756895e+02 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>1</rows>
  <cols>8</cols>
  <dt>d</dt>
  <data>
    4.1234567890123452e-01 -2.3456789012345599e-02
    3.4567890123449998e-04 -4.5678901234560000e-04
    -5.6789012345678002e-03 7.8901234567890122e-01
    6.7890123456789006e-02 -8.9012345678901005e-03</data></distortion_coefficients>
<avg_reprojection_error>2.3456789012340001e-01</avg_reprojection_error>
<per_view_reprojection_errors type_id="opencv-matrix">
  <rows>3</rows>
  <cols>1</cols>
  <dt>f</dt>
  <data>
    2.09999993e-01 2.50000000e-01 1.89999998e-01</data></per_view_reprojection_errors>
</opencv_storage>
