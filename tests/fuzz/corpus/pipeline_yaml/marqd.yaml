# marqd configuration (docs/config.md lists every key).
source:
  type: y4m
  path: /var/cache/marq/demo-v1.y4m
  pacing: realtime
  loop: true
camera:
  calibration: /var/cache/marq/demo-v1.calib.yaml
tracker:
  backend: apriltag
  families: [tag36h11]
  marker_size: 0.08
  max_bit_errors: 2
compositor:
  backend: software
  enabled: true
log_level: notice
# The shared game state (docs/marqd.md "Shared state"): off, so the demo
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
