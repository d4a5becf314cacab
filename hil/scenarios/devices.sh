# devices: every virtual device of the board appears, and marq runs on it:
# `marq cameras` lists vivid's capture nodes with their formats and sizes.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="vivid, vimc, DRM (virtio-gpu, vkms), gpio-sim, vhci/hci0 appear; marq cameras lists vivid; marq runs and tracks"
timeout=150

prepare() {
    local clip
    clip=$(test_clip 640 480 5)
    share_file "$clip" "$1/clip.y4m"
    share_file "${clip%.y4m}.calib.yaml" "$1/clip.calib.yaml"
}

guest() {
    cat <<'EOF'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
# V4L2: every video node with its driver-given name.
for d in /sys/class/video4linux/video*; do
    n=${d##*/}
    [ -c "/dev/$n" ] && f v4l "$n" "$(tr ' ' _ <"$d/name")"
done
# Media controllers (vimc registers one).
for m in /sys/bus/media/devices/media*; do
    [ -e "$m" ] && f media "${m##*/}" "$(tr ' ' _ <"$m/model")"
done
# DRM: every card with its driver (for virtio-gpu the driver of the virtio
# device under the PCI function; vkms has none) and its device.
for c in /sys/class/drm/card*; do
    n=${c##*/}
    case $n in *-*) continue ;; esac
    drv=$(readlink "$c"/device/virtio*/driver 2>/dev/null || readlink "$c/device/driver" ||
        echo none)
    drv=${drv##*/}
    dev=$(basename "$(readlink -f "$c/device")")
    [ -c "/dev/dri/$n" ] && f drm "$n" "$drv" "$dev"
done
# gpio-sim: one bank of 8 lines, made live through configfs.
g=/sys/kernel/config/gpio-sim/hil
if mkdir "$g" && mkdir "$g/gpio-bank0" && echo 8 >"$g/gpio-bank0/num_lines" &&
    echo 1 >"$g/live"; then
    chip=$(cat "$g/gpio-bank0/chip_name")
    [ -c "/dev/$chip" ] && f gpiosim "$chip" "$(gpioprobe info "/dev/$chip" | head -n1)"
fi
# Bluetooth: opening /dev/vhci makes a controller (after a 1 s grace time).
if [ -c /dev/vhci ]; then
    f vhci present
    exec 3<>/dev/vhci
    i=0
    while [ ! -e /sys/class/bluetooth/hci0 ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
    [ -e /sys/class/bluetooth/hci0 ] && f hci hci0
    exec 3>&-
fi
# The firmware: its version, and the pipeline on a few frames.
f marq-version "$(marq --version 2>&1)"
marq replay /share/clip.y4m --no-compose --max-frames 5 >"$HIL_OUT/replay.txt" 2>"$HIL_OUT/replay.err"
f marq-replay-status $?
marqd --help >/dev/null 2>&1
f marqd-help-status $?
marq cameras >"$HIL_OUT/cameras.txt" 2>"$HIL_OUT/cameras.err"
f marq-cameras-status $?
EOF
}

check() {
    local v drm
    v=$(facts v4l)
    expect vivid-capture "no /dev/video* named vivid-*-vid-cap (found: $(tr '\n' ' ' <<<"$v"))" \
        grep -q ' vivid-[0-9]*-vid-cap$' <<<"$v"
    expect vivid-output "no /dev/video* named vivid-*-vid-out (found: $(tr '\n' ' ' <<<"$v"))" \
        grep -q ' vivid-[0-9]*-vid-out$' <<<"$v"
    expect vimc "no media controller with model VIMC_MDEV (found: $(facts media | tr '\n' ' '))" \
        grep -q ' VIMC_MDEV$' <<<"$(facts media)"
    drm=$(facts drm)
    expect drm-virtio-gpu "no DRM card driven by virtio_gpu (found: $(tr '\n' ' ' <<<"$drm"))" \
        grep -q '^card[0-9]* virtio_gpu ' <<<"$drm"
    expect drm-vkms "no DRM card on the vkms device (found: $(tr '\n' ' ' <<<"$drm"))" \
        grep -q '^card[0-9]* .* vkms$' <<<"$drm"
    expect gpio-sim "no gpio-sim chip from configfs with a /dev/gpiochip node" \
        grep -q '^gpiochip[0-9]* chip gpiochip[0-9]* gpio-sim' <<<"$(fact gpiosim)"
    expect vhci "no /dev/vhci" [ "$(fact vhci)" = present ]
    expect hci0 "no hci0 after opening /dev/vhci" [ -n "$(fact hci)" ]
    expect marq-version "marq --version said '$(fact marq-version)'" \
        grep -q '^marq [0-9]' <<<"$(fact marq-version)"
    expect marqd-runs "marqd --help failed (status $(fact marqd-help-status))" \
        [ "$(fact marqd-help-status)" = 0 ]
    # marq cameras: a vivid capture node (card "vivid", bus platform:vivid-NNN)
    # that can stream, with a format marq reads and a frame size under it.
    expect marq-cameras "marq cameras exited with '$(fact marq-cameras-status)': $(head -c 300 "$out/cameras.err" 2>/dev/null)" \
        [ "$(fact marq-cameras-status)" = 0 ]
    expect cameras-vivid "marq cameras lists no streaming vivid node with a format and a size: $(head -c 400 "$out/cameras.txt" 2>/dev/null | tr '\n' '|')" \
        awk 'function done() { if (drv && streams && sized) ok = 1; vivid = drv = streams = fmt = sized = 0 }
             /^[^ ]/ { done() }
             /^v4l2 \/dev\/video[0-9]+: vivid$/ { vivid = 1; next }
             vivid && /^  driver vivid, bus platform:vivid-[0-9]+$/ { drv = 1 }
             vivid && /^  can stream: yes$/ { streams = 1 }
             vivid && /^    [A-Z0-9]+ / { fmt = /\(marq reads it as [a-z0-9]+\)$/ }
             vivid && fmt && /^      [0-9]+x[0-9]+/ { sized = 1 }
             END { done(); exit !ok }' "$out/cameras.txt"
    grep -m1 -A4 ': vivid$' "$out/cameras.txt" 2>/dev/null | sed 's/^/    /'
    local line frames markers
    line=$(grep -m1 '^frames ' "$out/replay.txt" 2>/dev/null || true)
    frames=$(sed -n 's/^frames \([0-9]*\),.*/\1/p' <<<"$line")
    markers=$(sed -n 's/.*, \([0-9.]*\) markers\/frame.*/\1/p' <<<"$line")
    if [ "$(fact marq-replay-status)" != 0 ]; then
        fail marq-replay "marq replay exited with $(fact marq-replay-status): $(head -c 300 "$out/replay.err" 2>/dev/null)"
    elif [ "$frames" != 5 ] || ! awk -v m="${markers:-0}" 'BEGIN { exit !(m > 0) }'; then
        fail marq-replay "expected 5 frames with markers/frame > 0, got '$line'"
    else
        pass marq-replay
        echo "    marq replay in the guest: $line"
    fi
}
