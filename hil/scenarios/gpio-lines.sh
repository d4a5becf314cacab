# gpio-lines: `marq gpio` on the emulated board's GPIO (bsp/boards/emulated-qemu.yaml)
# against gpio-sim. The guest makes the bank the board file names (label
# marq-exhibits, 8 lines) and plays the switches through sim_gpioN/pull:
#  - a bounce of several edges closing exhibit1_switch, a glitch, a bounce
#    opening it: `marq gpio watch` must print exactly two changes (1, then 0);
#  - `marq gpio get` reads both switches (active-low) as the pulls say;
#  - `marq gpio set --hold` drives exhibit1_mode, read back in sim_gpio4/value
#    (pulled down, so only the drive reads 1), and exits 0 on SIGTERM.
# The safe states (start, SIGTERM, SIGKILL + ExecStopPost) are gpio-safe's:
# here the outputs' pull-down is the safe level, so it could not catch them.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marq gpio on gpio-sim: debounced watch of a bounce, get, set read back through sim_gpioN/value"
timeout=150

# shellcheck source-path=SCRIPTDIR source=../lib/board-io.sh
. "$hil_dir/lib/board-io.sh"

prepare() { cp "$top/bsp/boards/emulated-qemu.yaml" "$1/board.yaml"; }

guest() {
    guest_gpio_bank
    cat <<'EOF2'
B=/share/board.yaml
# Switches open (pull-up: high, active-low: 0); the output's released level low.
echo pull-up >"$sim/sim_gpio0/pull"; echo pull-up >"$sim/sim_gpio1/pull"
echo pull-down >"$sim/sim_gpio4/pull"
marq gpio list --board $B >"$HIL_OUT/list.txt" 2>&1
marq gpio list >"$HIL_OUT/chips.txt" 2>&1

# Debounce: 7 edges closing, a 2-edge glitch, 5 edges opening.
marq gpio watch --board $B exhibit1_switch >"$HIL_OUT/watch.txt" 2>"$HIL_OUT/watch.err" &
w=$!
wait_for_line "$HIL_OUT/watch.txt" watching
t0=$(cut -d' ' -f1 /proc/uptime)
# 3 ms apart (21 ms in all, inside the 50 ms debounce): written faster, on a
# quiet host, gpio-sim's interrupt simulator merges the edges into one.
for p in pull-down pull-up pull-down pull-up pull-down pull-up pull-down; do
    echo $p >"$sim/sim_gpio0/pull"
    usleep 3000
done
t1=$(cut -d' ' -f1 /proc/uptime)
f bounce-close-s "$t0" "$t1"
sleep 0.5
echo pull-up >"$sim/sim_gpio0/pull"; echo pull-down >"$sim/sim_gpio0/pull"
sleep 0.5
for p in pull-up pull-down pull-up pull-down pull-up; do
    echo $p >"$sim/sim_gpio0/pull"
    usleep 3000
done
sleep 0.5
kill -TERM $w; wait $w; f watch-exit $?

echo pull-down >"$sim/sim_gpio1/pull"
f get "$(marq gpio get --board $B exhibit1_switch exhibit2_switch 2>&1 | tr '\n' ' ')"

# set --hold, read back, SIGTERM.
f mode-before "$(cat "$sim/sim_gpio4/value")"
marq gpio set --board $B --hold exhibit1_mode=1 >"$HIL_OUT/set.txt" 2>&1 &
s=$!
wait_for_value "$sim/sim_gpio4/value" 1
f mode-held "$(cat "$sim/sim_gpio4/value")"
marq gpio list --board $B >"$HIL_OUT/list-held.txt" 2>&1
kill -TERM $s; wait $s; f set-exit $?
echo 0 >"$g/live"
EOF2
}

check() {
    expect bank "the board's gpio-sim bank did not come up (see $out/guest.log)" \
        grep -qs '^marq-exhibits' "$out/facts.txt"
    expect board-lines "marq gpio list --board did not resolve the lines to the bank" \
        grep -qsE 'exhibit1_mode +output safe=inactive /dev/gpiochip[0-9]+:4' "$out/list.txt"
    local changes
    changes=$(awk '$1 == "change" { printf "%s %s;", $2, $3 }' "$out/watch.txt" 2>/dev/null || true)
    expect debounce-one-change-per-bounce \
        "watch printed '$changes' for a 7-edge bounce, a glitch and a 5-edge bounce; wanted 'exhibit1_switch 1;exhibit1_switch 0;'" \
        [ "$changes" = "exhibit1_switch 1;exhibit1_switch 0;" ]
    local first
    first=$(awk '$1 == "change" { print; exit }' "$out/watch.txt" 2>/dev/null || true)
    expect bounce-edges-seen "the first change saw no bounce edges: '$first'" \
        grep -qsE '^change exhibit1_switch 1 edges=([2-9]|[1-9][0-9])' "$out/watch.txt"
    [ -n "$first" ] && printf '    %s (bounce written in %s s of guest uptime)\n' "$first" "$(fact bounce-close-s)"
    expect watch-exit "watch did not exit 0 on SIGTERM ($(fact watch-exit))" [ "$(fact watch-exit)" = 0 ]
    expect get "get read '$(fact get)', wanted 'exhibit1_switch 0 exhibit2_switch 1 '" \
        [ "$(fact get)" = "exhibit1_switch 0 exhibit2_switch 1 " ]
    expect set-drives-output "sim_gpio4/value was $(fact mode-before) before and $(fact mode-held) while set held it" \
        [ "$(fact mode-before) $(fact mode-held)" = "0 1" ]
    expect held-by-marq "while held, list did not show the consumer" \
        grep -qsE "exhibit1_mode .*\[used by 'marq-gpio'\]" "$out/list-held.txt"
    expect set-exit-on-sigterm "marq gpio set --hold exited $(fact set-exit) on SIGTERM" \
        [ "$(fact set-exit)" = 0 ]
}
