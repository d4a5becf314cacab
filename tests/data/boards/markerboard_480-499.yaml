# ARToolKitPlus's markerboard_480-499.cfg as a marq YAML board file:
# 4 rows x 5 columns of 40 mm thin-border simple-id markers, 50 mm apart.
# Millimetres, board frame x right, y up, z out of the printed face.
# The corner rows of 480 and 499 spell the corners out (bottom-left,
# bottom-right, top-right, top-left) to exercise that form too.
name: markerboard
family: artk-simple-thin
markers:
  - {id: 480, corners: [[-120, 55, 0], [-80, 55, 0], [-80, 95, 0], [-120, 95, 0]]}
  - {id: 481, size_mm: 40, center: [-50, 75]}
  - {id: 482, size_mm: 40, center: [0, 75]}
  - {id: 483, size_mm: 40, center: [50, 75]}
  - {id: 484, size_mm: 40, center: [100, 75]}
  - {id: 485, size_mm: 40, center: [-100, 25]}
  - {id: 486, size_mm: 40, center: [-50, 25]}
  - {id: 487, size_mm: 40, center: [0, 25]}
  - {id: 488, size_mm: 40, center: [50, 25]}
  - {id: 489, size_mm: 40, center: [100, 25]}
  - {id: 490, size_mm: 40, center: [-100, -25]}
  - {id: 491, size_mm: 40, center: [-50, -25]}
  - {id: 492, size_mm: 40, center: [0, -25]}
  - {id: 493, size_mm: 40, center: [50, -25]}
  - {id: 494, size_mm: 40, center: [100, -25]}
  - {id: 495, size_mm: 40, center: [-100, -75]}
  - {id: 496, size_mm: 40, center: [-50, -75]}
  - {id: 497, size_mm: 40, center: [0, -75]}
  - {id: 498, size_mm: 40, center: [50, -75]}
  - {id: 499, corners: [[80, -95, 0], [120, -95, 0], [120, -55, 0], [80, -55, 0]]}
