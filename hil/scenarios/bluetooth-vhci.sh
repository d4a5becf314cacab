# bluetooth-vhci: a Bluetooth controller on the full board. BlueZ's btvirt
# (bluez-test-tools) emulates a controller behind /dev/vhci (hci_vhci);
# bluetoothd, started by systemd through udev when hci0 appears, must list it,
# power it on and scan. This is the controller the Bluetooth relay gateway of
# devices without WiFi talks to.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="btvirt controller on /dev/vhci: bluetoothd lists it, powers it on and scans"
board=full
timeout=400

prepare() { :; }

guest() {
    cat <<'EOF'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
f vhci "$(ls -l /dev/vhci 2>&1)"
# Start the emulator once the boot has settled. Its first start after boot
# still loses a race under TCG on a busy host (every run here: "hci0: Opcode
# 0x0c03 failed: -110", HCI Reset unanswered): hci_vhci makes a default
# controller 1 s after /dev/vhci is opened unless a vendor packet came first,
# and nobody answers that one. A controller whose set-up failed is never
# announced to bluetoothd, so the emulator is restarted (at most 3 tries);
# the second start, with btvirt in the page cache, has always worked.
# (Settled: no start-up job left but this scenario's own unit.)
for _ in $(seq 60); do
    [ -z "$(systemctl list-jobs --no-legend 2>/dev/null | grep -v hil-scenario)" ] && break
    sleep 1
done
tries=0
while [ $tries -lt 3 ]; do
    tries=$((tries + 1))
    btvirt -l1 >>"$HIL_OUT/btvirt.log" 2>&1 &
    bt=$!
    for _ in $(seq 30); do
        [ -e /sys/class/bluetooth/hci0 ] && break
        sleep 1
    done
    [ -n "$(ls /sys/class/bluetooth 2>/dev/null)" ] && f hci0 "$(ls /sys/class/bluetooth | tr '\n' ' ')"
    for _ in $(seq 30); do
        [ "$(systemctl show -p ActiveState --value bluetooth.service)" = active ] && break
        sleep 1
    done
    # bluetoothd registers the controller a moment after its set-up.
    for _ in $(seq 15); do
        bluetoothctl list >"$HIL_OUT/list.txt" 2>&1
        grep -q '^Controller ' "$HIL_OUT/list.txt" && break
        sleep 1
    done
    grep -q '^Controller ' "$HIL_OUT/list.txt" && break
    kill $bt; wait $bt
    sleep 1
done
f tries $tries
f bluetoothd "$(systemctl show -p ActiveState --value bluetooth.service)"
f controller "$(grep -m1 '^Controller ' "$HIL_OUT/list.txt")"
bluetoothctl power on >"$HIL_OUT/power.txt" 2>&1
f power "$(grep -m1 -o 'Changing power on succeeded' "$HIL_OUT/power.txt")"
bluetoothctl show >"$HIL_OUT/show.txt" 2>&1
f powered "$(grep -m1 'Powered:' "$HIL_OUT/show.txt" | tr -d '\t')"
timeout 8 bluetoothctl --timeout 5 scan on >"$HIL_OUT/scan.txt" 2>&1
f scan "$(grep -m1 -o 'Discovery started' "$HIL_OUT/scan.txt")"
EOF
}

check() {
    expect hci0 "no hci0 after btvirt: $(fact hci0) ($(head -c 200 "$out/btvirt.log" 2>/dev/null))" \
        [ -n "$(fact hci0)" ]
    expect bluetoothd "bluetooth.service is '$(fact bluetoothd)'" [ "$(fact bluetoothd)" = active ]
    expect controller "bluetoothctl list: $(head -c 200 "$out/list.txt" 2>/dev/null)" \
        [ -n "$(fact controller)" ]
    expect power-on "bluetoothctl power on: $(head -c 200 "$out/power.txt" 2>/dev/null)" \
        [ -n "$(fact power)" ]
    expect powered "bluetoothctl show: $(fact powered)" [ "$(fact powered)" = "Powered: yes" ]
    expect scan "bluetoothctl scan on: $(head -c 200 "$out/scan.txt" 2>/dev/null)" [ -n "$(fact scan)" ]
    echo "    $(fact controller) (emulator started $(fact tries) time(s))"
}
