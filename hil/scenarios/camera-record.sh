# camera-record: a camera session recorded on the board replays bit-exactly.
# As in marqd-camera, vloop plays the clip round and round into vivid; in
# the guest `marq record` captures 30 frames from vivid's capture node
# (V4L2, YUYV) into a raw recording while tracking each frame as it is
# recorded (--track: the live output); then `marq track --json` on the
# recording must give the same detections, frame by frame, and the
# recording's frames must be in order with their capture timestamps.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marq record from vivid (live tracking) -> raw recording -> marq track: the same detections"
timeout=240
width=640 height=480 frames=30

prepare() { share_camera_clip "$1" "$width" "$height" "$frames"; }

guest() {
    guest_vivid_player 150 nodes play.txt
    cat <<'EOF'
cat >/tmp/camera.yaml <<CONF
source:
  type: v4l2
  device: $cap
  width: 640
  height: 480
  formats: [yuyv]
  buffers: 4
CONF
marq record --config /tmp/camera.yaml --out /tmp/session.raw --frames 30 \
    --track "$HIL_OUT/live.jsonl" >"$HIL_OUT/record.txt" 2>"$HIL_OUT/record.err"
f record $?
kill $player 2>/dev/null
wait $player 2>/dev/null
marq track --json /tmp/session.raw >"$HIL_OUT/replay.jsonl" 2>"$HIL_OUT/replay.err"
f replay $?
cp /tmp/session.raw.idx "$HIL_OUT/session.raw.idx"
EOF
}

check() {
    expect record "marq record failed ($(fact record)): $(tail -n 2 "$out/record.err" 2>/dev/null | tr '\n' ' ')" \
        [ "$(fact record)" = 0 ]
    expect recorded-30 "marq record said: $(cat "$out/record.txt" 2>/dev/null)" \
        grep -q '^recorded 30 frames (640x480 yuyv) from v4l2:' "$out/record.txt"
    expect replay "marq track on the recording failed ($(fact replay))" [ "$(fact replay)" = 0 ]
    local verdict
    verdict=$(python3 - "$out/live.jsonl" "$out/replay.jsonl" "$out/session.raw.idx" <<'PY'
import json, sys
live = [json.loads(l) for l in open(sys.argv[1])]
replay = [json.loads(l) for l in open(sys.argv[2])]
index = [l.split() for l in open(sys.argv[3])][1:]
if len(live) != 30 or len(replay) != 30:
    print(f"FAIL lines live {len(live)} replay {len(replay)}, wanted 30 each"); sys.exit()
same = sum(1 for a, b in zip(live, replay) if a["markers"] == b["markers"])
markers = sum(len(a["markers"]) for a in live)
stamps = [int(t) for _, t in index]
ordered = all(b > a for a, b in zip(stamps, stamps[1:]))
print(f"{'PASS' if same == 30 and markers >= 30 and ordered else 'FAIL'} "
      f"{same} of 30 frames identical, {markers} markers live, timestamps rising: {ordered}")
PY
)
    expect same-detections "${verdict#* }" [ "${verdict%% *}" = PASS ]
    echo "    ${verdict#* }"
}
