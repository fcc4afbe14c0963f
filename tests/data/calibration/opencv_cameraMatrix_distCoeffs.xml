<?xml version="1.0"?>
<opencv_storage>
<cameraMatrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    6.1234567890123446e+02 0. 3.1975319753197527e+02 0.
    6.1198765432109872e+02 2.4113579135791349e+02 0. 0. 1.</data></cameraMatrix>
<distCoeffs type_id="opencv-matrix">
  <rows>5</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    -2.8712345678901230e-01 9.1234567890123394e-02
    1.2345678901233999e-03 -9.8765432109870007e-04
    -1.2345678901234501e-02</data></distCoeffs>
</opencv_storage>
