# The full board's marqd configuration (installed by hil/board/make-image
# with a drop-in that points marqd.service at it): the shipped demo
# (/usr/share/marq/demo.yaml) running until stopped, because the board
# boots with no camera streaming a picture and its unit must stay up for
# the scenarios. The demo video is pre-rendered into /var/cache/marq.
source:
  type: demo
  pacing: realtime
  loop: true
tracker:
  backend: marq
compositor:
  backend: software
  enabled: true
log_level: notice
