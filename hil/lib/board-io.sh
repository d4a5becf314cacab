# shellcheck shell=bash
# Guest-script snippets for the board I/O scenarios (gpio-*.sh, input-*.sh,
# exhibit-*.sh); sourced by those scenario files, printed from guest().

# guest_gpio_bank: defines f (append a fact), wait_for_line FILE TEXT and
# wait_for_value FILE VALUE (poll up to 10 s), then makes the gpio-sim bank
# of bsp/boards/emulated-qemu.yaml: label marq-exhibits, 8 lines, named as
# the board's lines. Sets $g (configfs dir), $chip (gpiochipN) and $sim
# (the sysfs dir with sim_gpioN/{pull,value}); fact "marq-exhibits CHIP".
guest_gpio_bank() {
    cat <<'SNIP'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
wait_for_line() {
    i=0
    while ! grep -qs "$2" "$1" && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
}
wait_for_value() {
    i=0
    while [ "$(cat "$1" 2>/dev/null)" != "$2" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
}
g=/sys/kernel/config/gpio-sim/marq
b=$g/gpio-bank0
mkdir "$g" "$b" || exit 1
echo 8 >"$b/num_lines"
echo marq-exhibits >"$b/label"
for spec in 0:exhibit1-switch 1:exhibit2-switch 2:exhibit1-mute 3:exhibit2-mute 4:exhibit1-mode \
    5:exhibit2-mode 6:status-lamp; do
    mkdir "$b/line${spec%%:*}" && echo "${spec#*:}" >"$b/line${spec%%:*}/name"
done
echo 1 >"$g/live" || exit 1
chip=$(cat "$b/chip_name")
sim=/sys/devices/platform/$(cat "$g/dev_name")/$chip
f marq-exhibits "$chip"
SNIP
}

# exhibit_config SHARE: the exhibit scenarios' marq-exhibitd configuration
# (morse on exhibit1_switch/_mode, enigma on exhibit2_switch/_mode, the
# emulated board's board file copied beside it) on stdout; a scenario
# appends its own sections.
exhibit_config() {
    cp "$top/bsp/boards/emulated-qemu.yaml" "$1/board.yaml"
    cat <<'CONF'
board: board.yaml
state_directory: /tmp/exhibit-state
exhibits:
  morse:
    name: Morse station
    switch: exhibit1_switch
    mode_output: exhibit1_mode
    active_modes: [free, input]
  enigma:
    name: Enigma
    switch: exhibit2_switch
    mode_output: exhibit2_mode
CONF
}

# guest_exhibit_switches (after guest_gpio_bank): defines bounce LINE FINAL
# (6 edges through sim_gpioLINE/pull ending at FINAL: pull-up = open,
# pull-down = closed) and sets the start: morse's switch closed (on),
# enigma's open (off), both mode outputs pulled low.
guest_exhibit_switches() {
    cat <<'SNIP'
bounce() {
    other=pull-up; [ "$2" = pull-up ] && other=pull-down
    for p in $2 $other $2 $other $2 $other $2; do echo $p >"$sim/sim_gpio$1/pull"; done
}
echo pull-down >"$sim/sim_gpio0/pull"
echo pull-up >"$sim/sim_gpio1/pull"
echo pull-down >"$sim/sim_gpio4/pull"; echo pull-down >"$sim/sim_gpio5/pull"
mkdir -p /tmp/exhibit-state
SNIP
}
