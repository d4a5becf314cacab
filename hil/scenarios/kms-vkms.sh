# kms-vkms: marq's KMS compositor on the virtual KMS display.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marq replay with compositor.backend kms on vkms: mode set, page flips on the vblank grid, scanout buffers read back and compared with the software backend"
timeout=240

frames=20

prepare() {
    local clip
    clip=$(test_clip 320 240 "$frames")
    share_file "$clip" "$1/clip.y4m"
    share_file "${clip%.y4m}.calib.yaml" "$1/clip.calib.yaml"
}

guest() {
    echo "frames=$frames"
    guest_vkms_card
    cat <<'EOF'
for s in /sys/class/drm/card*-Virtual-*/status; do [ -e "$s" ] && f connector "$s" "$(cat "$s")"; done
EOF
    guest_replay_config /tmp/kms.yaml kms "  planes: one"
    cat <<'EOF'
marq replay --config /tmp/kms.yaml >"$HIL_OUT/replay.txt" 2>"$HIL_OUT/replay.err"
f replay-status $?
EOF
}

check() {
    local err=$out/replay.err modeset line
    expect vkms-card "no DRM card on the vkms device" [ "$(fact card)" != none ]
    expect replay "marq replay exited with $(fact replay-status): $(tail -c 400 "$err" 2>/dev/null)" \
        [ "$(fact replay-status)" = 0 ]
    modeset=$(grep -m1 'kms: /dev/dri/card[0-9]* (vkms) .* set, picture 320x240' "$err" || true)
    if [ -n "$modeset" ]; then
        pass modeset
        echo "    ${modeset#*kms: }"
    else
        fail modeset "no 'kms: ... (vkms) ... set, picture 320x240' line in replay.err"
    fi
    # "kms: N page flips, period P ms; intervals mean A min B max C ms; K of M on the vblank grid"
    check_page_flips kms: "$frames" "$err"
    # The scanout buffers as marq read them back, against the software
    # backend of the host build on the same clip.
    check_readback software
}
