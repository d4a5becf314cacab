# kms-zero-copy: the camera's own buffers on the display, no CPU pass over
# the video. The cross-built test_kms_board's KmsZeroCopy test
# (tests/gfx/test_kms_board.cpp) streams vivid's webcam node
# (vivid-001-vid-cap) in RGB565 640x480, its 4 buffers exported as dma-bufs,
# through the kms backend on vkms (enable_overlay=1, writeback on) with
# planes: auto and drawVideo(frame, owner). vkms's primary plane takes
# RGB565 (V4L2 RGBP is DRM RGB565) and the backend picks vkms's 640x480
# mode, so each capture buffer is imported once (drmPrimeFDToHandle +
# drmModeAddFB2) and scanned out as it is, the scene on an ARGB8888 overlay
# plane above. The writeback connector's capture must equal the scene as the
# software backend draws it over the capture buffer's RGB565 as vkms shows
# it; 24 frames through 4 buffers, nothing allocated after warm-up, every
# buffer given back. drm.debug is 0x1df while it runs (every category but
# the vblank one; bit 0x01 logs why an atomic check fails): drm-debug.txt.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="kms backend scanning vivid's RGB565 dma-bufs out on vkms's primary plane (zero-copy), the scene on the overlay plane, checked through the writeback connector"
timeout=300

prepare() {
    local bin=$build_aarch64/tests/gfx/test_kms_board
    [ -x "$bin" ] || die "$bin is missing: build the aarch64 tree"
    share_file "$bin" "$1/test_kms_board"
}

guest() {
    guest_vkms_card
    cat <<'EOF2'
camera=''
for d in /sys/class/video4linux/video*; do
    [ "$(cat "$d/name" 2>/dev/null)" = vivid-001-vid-cap ] && camera=/dev/${d##*/}
done
f camera "${camera:-none}"
dmesg -c >/dev/null 2>&1
echo 0x1df >/sys/module/drm/parameters/debug
MARQ_TEST_DRM_DEVICE=$card MARQ_TEST_V4L2_DEVICE=$camera /share/test_kms_board \
    --gtest_filter='KmsZeroCopy.*' >"$HIL_OUT/zero-copy.log" 2>&1
f zero-copy-status $?
echo 0 >/sys/module/drm/parameters/debug
dmesg >"$HIL_OUT/drm-debug.txt" 2>&1
EOF2
}

check() {
    local log=$out/zero-copy.log path shown verdict=no
    expect vkms-card "no DRM card on the vkms device" [ "$(fact card)" != none ]
    expect camera "no vivid-001-vid-cap node" [ "$(fact camera)" != none ]
    path=$(grep -m1 '^video path: ' "$log" 2>/dev/null || true)
    # "zero-copy writeback: N of M pixels as shown, ...": every pixel.
    shown=$(awk '/^zero-copy writeback: / && $3 == $5 { n++ } END { print n + 0 }' "$log" 2>/dev/null || echo 0)
    if [ "$(fact zero-copy-status)" = 0 ] && [[ $path == "video path: video zero-copy"* ]] &&
        [ "$shown" = 1 ]; then
        verdict=yes
    fi
    expect zero-copy "KmsZeroCopy on $(fact camera) exited with $(fact zero-copy-status), ${path:-no video path line}: $(grep -m4 -E 'Failure|Expected|Which is|error|what\(\)' "$log" 2>/dev/null | tr '\n' ' ')" \
        [ "$verdict" = yes ]
    grep -E '^(video path|zero-copy)|kms: ' "$log" 2>/dev/null | sed 's/^ *//; s/^/    /' | head -12
    if [ "$verdict" != yes ]; then
        grep -E 'atomic|PRIME|prime|failed|-22|-12' "$out/drm-debug.txt" 2>/dev/null | head -12 | sed 's/^/    dmesg: /'
    fi
}
