# camera-mplane: marqd streams a multi-planar V4L2 capture node.
# vivid's second instance has a multi-planar capture node (webcam input, its
# test pattern); marqd's V4L2 source must take the _MPLANE path (mmap with
# per-plane dma-buf export) and deliver every frame through the pipeline.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marqd on a multi-planar vivid node (V4L2 MPLANE mmap + dma-buf): frames flow"
timeout=180
capture_frames=30

prepare() { :; }

guest() {
    cat <<EOF
f() { echo "\$*" >>"\$HIL_OUT/facts.txt"; }
cap=''
for d in /sys/class/video4linux/video*; do
    [ "\$(cat "\$d/name" 2>/dev/null)" = vivid-001-vid-cap ] && cap=/dev/\${d##*/}
done
f node "\$cap"
cat >/tmp/marqd.yaml <<CONF
source:
  type: v4l2
  device: \$cap
  width: 640
  height: 480
  formats: [nv12, yuv420, yuyv]
  buffers: 4
  dmabuf: true
compositor:
  enabled: false
detections: /share/out/detections.jsonl
stats: /share/out/stats.json
max_frames: $capture_frames
log_level: info
CONF
marqd --config /tmp/marqd.yaml >"\$HIL_OUT/marqd.log" 2>&1
f marqd-status \$?
EOF
}

check() {
    expect node "no vivid-001-vid-cap node (multi-planar instance)" [ -n "$(fact node)" ]
    if [ "$(fact marqd-status)" = 0 ]; then
        pass marqd-exit
    else
        fail marqd-exit "marqd exited with '$(fact marqd-status)': $(tail -n 3 "$out/marqd.log" 2>/dev/null | tr '\n' ' ')"
    fi
    expect multi-planar "marqd did not take the multi-planar path: $(grep -m1 'v4l2:' "$out/marqd.log" 2>/dev/null)" \
        grep -q "multi-planar mmap + dma-buf" "$out/marqd.log"
    local frames
    frames=$(wc -l <"$out/detections.jsonl" 2>/dev/null || echo 0)
    expect frames "marqd delivered $frames frames, expected $capture_frames" [ "$frames" -eq "$capture_frames" ]
    echo "    $(grep -m1 'v4l2:' "$out/marqd.log" 2>/dev/null)"
}
