# marqd on a device: the first camera that can stream, the marq tracker,
# the KMS display. docs/config.md lists every key; `marqd --check FILE`
# validates a change without touching the camera or the display. This file
# is a conffile: upgrades keep your changes. The demo (no camera needed) is
# /usr/share/marq/demo.yaml.
source:
  # libcamera's first camera (builds with libcamera), else the first V4L2
  # capture node offering one of `formats`; `marq cameras` lists them. To
  # pin one: type: v4l2 with device: /dev/videoN, or type: libcamera with
  # camera_id.
  type: auto
  width: 640
  height: 480
# Marker poses and the 3D scene need the camera's intrinsics and the
# markers' size (without them the markers are outlined only):
# camera:
#   calibration: /etc/marq/camera.calib.yaml   # OpenCV or ROS camera_info YAML
tracker:
  backend: marq
  families: [tag36h11]
  # marker_size: 0.08                   # edge of the black square, metres
compositor:
  backend: kms                          # the first connected display
  enabled: true
log_level: notice
# The shared game state (docs/marqd.md "Shared state"): off, so a device
# needs no server. To join a venue's marq-stated:
# state:
#   enabled: true
#   device: kiosk1                      # its name on the server and in telemetry
#   group: hall                         # interest group (DDS partition)
#   offline_directory: /var/lib/marq/device   # journal of requests made offline
# dds:                                  # as in marq-stated.yaml
#   domain: 0
#   peers: [10.0.0.1]
#   security:
#     identity_ca: /etc/marq/security/identity_ca.pem
#     certificate: /etc/marq/security/kiosk1.pem
#     private_key: /etc/marq/security/kiosk1.key
#     permissions_ca: /etc/marq/security/permissions_ca.pem
#     governance: /etc/marq/security/governance.p7s
#     permissions: /etc/marq/security/kiosk1.permissions.p7s
