image_width: 848
image_height: 800
camera_name: fisheye_left
camera_matrix:
  rows: 3
  cols: 3
  data: [285.718281828459, 0, 424.14213562373101, 0, 285.91415926535899, 400.27182818284592, 0, 0, 1]
distortion_model: equidistant
distortion_coefficients:
  rows: 1
  cols: 4
  data: [-0.012345678901234501, 0.054321098765432098, -0.045678901234567797, 0.0087654321098765003]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [285.718281828459, 0, 424.14213562373101, 0, 0, 285.91415926535899, 400.27182818284592, 0, 0, 0, 1, 0]