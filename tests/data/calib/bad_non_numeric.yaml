%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 8.1733532196656301e+02, 0., 3.1950000000000000e+02, 0.,
       8.17e+02x, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -2.4157431543652541e-01, 1.3485736219082964e-01, 0., 0.,
       -3.0185275339424125e-02 ]
