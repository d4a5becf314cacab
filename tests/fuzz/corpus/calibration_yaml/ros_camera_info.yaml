image_width: 1280
image_height: 720
camera_name: head_camera
camera_matrix:
  rows: 3
  cols: 3
  data: [909.65498,   0.     , 641.72215,
           0.     , 910.03137, 361.55376,
           0.     ,   0.     ,   1.     ]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.10553, -0.19919, 0.00108, -0.0012, 0.]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1., 0., 0.,
         0., 1., 0.,
         0., 0., 1.]
projection_matrix:
  rows: 3
  cols: 4
  data: [925.28613,   0.     , 640.47081,   0.     ,
           0.     , 927.58936, 360.83725,   0.     ,
           0.     ,   0.     ,   1.     ,   0.     ]
