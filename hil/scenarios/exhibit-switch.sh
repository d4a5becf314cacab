# exhibit-switch: marq-exhibitd on the emulated board (gpio-sim bank of
# bsp/boards/emulated-qemu.yaml). Staff switches are played through
# sim_gpioN/pull, each switch change as a bounce of several edges; the
# game's commands arrive on the control FIFO; the published state XML
# (--publish) is what a second client of the game state sees.
#  - a bounced switch-on puts exhibit 'enigma' into the game (its hotspot
#    free), a bounced switch-off takes 'morse' out (its hotspot 'closed');
#  - 'mode enigma free' drives exhibit2_mode, read in sim_gpio5/value; the
#    same command for the switched-off 'morse' is refused;
#  - after SIGKILL the unit's ExecStopPost (--safe) runs, and a restart
#    resumes the last known state (enigma still free: the output comes back)
#    from the journal.
# The outputs' safe levels (start, SIGTERM, SIGKILL + --safe) are
# gpio-safe's: here the outputs' pull-down is the safe level, so it could
# not catch them.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marq-exhibitd: bounced switches -> game state, mode command -> output, restart from last state"
timeout=150

# shellcheck source-path=SCRIPTDIR source=../lib/board-io.sh
. "$hil_dir/lib/board-io.sh"

prepare() { exhibit_config "$1" >"$1/exhibitd.yaml"; }

guest() {
    guest_gpio_bank
    guest_exhibit_switches
    cat <<'EOF2'
C=/share/exhibitd.yaml X=/tmp/state.xml
wait_for_text() {  # FILE TEXT present|absent
    i=0
    while [ $i -lt 100 ]; do
        if grep -qsF "$2" "$1"; then [ "$3" = present ] && return 0; else [ "$3" = absent ] && return 0; fi
        sleep 0.1; i=$((i + 1))
    done
    return 1
}
marq-exhibitd --config $C --control /tmp/ctl --publish $X 2>"$HIL_OUT/exhibitd.log" &
d=$!
wait_for_text $X 'Exhibit id="morse"' present; f start $?
cp $X "$HIL_OUT/state-start.xml"

bounce 1 pull-down
wait_for_text $X 'Exhibit id="enigma"' present; f enigma-appears $?
cp $X "$HIL_OUT/state-enigma-on.xml"
bounce 0 pull-up
wait_for_text $X 'Exhibit id="morse"' absent; f morse-disappears $?
cp $X "$HIL_OUT/state-morse-off.xml"

echo "mode enigma free game master" >/tmp/ctl
wait_for_value "$sim/sim_gpio5/value" 1
f enigma-output "$(cat "$sim/sim_gpio5/value")"
echo "mode morse free game master" >/tmp/ctl
sleep 0.5
f morse-output "$(cat "$sim/sim_gpio4/value")"

kill -KILL $d; wait $d; f killed $?
marq-exhibitd --config $C --safe 2>"$HIL_OUT/safe.log"; f safe-exit $?

marq-exhibitd --config $C --control /tmp/ctl --publish $X 2>"$HIL_OUT/exhibitd-restart.log" &
d=$!
wait_for_value "$sim/sim_gpio5/value" 1
f restart-output "$(cat "$sim/sim_gpio5/value")"
kill -TERM $d; wait $d; f term-exit $?
echo 0 >"$g/live"
EOF2
}

check() {
    expect started "marq-exhibitd did not publish the game state (see $out/exhibitd.log)" [ "$(fact start)" = 0 ]
    expect switch-on-appears "a bounced switch-on did not put enigma into the game" \
        [ "$(fact enigma-appears)" = 0 ]
    expect hotspot-free "enigma's hotspot is not free after switch-on" \
        grep -qs '<Hotspot id="enigma" state="free"' "$out/state-enigma-on.xml"
    expect switch-off-disappears "a bounced switch-off did not take morse out of the game" \
        [ "$(fact morse-disappears)" = 0 ]
    expect hotspot-closed "morse's hotspot does not report closed" \
        grep -qs '<Hotspot id="morse" state="closed"' "$out/state-morse-off.xml"
    expect one-change-per-bounce "the log does not show exactly one change per bounced switch" \
        [ "$(grep -c 'exhibit enigma: on by switch exhibit2_switch' "$out/exhibitd.log")|$(grep -c 'exhibit morse: off by switch exhibit1_switch' "$out/exhibitd.log")" = "1|1" ]
    expect change-causes-logged "the log lacks the causes of the changes" \
        grep -qsE 'output exhibit2_mode \(enigma\) -> active: mode free \(command: game master\)' "$out/exhibitd.log"
    expect command-drives-output "sim_gpio5/value was $(fact enigma-output) after 'mode enigma free'" \
        [ "$(fact enigma-output)" = 1 ]
    expect switched-off-refused "a command for the switched-off morse drove its output ($(fact morse-output))" \
        sh -c "[ '$(fact morse-output)' = 0 ] && grep -qs 'morse refused (NoMatch)' '$out/exhibitd.log'"
    expect safe-exit "after SIGKILL (status $(fact killed)) marq-exhibitd --safe exited $(fact safe-exit)" \
        [ "$(fact killed)|$(fact safe-exit)" = "137|0" ]
    expect restart-last-known-state "after the restart exhibit2_mode read $(fact restart-output) (wanted 1: enigma was left in free mode)" \
        [ "$(fact restart-output)" = 1 ]
    expect term-exit "marq-exhibitd exited $(fact term-exit) on SIGTERM" [ "$(fact term-exit)" = 0 ]
    grep -hE 'exhibit (morse|enigma)|output ' "$out/exhibitd.log" "$out/exhibitd-restart.log" 2>/dev/null | sed 's/^/    /' | head -20
}
