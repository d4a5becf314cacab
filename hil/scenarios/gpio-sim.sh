# gpio-sim: GPIO stimulus and observation through the simulator.
# The guest configures a gpio-sim bank with named lines via configfs, drives
# an input through sim_gpioN/pull and reads it back through the character
# device, and drives an output through the character device while reading
# sim_gpioN/value (hil/probes/gpioprobe, GPIO v1 ioctls).
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="gpio-sim bank via configfs: named lines, pull -> chardev input, chardev output -> value"
timeout=120

prepare() { :; }

guest() {
    cat <<'EOF'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
g=/sys/kernel/config/gpio-sim/hil
b=$g/gpio-bank0
mkdir "$g" "$b" || exit 1
echo 8 >"$b/num_lines"
echo hil-bank >"$b/label"
for spec in 0:button 1:door 4:led 5:relay; do
    mkdir "$b/line${spec%%:*}" && echo "${spec#*:}" >"$b/line${spec%%:*}/name"
done
echo 1 >"$g/live" || exit 1
chip=$(cat "$b/chip_name")
sim=/sys/devices/platform/$(cat "$g/dev_name")/$chip
f chip "$chip"
gpioprobe info "/dev/$chip" >"$HIL_OUT/info.txt"

# Input: the harness sets the pull, the board reads the line.
in=$(gpioprobe find "/dev/$chip" button)
f input-offset "$in"
for pull in pull-up pull-down pull-up; do
    echo "$pull" >"$sim/sim_gpio$in/pull"
    f input "$pull" "$(gpioprobe get "/dev/$chip" "$in")"
done

# Output: the board drives the line, the harness reads its value.
led=$(gpioprobe find "/dev/$chip" led)
f output-offset "$led"
for v in 1 0 1; do
    f output "$v" "$(gpioprobe set "/dev/$chip" "$led" "$v" cat "$sim/sim_gpio$led/value")"
done
gpioprobe set "/dev/$chip" "$led" 1 gpioprobe info "/dev/$chip" >"$HIL_OUT/info-held.txt"
f released "$(cat "$sim/sim_gpio$led/value")"
echo 0 >"$g/live"
EOF
}

check() {
    local chip
    chip=$(fact chip)
    expect chip "no live gpio-sim chip (see $out/guest.log)" \
        grep -qsx "chip $chip hil-bank 8" "$out/info.txt"
    local names
    names=$(awk '$1 == "line" { printf "%s:%s ", $2, $3 }' "$out/info.txt" 2>/dev/null || true)
    expect line-names "line names are '$names'" \
        [ "$names" = "0:button 1:door 2:- 3:- 4:led 5:relay 6:- 7:- " ]
    local inputs
    inputs=$(facts input | tr '\n' ' ')
    expect input-pull "pull -> chardev reads were '$inputs', wanted 1, 0, 1" \
        [ "$inputs" = "pull-up 1 pull-down 0 pull-up 1 " ]
    local outputs
    outputs=$(facts output | tr '\n' ' ')
    expect output-value "chardev output -> sim value was '$outputs', wanted 1, 0, 1" \
        [ "$outputs" = "1 1 0 0 1 1 " ]
    expect output-direction "while driven, line $(fact output-offset) was not reported as output" \
        grep -qsx "line $(fact output-offset) led output" "$out/info-held.txt"
}
