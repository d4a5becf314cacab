# gpio-safe: the outputs' safe states (docs/hal.md, "Safe outputs") on the
# emulated board's five outputs (bsp/boards/emulated-qemu.yaml), which cover
# safe: active and safe: inactive on active-high and active-low lines.
#
# The harness pulls every output toward its UNSAFE level and then touches no
# line: a line marq does not drive, or has released, reads unsafe, so only
# marq's own code can make a check pass. What the levels are is read two
# ways, neither through marq:
#  - gpio-sim's sim_gpioN/value: what the consumer drives while it holds the
#    line, and the pull once it is released (gpio_sim_free() puts the pull
#    back, so after a process exits sysfs shows the harness's unsafe pull,
#    whatever that process drove last);
#  - gpiolib's gpio_value trace events (tracefs): every level a process set
#    on a line, with its pid, including the last one before it released
#    the line. That is how the safe level driven on the way out (SIGTERM,
#    ExecStopPost) is seen at all on gpio-sim.
# Steps, each output driven to its unsafe level through marq first:
#  1. `marq gpio set --hold`, then SIGTERM;
#  2. again, then SIGKILL, then `marq gpio safe` (an ExecStopPost);
#  3. marq-exhibitd from a fresh state (outputs held at start before anything
#     is commanded), `mode ... free` for both exhibits, SIGTERM;
#  4. marq-exhibitd again (the next start: it resumes free from its
#     journal), SIGKILL, then `marq-exhibitd --safe` (the unit's ExecStopPost).
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="outputs' safe states against pulls toward the unsafe side: start, SIGTERM, SIGKILL + ExecStopPost (marq gpio, marq-exhibitd)"
# Six starts of marq or marq-exhibitd, about 10 s each under TCG; the board
# ran 127 s at load 13, and reached only its second step in 150 s at load 11
# with a 67 s boot.
timeout=400

# shellcheck source-path=SCRIPTDIR source=../lib/board-io.sh
. "$hil_dir/lib/board-io.sh"

# The outputs by offset, with their safe physical level: safe is logical, so
# it is the pin's high level for safe: active on an active-high line and for
# safe: inactive on an active-low one.
safe_outputs="2:1 3:0 4:0 5:0 6:1"       # exhibit1_mute, exhibit2_mute, exhibit1_mode, exhibit2_mode, status_lamp
exhibitd_outputs="4:0 5:0 6:1"           # the lines marq-exhibitd owns
unsafe_levels="0 1 1 1 0 "               # sim_gpio2..6 at their unsafe levels (what the pulls give)

prepare() {
    exhibit_config "$1" >"$1/exhibitd.yaml"
    printf 'status_lamp: status_lamp\n' >>"$1/exhibitd.yaml"
}

guest() {
    guest_gpio_bank
    cat <<'EOF2'
B=/share/board.yaml C=/share/exhibitd.yaml X=/tmp/state.xml
levels() { for o in 2 3 4 5 6; do printf '%s ' "$(cat "$sim/sim_gpio$o/value")"; done; }
# The switches closed (active-low: a low pin is on), so both exhibits are in
# the game. Each output pulled toward its unsafe level: toward high where
# the safe level is low (exhibit2_mute, exhibit1_mode, exhibit2_mode), toward
# low where it is high (exhibit1_mute, status_lamp).
echo pull-down >"$sim/sim_gpio0/pull"; echo pull-down >"$sim/sim_gpio1/pull"
for o in 3 4 5; do echo pull-up >"$sim/sim_gpio$o/pull"; done
for o in 2 6; do echo pull-down >"$sim/sim_gpio$o/pull"; done
f released "$(levels)"

# gpiolib numbers the bank's lines from its base (the sysfs class names the
# chip by it); the trace events carry those numbers.
T=/sys/kernel/tracing
mount -t tracefs tracefs $T
for c in /sys/class/gpio/gpiochip*; do
    [ "$(cat "$c/label" 2>/dev/null)" = marq-exhibits ] && f gpio-base "$(cat "$c/base")"
done
echo 1 >$T/events/gpio/gpio_value/enable && echo 1 >$T/tracing_on && f trace on
mark() { echo "hil: $*" >$T/trace_marker; }
# pid_of FILE CMD...: runs CMD in the foreground with its pid in FILE.
pid_of() { p=$1; shift; sh -c 'echo $$ >"$0"; exec "$@"' "$p" "$@"; }

UNSAFE="exhibit1_mute=0 exhibit2_mute=0 exhibit1_mode=1 exhibit2_mode=1 status_lamp=1"

# 1. set, SIGTERM.
mark set-term
marq gpio set --board $B --hold $UNSAFE >"$HIL_OUT/set-term.txt" 2>&1 &
s=$!; f set-term-pid $s
wait_for_line "$HIL_OUT/set-term.txt" '^status_lamp 1'
f set-term-held "$(levels)"
marq gpio list --board $B >"$HIL_OUT/list-held.txt" 2>&1
kill -TERM $s; wait $s; f set-term-exit $?
f set-term-after "$(levels)"

# 2. set, SIGKILL, marq gpio safe.
mark set-kill
marq gpio set --board $B --hold $UNSAFE >"$HIL_OUT/set-kill.txt" 2>&1 &
s=$!; f set-kill-pid $s
wait_for_line "$HIL_OUT/set-kill.txt" '^status_lamp 1'
f set-kill-held "$(levels)"
kill -KILL $s; wait $s; f set-kill-status $?
f set-kill-after "$(levels)"
mark gpio-safe
pid_of /tmp/safe.pid marq gpio safe --board $B >"$HIL_OUT/gpio-safe.txt" 2>"$HIL_OUT/gpio-safe.err"
f gpio-safe-exit $?
f gpio-safe-pid "$(cat /tmp/safe.pid)"

# 3. marq-exhibitd from a fresh state: held at start, commanded free, SIGTERM.
mkdir -p /tmp/exhibit-state
mark exhibitd-start
marq-exhibitd --config $C --control /tmp/ctl --publish $X 2>"$HIL_OUT/exhibitd.log" &
d=$!; f exhibitd-pid $d
wait_for_line "$HIL_OUT/exhibitd.log" 'running:'
f exhibitd-start-levels "$(levels)"
echo "mode morse free hil" >/tmp/ctl; echo "mode enigma free hil" >/tmp/ctl
wait_for_line "$HIL_OUT/exhibitd.log" 'output exhibit2_mode (enigma) -> active'
f exhibitd-free-levels "$(levels)"
kill -TERM $d; wait $d; f exhibitd-term-exit $?
f exhibitd-term-after "$(levels)"

# 4. The next start (resumes free from the journal), SIGKILL, --safe.
mark exhibitd-restart
marq-exhibitd --config $C --control /tmp/ctl --publish $X 2>"$HIL_OUT/exhibitd-restart.log" &
d=$!; f exhibitd-restart-pid $d
wait_for_line "$HIL_OUT/exhibitd-restart.log" 'running:'
f exhibitd-restart-levels "$(levels)"
kill -KILL $d; wait $d; f exhibitd-kill-status $?
f exhibitd-kill-after "$(levels)"
mark exhibitd-safe
pid_of /tmp/safe.pid marq-exhibitd --config $C --safe 2>"$HIL_OUT/exhibitd-safe.log"
f exhibitd-safe-exit $?
f exhibitd-safe-pid "$(cat /tmp/safe.pid)"

echo 0 >$T/tracing_on
cp $T/trace "$HIL_OUT/gpio-trace.txt"
echo 0 >"$g/live"
EOF2
}

# sets PID OFFSET: the levels PID set on the bank's line OFFSET, in order
# ("0 1 0 0 "), from the gpio_value events ("marq-123 [000] ... gpio_value:
# 506 set 1"; the task name before the pid may itself contain '-').
sets() {
    local gpio=$(($(fact gpio-base) + $2))
    awk -v pid="$1" -v ev=": gpio_value: $gpio set " '
        index($0, ev) { n = split($1, a, "-"); if (a[n] == pid) printf "%s ", $NF }' \
        "$out/gpio-trace.txt" 2>/dev/null || true
}

# The checks on one process's trace, over OUTPUTS ("OFFSET:SAFE ..."):
# starts_safe: its first level on each line is the safe one (requested at it);
# ends_safe: its last level is the safe one (driven there before release);
# only_safe: it set each line, and only ever to the safe level;
# drove_unsafe: it set each line to the unsafe level at some point.
trace_ok() {
    local how=$1 pid=$2 outputs=$3 o offset safe seq first last
    [ -n "$pid" ] || return 1
    for o in $outputs; do
        offset=${o%%:*} safe=${o#*:}
        seq=$(sets "$pid" "$offset")
        first=${seq%% *} last=${seq% } last=${last##* }
        case $how in
            starts_safe) [ "$first" = "$safe" ] || return 1 ;;
            ends_safe) [ -n "$last" ] && [ "$last" = "$safe" ] || return 1 ;;
            only_safe) [ -n "$seq" ] && [ -z "$(tr -d " $safe" <<<"$seq")" ] || return 1 ;;
            drove_unsafe) [ -n "$(tr -d " $safe" <<<"$seq")" ] || return 1 ;;
        esac
    done
}

# "4:0 1 0 0 | 5:..." for the failure messages and the log.
trace_of() {
    local o s=''
    for o in $2; do s="$s${o%%:*}:$(sets "$1" "${o%%:*}")| "; done
    printf '%s' "$s"
}

# exited_and EXIT HOW PID OUTPUTS: the process exited 0 and trace_ok HOW.
exited_and() { [ "$1" = 0 ] && trace_ok "$2" "$3" "$4"; }
# held_unsafe LEVELS LIST: the outputs read unsafe while `marq gpio list`
# showed marq gpio set holding them.
held_unsafe() { [ "$1" = "$unsafe_levels" ] && grep -qsE "status_lamp .*\[used by 'marq-gpio'\]" "$2"; }

check() {
    local p printed
    expect bank "the board's gpio-sim bank did not come up (see $out/guest.log)" \
        grep -qs '^marq-exhibits' "$out/facts.txt"
    expect trace "gpiolib's gpio_value events are missing (trace '$(fact trace)', chip base '$(fact gpio-base)')" \
        grep -qs 'gpio_value: ' "$out/gpio-trace.txt"
    expect pulls-toward-unsafe "released, sim_gpio2..6 read '$(fact released)', wanted the unsafe '$unsafe_levels'" \
        [ "$(fact released)" = "$unsafe_levels" ]

    p=$(fact set-term-pid)
    expect set-starts-safe "marq gpio set's first levels (offset:levels) $(trace_of "$p" "$safe_outputs")" \
        trace_ok starts_safe "$p" "$safe_outputs"
    expect set-drives-unsafe "marq gpio set's levels $(trace_of "$p" "$safe_outputs")" \
        trace_ok drove_unsafe "$p" "$safe_outputs"
    expect set-held-unsafe "held, sim_gpio2..6 read '$(fact set-term-held)' (wanted '$unsafe_levels') or list did not show marq-gpio holding them" \
        held_unsafe "$(fact set-term-held)" "$out/list-held.txt"
    expect safe-after-sigterm "after SIGTERM: exit $(fact set-term-exit), levels $(trace_of "$p" "$safe_outputs")" \
        exited_and "$(fact set-term-exit)" ends_safe "$p" "$safe_outputs"

    p=$(fact set-kill-pid)
    expect set-restart-starts-safe "the next marq gpio set's first levels $(trace_of "$p" "$safe_outputs")" \
        trace_ok starts_safe "$p" "$safe_outputs"
    expect sigkill-releases-unsafe "after SIGKILL (status $(fact set-kill-status)) sim_gpio2..6 read '$(fact set-kill-after)', wanted the pulls' '$unsafe_levels'" \
        [ "$(fact set-kill-status)|$(fact set-kill-after)" = "137|$unsafe_levels" ]
    p=$(fact gpio-safe-pid)
    expect exec-stop-post-drives-safe "marq gpio safe: exit $(fact gpio-safe-exit), levels $(trace_of "$p" "$safe_outputs")" \
        exited_and "$(fact gpio-safe-exit)" only_safe "$p" "$safe_outputs"
    printed=$(grep -E '^[a-z0-9_]+ [01]$' "$out/gpio-safe.txt" 2>/dev/null | sort | tr '\n' ' ')
    expect exec-stop-post-prints-safe "marq gpio safe printed '$printed'" \
        [ "$printed" = "exhibit1_mode 0 exhibit1_mute 1 exhibit2_mode 0 exhibit2_mute 1 status_lamp 0 " ]

    p=$(fact exhibitd-pid)
    expect exhibitd-starts-safe "marq-exhibitd's first levels $(trace_of "$p" "$exhibitd_outputs")" \
        trace_ok starts_safe "$p" "$exhibitd_outputs"
    expect exhibitd-holds-safe-at-start "running, nothing commanded: sim_gpio2..6 read '$(fact exhibitd-start-levels)', wanted '0 1 0 0 0 ' (the modes held safe against their pull-ups, the lamp lit, the mutes not its lines)" \
        [ "$(fact exhibitd-start-levels)" = "0 1 0 0 0 " ]
    expect exhibitd-drives-unsafe "after 'mode ... free' sim_gpio2..6 read '$(fact exhibitd-free-levels)', wanted '0 1 1 1 0 '" \
        [ "$(fact exhibitd-free-levels)" = "0 1 1 1 0 " ]
    expect exhibitd-safe-after-sigterm "after SIGTERM: exit $(fact exhibitd-term-exit), levels $(trace_of "$p" "$exhibitd_outputs")" \
        exited_and "$(fact exhibitd-term-exit)" ends_safe "$p" "$exhibitd_outputs"

    p=$(fact exhibitd-restart-pid)
    expect exhibitd-restart-starts-safe "the next start's first levels $(trace_of "$p" "$exhibitd_outputs")" \
        trace_ok starts_safe "$p" "$exhibitd_outputs"
    expect exhibitd-restart-resumes "after the restart sim_gpio2..6 read '$(fact exhibitd-restart-levels)', wanted '0 1 1 1 0 ' (both exhibits were left free)" \
        [ "$(fact exhibitd-restart-levels)" = "0 1 1 1 0 " ]
    expect exhibitd-sigkill-releases-unsafe "after SIGKILL (status $(fact exhibitd-kill-status)) sim_gpio2..6 read '$(fact exhibitd-kill-after)', wanted the pulls' '$unsafe_levels'" \
        [ "$(fact exhibitd-kill-status)|$(fact exhibitd-kill-after)" = "137|$unsafe_levels" ]
    p=$(fact exhibitd-safe-pid)
    expect exhibitd-exec-stop-post-drives-safe "marq-exhibitd --safe: exit $(fact exhibitd-safe-exit), levels $(trace_of "$p" "$exhibitd_outputs")" \
        exited_and "$(fact exhibitd-safe-exit)" only_safe "$p" "$exhibitd_outputs"

    local step
    printf '    levels set per process, offset:levels (safe: %s)\n' "$safe_outputs"
    for step in set-term set-kill gpio-safe exhibitd exhibitd-restart exhibitd-safe; do
        printf '    %-17s %s\n' "$step" "$(trace_of "$(fact "$step-pid")" "$safe_outputs")"
    done
}
