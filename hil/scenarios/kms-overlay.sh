# kms-overlay: the KMS backend's two-plane path on vkms (loaded with
# enable_overlay=1; writeback is on by default in 6.1): the video on the
# primary plane, the scene and overlay on an ARGB8888 overlay plane blended
# by the display.
# 1. `marq replay` with compositor.backend kms (planes: auto) on a 320x240
#    clip: the log must name the two-plane path, one page flip per frame on
#    the 60 Hz vblank grid, and the pictures marq returns (the blend of the
#    two planes' buffers) must match the host's software render.
# 2. The cross-built test_kms_board (tests/gfx/test_kms_board.cpp) draws 12
#    frames with each layout (auto = two planes, one), compares every
#    finished picture with the software backend, then commits the writeback
#    connector and compares the display's own composition pixel by pixel.
#    vkms lets no two encoders share its CRTC (their possible_clones name
#    only themselves; Linux 6.1.194 drm_atomic_check_valid_clones refuses
#    the pair with EINVAL), so the backend takes the Virtual connector off
#    the CRTC for the writeback commit and puts it back after; docs/gfx.md.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="kms backend on vkms with an overlay plane: two planes blended by the display, page flips on the vblank grid, pictures and the writeback connector's capture checked"
timeout=300

frames=20

prepare() {
    local clip bin=$build_aarch64/tests/gfx/test_kms_board
    [ -x "$bin" ] || die "$bin is missing: build the aarch64 tree"
    share_file "$bin" "$1/test_kms_board"
    clip=$(test_clip 320 240 "$frames")
    share_file "$clip" "$1/clip.y4m"
    share_file "${clip%.y4m}.calib.yaml" "$1/clip.calib.yaml"
}

guest() {
    echo "frames=$frames"
    guest_vkms_card
    cat <<'EOF2'
f overlay-param "$(cat /sys/module/vkms/parameters/enable_overlay 2>/dev/null)"
f writeback-param "$(cat /sys/module/vkms/parameters/enable_writeback 2>/dev/null)"
EOF2
    guest_replay_config /tmp/kms.yaml kms "  planes: auto"
    cat <<'EOF2'
marq replay --config /tmp/kms.yaml >"$HIL_OUT/replay.txt" 2>"$HIL_OUT/replay.err"
f replay-status $?
MARQ_TEST_DRM_DEVICE=$card MARQ_TEST_KMS_OVERLAY=1 /share/test_kms_board >"$HIL_OUT/board-test.log" 2>&1
f board-test-status $?
EOF2
}

check() {
    local err=$out/replay.err line
    expect vkms-card "no DRM card on the vkms device" [ "$(fact card)" != none ]
    expect vkms-overlay "vkms enable_overlay is '$(fact overlay-param)', want Y (hil/board/modules)" \
        [ "$(fact overlay-param)" = Y ]
    expect replay "marq replay exited with $(fact replay-status): $(tail -c 400 "$err" 2>/dev/null)" \
        [ "$(fact replay-status)" = 0 ]
    line=$(grep -m1 'kms: two planes: video on primary plane' "$err" || true)
    if [ -n "$line" ]; then
        pass two-planes
        echo "    ${line#*kms: }"
    else
        fail two-planes "no 'kms: two planes' line in replay.err: $(grep -m1 'kms: one plane' "$err" || true)"
    fi
    check_page_flips kms: "$frames" "$err"
    check_readback software
    local log=$out/board-test.log
    expect board-test "test_kms_board exited with $(fact board-test-status): $(grep -m3 -E 'Failure|error|Expected|Which is' "$log" 2>/dev/null | tr '\n' ' ')" \
        [ "$(fact board-test-status)" = 0 ]
    # One writeback capture per layout, every pixel as the software backend drew it.
    local captures exact
    captures=$(grep -c '^writeback: ' "$log" 2>/dev/null || true)
    exact=$(awk '/^writeback: / && $2 == $4 { n++ } END { print n + 0 }' "$log" 2>/dev/null || echo 0)
    expect writeback "expected 2 writeback captures equal to the software backend, got ${captures:-0} ($exact exact): $(grep -m2 -E 'writeback|Failure' "$log" 2>/dev/null | tr '\n' ' ')" \
        [ "${captures:-0}:$exact" = 2:2 ]
    grep -E '^(layout|writeback):' "$log" 2>/dev/null | sed 's/^ *//; s/^/    /'
}
