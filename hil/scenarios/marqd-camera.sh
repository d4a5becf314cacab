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

prepare() { share_camera_clip "$1" "$width" "$height" "$frames"; }

guest() {
    guest_vivid_player 150 nodes play.txt
    guest_marqd_config "$width" "$height" "$capture_frames"
    cat <<'EOF'
marqd --config /tmp/marqd.yaml >"$HIL_OUT/marqd.log" 2>&1
f marqd-status $?
kill $player 2>/dev/null
wait $player 2>/dev/null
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
    judge_detections "" "$out/../clip.json" "$out/detections.jsonl" "$capture_frames"
    # Latency from the driver handing over a buffer to tracking starting on it.
    local latency
    latency=$(python3 -c 'import json, sys; s = json.load(open(sys.argv[1]))["stages"]["dequeue_to_tracking"]; print(s["p50_ms"], s["p95_ms"])' "$out/stats.json" 2>/dev/null || true)
    if [ -n "$latency" ]; then
        pass capture-latency
        echo "    dequeue to tracking p50/p95 ms: $latency"
    else
        fail capture-latency "stats.json has no dequeue_to_tracking stage"
    fi
}
