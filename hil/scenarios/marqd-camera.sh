# marqd-camera: the device daemon tracks markers from the virtual camera.
# The host turns a `marq synth` clip into stamped YUYV frames; in the guest
# `vloop --play` loops them through vivid (output -> Loop Video -> capture)
# while marqd captures vivid's capture node with its V4L2 source (mmap
# streaming, dma-buf export) and writes its detections; the host matches
# every detection against the clip's ground truth.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marqd on the vivid camera (V4L2 mmap + dma-buf): detections match the clip's ground truth"
timeout=240
width=640 height=480 frames=30 capture_frames=40

prepare() {
    local clip
    clip=$(test_clip "$width" "$height" "$frames")
    python3 "$hil_dir/tools/y4m2yuyv.py" "$clip" "$1/clip.yuyv"
    share_file "${clip%.y4m}.calib.yaml" "$1/clip.calib.yaml"
    share_file "${clip%.y4m}.json" "$1/clip.json"
}

guest() {
    cat <<EOF
f() { echo "\$*" >>"\$HIL_OUT/facts.txt"; }
cap='' out=''
for d in /sys/class/video4linux/video*; do
    case \$(cat "\$d/name") in
        vivid-*-vid-cap) cap=/dev/\${d##*/} ;;
        vivid-*-vid-out) out=/dev/\${d##*/} ;;
    esac
done
f nodes "\$cap" "\$out"
vloop --play "\$cap" "\$out" /share/clip.yuyv 150 >"\$HIL_OUT/play.txt" 2>&1 &
player=\$!
sleep 2
cat >/tmp/marqd.yaml <<CONF
source:
  type: v4l2
  device: \$cap
  width: $width
  height: $height
  formats: [yuyv]   # what vloop plays: Loop Video needs equal formats
  buffers: 4
  dmabuf: true
camera:
  calibration: /share/clip.calib.yaml
tracker:
  marker_size: 0.08
compositor:
  enabled: false
detections: /share/out/detections.jsonl
stats: /share/out/stats.json
max_frames: $capture_frames
log_level: info
CONF
marqd --config /tmp/marqd.yaml >"\$HIL_OUT/marqd.log" 2>&1
f marqd-status \$?
kill \$player 2>/dev/null
wait \$player 2>/dev/null
EOF
}

check() {
    if [ "$(fact marqd-status)" = 0 ]; then
        pass marqd-exit
    else
        fail marqd-exit "marqd exited with '$(fact marqd-status)': $(tail -n 3 "$out/marqd.log" 2>/dev/null | tr '\n' ' ')"
    fi
    expect v4l2-yuyv "marqd did not stream yuyv from vivid: $(grep -m1 v4l2 "$out/marqd.log" 2>/dev/null)" \
        grep -q "v4l2:/dev/video.*640x480 yuyv" "$out/marqd.log"
    expect ready "marqd never reported its first frame" grep -q "first frame through the pipeline" "$out/marqd.log"
    [ -f "$out/detections.jsonl" ] || { fail detections "no detections file"; return 0; }
    local verdict rest name reason
    while read -r verdict rest; do
        case $verdict in
            PASS) pass "$rest" ;;
            FAIL) name=${rest%%:*} reason=${rest#*: }; fail "$name" "$reason" ;;
            info) echo "    $rest" ;;
        esac
    done < <(python3 "$hil_dir/tools/check_detections.py" "$out/../clip.json" "$out/detections.jsonl" "$capture_frames")
}
