# input-keys: synthetic keys and multitouch (protocol B) through uinput reach
# the UI actions of the emulated board's key map (bsp/boards/emulated-qemu.yaml).
# hil/probes/uinputprobe makes "marq-hil-keys" and "marq-hil-touch" (a
# 4096x4096 touch screen mapped onto the board's 1280x800 display) and,
# once `marq input watch` has opened them, plays a fixed sequence of keys,
# taps, a swipe and a two-finger touch.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="uinput keys and MT-B touch -> marq input watch prints the key map's UI actions"
timeout=120

prepare() { cp "$top/bsp/boards/emulated-qemu.yaml" "$1/board.yaml"; }

guest() {
    cat <<'EOF2'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
wait_for_line() {
    i=0
    while ! grep -qs "$2" "$1" && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
}
f uinput "$(ls -l /dev/uinput 2>&1)"
uinputprobe >"$HIL_OUT/probe.txt" 2>&1 &
p=$!
wait_for_line "$HIL_OUT/probe.txt" ready
for d in /sys/class/input/event*; do f device "${d##*/}" "$(cat "$d/device/name")"; done
marq input watch --board /share/board.yaml --count 11 --timeout-ms 20000 \
    >"$HIL_OUT/actions.txt" 2>"$HIL_OUT/actions.err" &
w=$!
wait_for_line "$HIL_OUT/actions.txt" watching
kill -USR1 $p
wait $p; f probe-exit $?
wait $w; f watch-exit $?
EOF2
}

check() {
    expect devices "uinputprobe did not create both devices: $(facts device | tr '\n' ';')" \
        [ "$(facts device | grep -c 'marq-hil-')" = 2 ]
    expect probe "uinputprobe failed (exit $(fact probe-exit)): $(tr '\n' ' ' <"$out/probe.txt" 2>/dev/null)" \
        [ "$(fact probe-exit)" = 0 ]
    expect watching "marq input watch did not open both devices" \
        grep -qsE '^watching .*\(marq-hil-keys\).*\(marq-hil-touch, multitouch\)|^watching .*\(marq-hil-touch, multitouch\).*\(marq-hil-keys\)' \
        "$out/actions.txt"
    local keys touch
    keys=$(awk '$1 == "action" && $3 ~ /^key=/ { printf "%s %s %s;", $2, $3, $4 }' "$out/actions.txt" 2>/dev/null || true)
    touch=$(awk '$1 == "action" && $3 == "touch" { printf "%s %s %s %s;", $2, $4, $5, $6 }' "$out/actions.txt" 2>/dev/null || true)
    # F1 = left soft key, F2 = right soft key (thesis 7.5.2); KEY_A is unmapped.
    expect key-actions "keys gave '$keys'" \
        [ "$keys" = "cancel key=KEY_F1 ;confirm key=KEY_F2 ;down key=KEY_DOWN ;down key=KEY_DOWN repeat;digit7 key=KEY_7 ;" ]
    # Tap in the middle; soft-key bar left (cancel) and right (confirm); the
    # swipe is no tap; two fingers give one tap per slot.
    expect touch-actions "touch gave '$touch'" \
        [ "$touch" = "tap slot=0 x=639 y=399;cancel slot=0 x=62 y=780;confirm slot=0 x=1218 y=780;tap slot=0 x=312 y=195;tap slot=1 x=936 y=195;" ]
    expect watch-exit "marq input watch exited $(fact watch-exit) ($(tr '\n' ' ' <"$out/actions.err" 2>/dev/null))" \
        [ "$(fact watch-exit)" = 0 ]
}
