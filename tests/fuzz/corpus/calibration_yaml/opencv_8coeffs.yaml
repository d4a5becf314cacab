%YAML:1.0
---
calibration_time: "Thu 14 Dec 2023 03:02:51 PM CET"
nr_of_frames: 25
image_width: 640
image_height: 480
board_width: 9
board_height: 6
square_size: 2.4000000208616257e-02
# flags:  +rational_model
flags: 16384
fisheye_model: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 6.0581476320381569e+02, 0., 3.2176522407627698e+02, 0.,
       6.0723196316233611e+02, 2.4316311234869173e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 8
   dt: d
   data: [ 1.8391652197093722e+00, 1.5427405731924433e+00,
       -4.6516209318839025e-04, 6.3186108413276635e-04,
       6.7411960946434452e-02, 2.1747298311493282e+00,
       2.3129864710013490e+00, 4.5139617622125427e-01 ]
avg_reprojection_error: 3.1824471360683213e-01
