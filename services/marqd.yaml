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
