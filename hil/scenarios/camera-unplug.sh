# camera-unplug: the camera disappears under marqd and comes back.
# marqd streams vivid (as in marqd-camera); the guest then unbinds the vivid
# platform device from its driver (what an unplug or a driver reset looks
# like to user space: the node goes away, ioctls fail with ENODEV), waits,
# binds it again and restarts the player. marqd must notice, retry with
# back-off, stream again from the re-appeared node and carry on to the end
# of its run in the same process, with detections that still match the clip.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="vivid unbound and rebound under marqd: it reconnects and keeps tracking in the same process"
timeout=300
width=640 height=480 frames=30 capture_frames=60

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
nodes() {
    cap='' out=''
    for d in /sys/class/video4linux/video*; do
        case \$(cat "\$d/name" 2>/dev/null) in
            vivid-*-vid-cap) cap=/dev/\${d##*/} ;;
            vivid-*-vid-out) out=/dev/\${d##*/} ;;
        esac
    done
}
nodes
f nodes-before "\$cap" "\$out"
vloop --play "\$cap" "\$out" /share/clip.yuyv 300 >"\$HIL_OUT/play1.txt" 2>&1 &
player=\$!
sleep 2
cat >/tmp/marqd.yaml <<CONF
source:
  type: v4l2
  device: \$cap
  width: $width
  height: $height
  formats: [yuyv]
  buffers: 4
camera:
  calibration: /share/clip.calib.yaml
tracker:
  marker_size: 0.08
compositor:
  enabled: false
detections: /share/out/detections.jsonl
max_frames: $capture_frames
log_level: info
CONF
marqd --config /tmp/marqd.yaml >"\$HIL_OUT/marqd.log" 2>&1 &
daemon=\$!
i=0
while [ \$i -lt 300 ] && ! grep -q "first frame through the pipeline" "\$HIL_OUT/marqd.log"; do
    sleep 0.2; i=\$((i + 1))
done
sleep 3
kill \$player; wait \$player 2>/dev/null
pdev=''
for e in /sys/bus/platform/drivers/vivid/*; do
    [ -L "\$e" ] && [ -e "\$e/driver" ] && pdev=\${e##*/}
done
f platform-device "\$pdev"
echo "\$pdev" >/sys/bus/platform/drivers/vivid/unbind; f unbind \$?
sleep 2
[ -e "\$cap" ] && f node-gone no || f node-gone yes
echo "\$pdev" >/sys/bus/platform/drivers/vivid/bind; f bind \$?
sleep 0.5
nodes
f nodes-after "\$cap" "\$out"
vloop --play "\$cap" "\$out" /share/clip.yuyv 300 >"\$HIL_OUT/play2.txt" 2>&1 &
player=\$!
wait \$daemon
f marqd-status \$?
kill \$player 2>/dev/null
wait \$player 2>/dev/null
EOF
}

check() {
    expect unbind "unbinding vivid failed" [ "$(fact unbind)" = 0 ]
    expect node-gone "the capture node stayed after the unbind" [ "$(fact node-gone)" = yes ]
    expect rebind "binding vivid again failed" [ "$(fact bind)" = 0 ]
    expect same-node "the capture node came back as '$(fact nodes-after)', was '$(fact nodes-before)'" \
        [ "$(fact nodes-after | cut -d' ' -f1)" = "$(fact nodes-before | cut -d' ' -f1)" ]
    expect device-lost "marqd did not report the lost device" grep -q "device lost" "$out/marqd.log"
    expect reconnected "marqd did not stream again" grep -q "streaming again" "$out/marqd.log"
    if [ "$(fact marqd-status)" = 0 ]; then
        pass marqd-exit
    else
        fail marqd-exit "marqd exited with '$(fact marqd-status)': $(tail -n 3 "$out/marqd.log" 2>/dev/null | tr '\n' ' ')"
    fi
    [ -f "$out/detections.jsonl" ] || { fail detections "no detections file"; return 0; }
    # The frames after the reconnect must track the clip again.
    local after=$out/after-reconnect.jsonl
    tail -n 15 "$out/detections.jsonl" >"$after"
    local verdict rest name reason
    while read -r verdict rest; do
        case $verdict in
            PASS) pass "after-reconnect-$rest" ;;
            FAIL) name=${rest%%:*} reason=${rest#*: }; fail "after-reconnect-$name" "$reason" ;;
            info) echo "    $rest" ;;
        esac
    done < <(python3 "$hil_dir/tools/check_detections.py" "$out/../clip.json" "$after" 15)
}
