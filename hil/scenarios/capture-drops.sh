# capture-drops: a consumer slower than the camera. marqd sleeps after each
# frame (debug.frame_delay_ms) while vivid's second instance (webcam input,
# its test pattern) captures on; frames are lost. Every delivered frame
# carries the driver's sequence number (detections' capture_sequence): the
# drops marqd counts (stats capture.dropped) must be exactly its gaps, the
# journal must say so, and marqd must wait, not spin (its utime + stime from
# /proc/PID/stat over the run).
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="a marqd that sleeps per frame: drops counted = gaps in vivid's sequence numbers, CPU low"
timeout=240
capture_frames=25 delay_ms=300 max_cpu=0.5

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
  width: 320
  height: 240
  formats: [nv12, yuv420, yuyv]
  buffers: 4
  dmabuf: true
compositor:
  enabled: false
detections: /share/out/detections.jsonl
stats: /share/out/stats.json
max_frames: $capture_frames
log_level: info
debug:
  frame_delay_ms: $delay_ms
CONF
read -r up0 _ </proc/uptime
marqd --config /tmp/marqd.yaml >"\$HIL_OUT/marqd.log" 2>&1 &
pid=\$!
# The last sample before it exits (a zombie's stat still has its times).
while [ -r /proc/\$pid/stat ]; do
    cat /proc/\$pid/stat >/tmp/marqd.stat 2>/dev/null
    read -r up1 _ </proc/uptime
    [ "\$(cut -d' ' -f3 /tmp/marqd.stat)" = Z ] && break
    sleep 0.2
done
wait \$pid
f marqd-status \$?
f cpu-ticks \$(awk '{ print \$14 + \$15 }' /tmp/marqd.stat)
f wall-s \$(awk -v a="\$up0" -v b="\$up1" 'BEGIN { print b - a }')
EOF
}

check() {
    expect node "no vivid-001-vid-cap node (the webcam instance)" [ -n "$(fact node)" ]
    if [ "$(fact marqd-status)" = 0 ]; then
        pass marqd-exit
    else
        fail marqd-exit "marqd exited with '$(fact marqd-status)': $(tail -n 3 "$out/marqd.log" 2>/dev/null | tr '\n' ' ')"
    fi
    echo "    $(grep -m1 'v4l2:' "$out/marqd.log" 2>/dev/null)"
    expect journal "marqd logged no drop line" grep -q "frame(s) dropped in the last" "$out/marqd.log"
    echo "    $(grep -m1 'frame(s) dropped' "$out/marqd.log" 2>/dev/null)"
    [ -f "$out/detections.jsonl" ] && [ -f "$out/stats.json" ] ||
        { fail drops "no detections or stats file"; return 0; }
    local verdict rest name reason
    while read -r verdict rest; do
        case $verdict in
            PASS) pass "$rest" ;;
            FAIL) name=${rest%%:*} reason=${rest#*: }; fail "$name" "$reason" ;;
            info) echo "    $rest" ;;
        esac
    done < <(python3 "$hil_dir/tools/check_drops.py" "$out/detections.jsonl" "$out/stats.json" \
        "$(fact cpu-ticks)" "$(fact wall-s)" "$max_cpu")
}
