# The demo: marq's pipeline on the built-in demo video (a synthetic
# recording of four markers, rendered once into the cache: $MARQ_DEMO_DIR,
# else $XDG_CACHE_HOME/marq, else ~/.cache/marq), with its calibration and
# marker size. No camera, no display. docs/config.md lists every key.
#   scripts/demo                                  # marq replay on this file
#   marqd --config /usr/share/marq/demo.yaml      # the daemon on it
# For a demo that runs until stopped, add to source: pacing: realtime and
# loop: true.
source:
  type: demo
tracker:
  backend: marq
compositor:
  backend: software
  enabled: true
log_level: notice
