%YAML:1.0
---
calibration_time: "Wed 13 Dec 2023 10:21:04 AM CET"
nr_of_frames: 4
image_width: 640
image_height: 480
board_width: 9
board_height: 6
square_size: 25.
fix_aspect_ratio: 1.
# flags:  +fix_aspect_ratio +fix_principal_point +zero_tangent_dist
flags: 14
fisheye_model: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 8.1733532196656301e+02, 0., 3.1950000000000000e+02, 0.,
       8.1733532196656301e+02, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -2.4157431543652541e-01, 1.3485736219082964e-01, 0., 0.,
       -3.0185275339424125e-02 ]
avg_reprojection_error: 2.2636588693338590e-01
per_view_reprojection_errors: !!opencv-matrix
   rows: 4
   cols: 1
   dt: f
   data: [ 2.31824115e-01, 1.98436931e-01, 2.64029145e-01,
       2.07193568e-01 ]
# a set of 6-tuples (rotation vector + translation vector) for each view
extrinsic_parameters: !!opencv-matrix
   rows: 4
   cols: 6
   dt: d
   data: [ -1.2097498617462375e-01, 2.2461286340829961e-01,
       1.5633409151276350e+00, 6.7512343129917525e+01,
       -9.8271932163481836e+01, 4.8633125937617280e+02,
       3.0451212487354212e-01, -1.5218376204195230e-01,
       1.5103512436295461e+00, 8.9120367542318903e+01,
       -6.1739820918254260e+01, 5.2278169384760997e+02,
       -4.2091337108130267e-01, -2.3342960311253452e-01,
       1.5876049922307942e+00, 4.0286112937441395e+01,
       -7.9918825193014769e+01, 4.4013582946271930e+02,
       2.1384452631012366e-02, 5.1922318072441820e-01,
       1.5307769233185060e+00, 1.1267309813286542e+02,
       -8.8462019380726133e+01, 5.0790215462093374e+02 ]
