# camera-unplug: the camera disappears under marqd and comes back.
# marqd streams vivid (as in marqd-camera); the guest then unbinds the vivid
# platform device from its driver (what an unplug or a driver reset looks
# like to user space: the node goes away, ioctls fail with ENODEV), waits,
# binds it again and restarts the player. marqd must notice, retry with
# back-off, stream again from the re-appeared node and carry on to the end
# of its run in the same process (stopped by SIGTERM once 30 frames came
# through after the reconnect), with detections that still match the clip.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="vivid unbound and rebound under marqd: it reconnects and keeps tracking in the same process"
timeout=300
width=640 height=480 frames=30

prepare() { share_camera_clip "$1" "$width" "$height" "$frames"; }

guest() {
    guest_vivid_player 300 nodes-before play1.txt
    guest_marqd_config "$width" "$height" -1
    cat <<'EOF'
marqd --config /tmp/marqd.yaml >"$HIL_OUT/marqd.log" 2>&1 &
daemon=$!
i=0
while [ $i -lt 300 ] && ! grep -q "first frame through the pipeline" "$HIL_OUT/marqd.log"; do
    sleep 0.2; i=$((i + 1))
done
sleep 3
kill $player; wait $player 2>/dev/null
# The platform device behind the capture node (vivid.0; a second instance,
# vivid.1, serves the multi-planar scenario).
pdev=$(basename "$(readlink -f "/sys/class/video4linux/${cap#/dev/}/device")")
f platform-device "$pdev"
echo "$pdev" >/sys/bus/platform/drivers/vivid/unbind; f unbind $?
sleep 2
[ -e "$cap" ] && f node-gone no || f node-gone yes
# The player sets vivid's input and timings up before marqd may reach the
# node again (vivid refuses both with EBUSY while the capture streams, and
# marqd would track vivid's default webcam input). Under a loaded host
# marqd's retry won that race. This board has no udevd to hold the node, so
# marqd is paused across the bind and the player's set-up: it has already
# seen the device lost and retried against the missing node.
i=0
while [ $i -lt 100 ] && ! grep -q "device lost" "$HIL_OUT/marqd.log"; do
    sleep 0.1; i=$((i + 1))
done
kill -STOP $daemon
echo "$pdev" >/sys/bus/platform/drivers/vivid/bind; f bind $?
sleep 0.5
nodes
f nodes-after "$cap" "$out"
vloop --play "$cap" "$out" /share/clip.yuyv 300 >"$HIL_OUT/play2.txt" 2>&1 &
player=$!
i=0
while [ $i -lt 50 ] && ! grep -q "vloop: playing" "$HIL_OUT/play2.txt"; do
    sleep 0.1; i=$((i + 1))
done
kill -CONT $daemon
# Run on until 30 frames have come through after the reconnect (the
# detections file is written under .partial until marqd stops).
lines() { wc -l <"$HIL_OUT/detections.jsonl.partial" 2>/dev/null || echo 0; }
i=0
while [ $i -lt 600 ] && ! grep -q "streaming again" "$HIL_OUT/marqd.log"; do
    sleep 0.2; i=$((i + 1))
done
base=$(lines)
f frames-before-reconnect "$base"
i=0
while [ $i -lt 600 ] && [ "$(lines)" -lt $((base + 30)) ]; do
    sleep 0.2; i=$((i + 1))
done
kill -TERM $daemon
wait $daemon
f marqd-status $?
kill $player 2>/dev/null
wait $player 2>/dev/null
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
    # The frames after the reconnect must track the clip again: the last 20,
    # so that the frame-recall bar (95 %) is the bar and not "every frame"
    # (with 15, one frame in which nothing was found failed it: a cold CI
    # run on a loaded host on 2026-12-25, 14 of 15).
    local after=$out/after-reconnect.jsonl
    tail -n 20 "$out/detections.jsonl" >"$after"
    judge_detections after-reconnect- "$out/../clip.json" "$after" 20
}
