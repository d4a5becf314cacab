# marqd-unit: marqd as its real systemd unit on the full board (Debian 12
# arm64 root disk with systemd and udev, hil/board/make-image). The unit
# comes from the marq package, installed with apt and enabled by its
# postinst, and starts at boot on the board's demo configuration
# (hil/board/full/marqd-demo.yaml through a drop-in: the demo video,
# pre-rendered, looping; the shipped /etc/marq/marqd.yaml wants a camera
# that streams a picture).
# The guest checks: the start reached READY (active/running) as the unit's
# own user, the watchdog is armed and fed (still running after longer than
# WatchdogSec), the journal has marqd's lines with their levels, a stalled
# process (SIGSTOP) is killed by the watchdog and restarted, so is a running
# process whose frame loop hangs (debug.stall_after_frames), and a stop is
# clean (Result=success).
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marqd as its systemd unit on the full board: READY, watchdog fed, stall and hung loop -> watchdog restart, clean stop"
board=full
timeout=900

prepare() { :; }

guest() {
    cat <<'EOF'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
prop() { systemctl show -p "$1" --value marqd.service; }
for _ in $(seq 90); do
    [ "$(prop ActiveState)" = active ] && break
    sleep 1
done
f active "$(prop ActiveState)/$(prop SubState)"
pid=$(prop MainPID)
f user "$(ps -o user= -p "$pid" | tr -d ' ')"
f watchdog-usec "$(prop WatchdogUSec)"
f type "$(prop Type)"
# Longer than WatchdogSec=10s: only a fed watchdog keeps it running.
sleep 14
f after-14s "$(prop ActiveState)/$(prop SubState) pid=$(prop MainPID) restarts=$(prop NRestarts)"
f first-pid "$pid"

# A stalled main loop: the process stops, its watchdog pings stop, systemd
# must kill it (SIGABRT) and start it again (Restart=on-failure).
kill -STOP "$pid"
for _ in $(seq 60); do
    [ "$(prop NRestarts)" -ge 1 ] && [ "$(prop ActiveState)" = active ] && break
    sleep 1
done
f after-stall "$(prop ActiveState)/$(prop SubState) pid=$(prop MainPID) restarts=$(prop NRestarts)"

# A hung pipeline inside a running process (debug.stall_after_frames): the
# process keeps running, only its frame loop stops, and with it the pings.
# The watchdog must be tied to the loop's progress, not to the process.
conf=$(systemctl cat marqd.service | sed -n 's/^ExecStart=.*--config \([^ ]*\).*/\1/p' | tail -n1)
exe=$(systemctl cat marqd.service | sed -n 's/^ExecStart=\([^ ]*marqd\) .*/\1/p' | tail -n1)
stall_conf=$(dirname "$conf")/marqd-stall.yaml
f shipped "exe=$exe config=$conf"
{ cat "$conf"; printf 'debug:\n  stall_after_frames: 60\n'; } >"$stall_conf"
mkdir -p /run/systemd/system/marqd.service.d
printf '[Service]\nExecStart=\nExecStart=%s --config %s\n' "$exe" "$stall_conf" \
    >/run/systemd/system/marqd.service.d/stall.conf
systemctl daemon-reload
before=$(prop NRestarts)
systemctl restart marqd.service
hung_pid=$(prop MainPID)
for _ in $(seq 90); do
    [ "$(prop NRestarts)" -gt "$before" ] && break
    sleep 1
done
f hook-stall "restarts-before=$before restarts-after=$(prop NRestarts) hung-pid=$hung_pid"
f hook-logged "$(journalctl -b -u marqd.service --no-pager _PID="$hung_pid" | grep -c 'stalling after 60 frames')"
rm /run/systemd/system/marqd.service.d/stall.conf
systemctl daemon-reload
# The stop below is checked for a clean exit: let the restarted process reach
# READY (its signal handlers are in place by then), not stop it mid-start.
for _ in $(seq 60); do
    [ "$(prop ActiveState)/$(prop SubState)" = active/running ] && break
    sleep 1
done

systemctl stop marqd.service
f stop "$(prop ActiveState) result=$(prop Result) status=$(prop ExecMainStatus)"
journalctl -b -u marqd.service --no-pager -o short-monotonic >"$HIL_OUT/marqd-journal.txt" 2>&1
journalctl -b -u marqd.service --no-pager -o json >"$HIL_OUT/marqd-journal.json" 2>&1
systemd-analyze security --no-pager marqd.service >"$HIL_OUT/security.txt" 2>&1
EOF
}

check() {
    expect ready "marqd.service is '$(fact active)' after boot, not active/running" \
        [ "$(fact active)" = active/running ]
    expect user "marqd runs as '$(fact user)', not marq" [ "$(fact user)" = marq ]
    expect notify "unit type '$(fact type)', watchdog '$(fact watchdog-usec)'" \
        [ "$(fact type) $(fact watchdog-usec)" = "notify 10s" ]
    local first
    first=$(fact first-pid)
    expect watchdog-fed "after 14 s: $(fact after-14s) (first pid $first)" \
        [ "$(fact after-14s)" = "active/running pid=$first restarts=0" ]
    expect watchdog-restart "after the stall: $(fact after-stall)" \
        grep -q "^after-stall active/running pid=[0-9]* restarts=1$" "$out/facts.txt"
    expect watchdog-logged "systemd did not log a watchdog timeout for marqd" \
        grep -q "Watchdog timeout" "$out/marqd-journal.txt"
    expect hook-stall-restart "a loop hung by debug.stall_after_frames: $(fact hook-stall)" \
        awk '$1 == "hook-stall" { split($2, a, "="); split($3, b, "="); exit !(b[2] > a[2]) }' \
        "$out/facts.txt"
    expect hook-stall-logged "the hung marqd logged 'stalling after 60 frames' $(fact hook-logged) times" \
        [ "$(fact hook-logged)" = 1 ]
    expect hook-watchdog-logged "fewer than two watchdog timeouts in the journal" \
        [ "$(grep -c 'Watchdog timeout' "$out/marqd-journal.txt")" -ge 2 ]
    expect journal-levels "no marqd notice-level (PRIORITY 5) lines in the journal" \
        grep -q '"PRIORITY":"5"' "$out/marqd-journal.json"
    expect clean-stop "stop: $(fact stop)" [ "$(fact stop)" = "inactive result=success status=0" ]
    echo "    $(grep -m1 'Watchdog timeout' "$out/marqd-journal.txt" 2>/dev/null)"
    echo "    $(grep -m1 'Overall exposure' "$out/security.txt" 2>/dev/null)"
    echo "    boot: $(head -n1 "$out/boot-time.txt" 2>/dev/null)"
}
