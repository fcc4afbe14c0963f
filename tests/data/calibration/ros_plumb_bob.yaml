image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [612.34567890123446, 0, 319.75319753197527, 0, 611.98765432109872, 241.13579135791349, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.2871234567890123, 0.091234567890123394, 0.0012345678901233999, -0.00098765432109870007, -0.012345678901234501]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [598.12345678899999, 0, 318.98765432099998, 0, 0, 600.24681357899999, 240.13579135699999, 0, 0, 0, 1, 0]