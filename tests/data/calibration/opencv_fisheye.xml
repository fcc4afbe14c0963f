<?xml version="1.0"?>
<opencv_storage>
<calibration_time>"Thu 01 Feb 2024 10:00:00 UTC"</calibration_time>
<nr_of_frames>25</nr_of_frames>
<image_width>848</image_width>
<image_height>800</image_height>
<board_width>9</board_width>
<board_height>6</board_height>
<square_size>2.5000000000000001e-02</square_size>
<!-- flags: +fix_k4 +fix_k5 -->
<flags>6144</flags>
<fisheye_model>1</fisheye_model>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    2.8571828182845900e+02 0. 4.2414213562373101e+02 0.
    2.8591415926535899e+02 4.0027182818284592e+02 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>4</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    -1.2345678901234501e-02 5.4321098765432098e-02
    -4.5678901234567797e-02 8.7654321098765003e-03</data></distortion_coefficients>
<avg_reprojection_error>2.3456789012340001e-01</avg_reprojection_error>
<per_view_reprojection_errors type_id="opencv-matrix">
  <rows>3</rows>
  <cols>1</cols>
  <dt>f</dt>
  <data>
    2.09999993e-01 2.50000000e-01 1.89999998e-01</data></per_view_reprojection_errors>
</opencv_storage>
