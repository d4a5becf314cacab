# marqd-unplug: the camera goes away for 30 s under marqd running as its
# systemd unit on the full board (WatchdogSec=10s), and comes back. A drop-in
# in /run points the unit at vivid's capture node (as marqd-camera does),
# with the shared state's telemetry on over loopback; `marq telemetry watch`
# on the board reads its heartbeats the whole time. The guest unbinds the
# vivid platform device (as camera-unplug does), waits 30 s, binds it again
# and restarts the player. marqd must not be killed: the same MainPID with
# NRestarts=0 afterwards, because its reconnect attempts (back-off up to 5 s)
# feed the watchdog while no frame comes; its heartbeats go on at the loop's
# 100 ms timer and say "camera lost"; and it tracks again when the camera is
# back.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="vivid unplugged for 30 s under the marqd unit: not killed (watchdog fed by reconnect attempts), telemetry says camera lost, tracking resumes"
board=full
timeout=900
width=640 height=480 frames=30

prepare() {
    share_camera_clip "$1" "$width" "$height" "$frames"
    # The full board's disk has the firmware, not the probes.
    cp "$("$hil_dir/board/build-probes")/vloop" "$1/vloop"
}

guest() {
    guest_vivid_nodes
    cat <<'EOF'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
prop() { systemctl show -p "$1" --value marqd.service; }
for _ in $(seq 90); do
    [ "$(prop ActiveState)" = active ] && break
    sleep 1
done
f nodes-before "$cap" "$out"
/share/vloop --play "$cap" "$out" /share/clip.yuyv 900 >"$HIL_OUT/play1.txt" 2>&1 &
player=$!
sleep 2

# The unit on vivid, with telemetry over loopback (no server needed).
etc=$(dirname "$(systemctl cat marqd.service | sed -n 's/^ExecStart=.*--config \([^ ]*\).*/\1/p' | tail -n1)")
exe=$(systemctl cat marqd.service | sed -n 's/^ExecStart=\([^ ]*marqd\) .*/\1/p' | tail -n1)
marq=$(dirname "$exe")/marq
cp /share/clip.calib.yaml "$etc/clip.calib.yaml"
cat >"$etc/marqd-vivid.yaml" <<CONF
source:
  type: v4l2
  device: $cap
  width: 640
  height: 480
  formats: [yuyv]
  buffers: 4
camera:
  calibration: $etc/clip.calib.yaml
tracker:
  marker_size: 0.08
compositor:
  backend: software
  enabled: true
detections: /var/lib/marq/detections.jsonl
log_level: info
state:
  enabled: true
  device: board1
  telemetry: true
dds:
  domain: 7
  peers: [127.0.0.1]
  interfaces: [lo]
CONF
cat >"$etc/telemetry.yaml" <<CONF
dds:
  domain: 7
  peers: [127.0.0.1]
  interfaces: [lo]
CONF
mkdir -p /run/systemd/system/marqd.service.d
printf '[Service]\nExecStart=\nExecStart=%s --config %s\n' "$exe" "$etc/marqd-vivid.yaml" \
    >/run/systemd/system/marqd.service.d/vivid.conf
systemctl daemon-reload
systemctl restart marqd.service
for _ in $(seq 90); do
    [ "$(prop ActiveState)/$(prop SubState)" = active/running ] && break
    sleep 1
done
f active "$(prop ActiveState)/$(prop SubState)"
pid=$(prop MainPID)
f first-pid "$pid"
restarts=$(prop NRestarts)
f restarts-before "$restarts"
"$marq" telemetry watch --config "$etc/telemetry.yaml" --device board1 \
    >"$HIL_OUT/telemetry.txt" 2>"$HIL_OUT/telemetry.err" &
watcher=$!
partial=/var/lib/marq/detections.jsonl.partial
lines() { wc -l <"$partial" 2>/dev/null || echo 0; }
sleep 5
f frames-before "$(lines)"

# Unplug: the player stops, the device goes away for 30 s.
kill $player; wait $player 2>/dev/null
pdev=$(basename "$(readlink -f "/sys/class/video4linux/${cap#/dev/}/device")")
f platform-device "$pdev"
echo "$pdev" >/sys/bus/platform/drivers/vivid/unbind; f unbind $?
t0=$(cut -d' ' -f1 /proc/uptime)
f unplugged-at "$t0"
sleep 15
f status-during "$(prop StatusText)"
f during "$(prop ActiveState)/$(prop SubState) pid=$(prop MainPID) restarts=$(prop NRestarts)"
sleep 15
[ -e "$cap" ] && f node-gone no || f node-gone yes
# The player sets vivid's input and timings up before marqd may open the
# node again (vivid refuses both while the capture streams): until then the
# rebound capture node is root's alone, as a camera is whose udev rule has
# not run yet.
mkdir -p /run/udev/rules.d
echo 'SUBSYSTEM=="video4linux", ATTR{name}=="vivid-000-vid-cap", GROUP="root", MODE="0600"' \
    >/run/udev/rules.d/99-hil-hold.rules
udevadm control --reload
echo "$pdev" >/sys/bus/platform/drivers/vivid/bind; f bind $?
f replugged-at "$(cut -d' ' -f1 /proc/uptime)"
udevadm settle --timeout=10
nodes
f nodes-after "$cap" "$out"
/share/vloop --play "$cap" "$out" /share/clip.yuyv 600 >"$HIL_OUT/play2.txt" 2>&1 &
player=$!
for _ in $(seq 50); do
    grep -q 'vloop: playing' "$HIL_OUT/play2.txt" 2>/dev/null && break
    sleep 0.1
done
rm /run/udev/rules.d/99-hil-hold.rules
udevadm control --reload
chgrp video "$cap"
chmod 0660 "$cap"
for _ in $(seq 120); do
    journalctl -b -u marqd.service --no-pager _PID="$pid" | grep -q "streaming again" && break
    sleep 0.5
done
base=$(lines)
f frames-at-reconnect "$base"
for _ in $(seq 120); do
    [ "$(lines)" -ge $((base + 20)) ] && break
    sleep 0.5
done
f frames-after "$(lines)"
tail -n 20 "$partial" >"$HIL_OUT/after-reconnect.jsonl" 2>/dev/null
sleep 2
f after "$(prop ActiveState)/$(prop SubState) pid=$(prop MainPID) restarts=$(prop NRestarts)"
kill $watcher; wait $watcher 2>/dev/null
systemctl stop marqd.service
f stop "$(prop ActiveState) result=$(prop Result) status=$(prop ExecMainStatus)"
kill $player 2>/dev/null; wait $player 2>/dev/null
journalctl -b -u marqd.service --no-pager -o short-monotonic >"$HIL_OUT/marqd-journal.txt" 2>&1
EOF
}

check() {
    local first
    first=$(fact first-pid)
    expect ready "marqd on vivid is '$(fact active)', not active/running" \
        [ "$(fact active)" = active/running ]
    expect unbind "unbinding vivid failed" [ "$(fact unbind)" = 0 ]
    expect node-gone "the capture node stayed after the unbind" [ "$(fact node-gone)" = yes ]
    expect rebind "binding vivid again failed" [ "$(fact bind)" = 0 ]
    expect device-lost "marqd did not report the lost device" \
        grep -q "device lost" "$out/marqd-journal.txt"
    expect not-killed-during "15 s into the outage: $(fact during) (first pid $first)" \
        [ "$(fact during)" = "active/running pid=$first restarts=$(fact restarts-before)" ]
    expect not-killed "after the outage: $(fact after) (first pid $first)" \
        [ "$(fact after)" = "active/running pid=$first restarts=$(fact restarts-before)" ]
    expect no-watchdog-timeout "systemd logged a watchdog timeout" \
        bash -c "! grep -q 'Watchdog timeout' '$out/marqd-journal.txt'"
    expect status-text "the unit's status during the outage: '$(fact status-during)'" \
        grep -q "^status-during camera lost" "$out/facts.txt"
    expect display-lost "marqd did not say it shows camera lost" \
        grep -q "camera lost; showing it" "$out/marqd-journal.txt"
    expect reconnected "marqd did not stream again" grep -q "streaming again" "$out/marqd-journal.txt"
    expect telemetry-lost "no heartbeat said 'camera lost'" \
        grep -q "status=camera lost" "$out/telemetry.txt"
    # Telemetry the whole time: no gap between heartbeats (the sender's
    # clock) longer than 1 s from the first to the last one; the loop's
    # 100 ms timer sends about 10 a second while the camera is away.
    local lost_beats gap
    lost_beats=$(grep -c "status=camera lost" "$out/telemetry.txt" 2>/dev/null || echo 0)
    gap=$(awk '{ sub("time=", "", $3); if (last != "" && $3 - last > max) max = $3 - last; last = $3 }
               END { printf "%.3f", max + 0 }' "$out/telemetry.txt" 2>/dev/null)
    expect telemetry-continues "the longest gap between heartbeats was ${gap} s ($lost_beats 'camera lost' ones)" \
        awk -v g="$gap" -v n="$lost_beats" 'BEGIN { exit !(g > 0 && g <= 1.0 && n >= 20) }'
    expect telemetry-back "no heartbeat after the camera came back" \
        bash -c "tail -n 5 '$out/telemetry.txt' | grep -qv 'status=camera lost'"
    expect tracking-resumes "frames at the reconnect $(fact frames-at-reconnect), at the end $(fact frames-after)" \
        [ "$(fact frames-after)" -ge $(($(fact frames-at-reconnect) + 20)) ]
    expect markers-after "no markers in the frames after the reconnect" \
        grep -q '"id"' "$out/after-reconnect.jsonl"
    expect clean-stop "stop: $(fact stop)" [ "$(fact stop)" = "inactive result=success status=0" ]
    echo "    $(grep -m1 'streaming again' "$out/marqd-journal.txt" 2>/dev/null)"
    echo "    $(wc -l <"$out/telemetry.txt" 2>/dev/null) heartbeats, $lost_beats 'camera lost', longest gap ${gap} s; unplugged at $(fact unplugged-at) s, replugged at $(fact replugged-at) s"
}
