%YAML:1.0
---
calibration_time: "Wed 13 Dec 2023 10:21:04 AM CET"
image_width: 640
image_height: 480
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -2.4157431543652541e-01, 1.3485736219082964e-01, 0., 0.,
       -3.0185275339424125e-02 ]
