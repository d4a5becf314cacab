image_width: 1280
image_height: 720
camera_name: fisheye_camera
camera_matrix:
  rows: 3
  cols: 3
  data: [452.38175,   0.     , 640.28102,
           0.     , 452.61289, 359.86732,
           0.     ,   0.     ,   1.     ]
distortion_model: equidistant
distortion_coefficients:
  rows: 1
  cols: 4
  data: [-0.01365, 0.02157, -0.01879, 0.00428]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1., 0., 0.,
         0., 1., 0.,
         0., 0., 1.]
projection_matrix:
  rows: 3
  cols: 4
  data: [452.38175,   0.     , 640.28102,   0.     ,
           0.     , 452.61289, 359.86732,   0.     ,
           0.     ,   0.     ,   1.     ,   0.     ]
