# kms-egl: the "egl-kms" backend on vkms: GLES2 through GBM and EGL's GBM
# platform on the display, Mesa's kms_swrast (llvmpipe rendering into dumb
# buffers, vkms has no GPU). The quick board carries no Mesa: prepare() puts
# libEGL_mesa, kms_swrast_dri.so and their library closure (from the arm64
# multiarch packages libegl-mesa0 and libgl1-mesa-dri) into the share, and
# the guest points glvnd and the DRI loader there.
# `marq replay` on a 320x240 clip: the log must name the GBM platform and
# the modeset, every frame after the first (the modeset) a page flip on the
# 60 Hz vblank grid, and the pictures marq read back from the scanout
# buffers must match the host's "egl" backend (the same GLES2 renderer,
# headless llvmpipe) on the same clip.
# Then the cross-built test_egl_board (tests/gfx/test_egl_board.cpp) draws
# vivid's webcam buffers (vivid-001-vid-cap, dma-bufs exported) through
# egl-kms in grey, NV12 and YUYV; every picture must equal the software
# backend's. kms_swrast offers EGL_EXT_image_dma_buf_import and creates the
# image of a vivid dma-buf, but crashes (SIGSEGV) sampling it, so the
# backend does not import on a software renderer and uploads; on a GPU
# every frame must come from the imported buffer.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="egl-kms backend on vkms: GLES2 via GBM + kms_swrast, page flips on the vblank grid, scanout read back and compared with the host's egl backend, vivid's dma-bufs imported as textures"
timeout=600

frames=20

# copy_closure FILE DEST: FILE and the libraries it needs (NEEDED, from the
# arm64 multiarch directories) into DEST, skipping glibc's own.
copy_closure() {
    local soname dir found
    for soname in $(aarch64-linux-gnu-readelf -d "$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]$/\1/p'); do
        case $soname in libc.so.*|libm.so.*|libdl.so.*|libpthread.so.*|ld-linux-*|librt.so.*) continue ;; esac
        [ -e "$2/$soname" ] && continue
        found=
        for dir in /usr/lib/aarch64-linux-gnu /lib/aarch64-linux-gnu; do
            if [ -e "$dir/$soname" ]; then found=$dir/$soname; break; fi
        done
        [ -n "$found" ] || die "$1 needs $soname, which is not installed for arm64"
        cp -L "$found" "$2/$soname"
        copy_closure "$found" "$2"
    done
}

prepare() {
    local clip mesa=$1/mesa lib=/usr/lib/aarch64-linux-gnu bin=$build_aarch64/tests/gfx/test_egl_board
    [ -x "$bin" ] || die "$bin is missing: build the aarch64 tree (MARQ_WITH_EGL=ON)"
    share_file "$bin" "$1/test_egl_board"
    [ -f "$lib/libEGL_mesa.so.0" ] || die "libEGL_mesa.so.0 (arm64) is missing: apt-get install libegl-mesa0:arm64"
    [ -f "$lib/dri/kms_swrast_dri.so" ] || die "kms_swrast_dri.so (arm64) is missing: apt-get install libgl1-mesa-dri:arm64"
    mkdir -p "$mesa/lib/dri" "$mesa/egl"
    cp -L "$lib/libEGL_mesa.so.0" "$mesa/lib/"
    cp -L "$lib/dri/kms_swrast_dri.so" "$mesa/lib/dri/"
    copy_closure "$lib/libEGL_mesa.so.0" "$mesa/lib"
    copy_closure "$lib/dri/kms_swrast_dri.so" "$mesa/lib"
    printf '{"file_format_version": "1.0.0", "ICD": {"library_path": "libEGL_mesa.so.0"}}\n' \
        >"$mesa/egl/50_mesa.json"
    du -sh "$mesa"
    clip=$(test_clip 320 240 "$frames")
    share_file "$clip" "$1/clip.y4m"
    share_file "${clip%.y4m}.calib.yaml" "$1/clip.calib.yaml"
}

guest() {
    echo "frames=$frames"
    guest_vkms_card
    guest_replay_config /tmp/egl.yaml egl-kms
    cat <<'EOF2'
export LD_LIBRARY_PATH=/share/mesa/lib LIBGL_DRIVERS_PATH=/share/mesa/lib/dri \
    __EGL_VENDOR_LIBRARY_DIRS=/share/mesa/egl
marq replay --config /tmp/egl.yaml >"$HIL_OUT/replay.txt" 2>"$HIL_OUT/replay.err"
f replay-status $?
camera=''
for d in /sys/class/video4linux/video*; do
    [ "$(cat "$d/name" 2>/dev/null)" = vivid-001-vid-cap ] && camera=/dev/${d##*/}
done
f egl-camera "${camera:-none}"
MARQ_TEST_DRM_DEVICE=$card MARQ_TEST_V4L2_DEVICE=$camera \
    /share/test_egl_board >"$HIL_OUT/egl-board.log" 2>&1
f egl-board-status $?
EOF2
}

check() {
    local err=$out/replay.err line
    expect vkms-card "no DRM card on the vkms device" [ "$(fact card)" != none ]
    expect replay "marq replay exited with $(fact replay-status): $(tail -c 600 "$err" 2>/dev/null)" \
        [ "$(fact replay-status)" = 0 ]
    line=$(grep -m1 'egl compositor: .*(gbm /dev/dri/card[0-9]* (vkms))' "$err" || true)
    if [ -n "$line" ]; then
        pass gbm-platform
        echo "    ${line#*egl compositor: }"
    else
        fail gbm-platform "no 'egl compositor: ... (gbm /dev/dri/cardN (vkms))' line in replay.err"
    fi
    line=$(grep -m1 'egl-kms: /dev/dri/card[0-9]* (vkms) .* set, picture 320x240' "$err" || true)
    if [ -n "$line" ]; then
        pass modeset
        echo "    ${line#*egl-kms: }"
    else
        fail modeset "no 'egl-kms: ... (vkms) ... set, picture 320x240' line in replay.err"
    fi
    # The first frame is the modeset; every later one a page flip.
    check_page_flips egl-kms: "$((frames - 1))" "$err"
    # The host's headless egl backend on the same clip.
    check_readback egl
    local log=$out/egl-board.log imported
    expect egl-board "test_egl_board on $(fact egl-camera) exited with $(fact egl-board-status): $(grep -m3 -E 'Failure|error|Expected|Which is' "$log" 2>/dev/null | tr '\n' ' ')" \
        [ "$(fact egl-board-status)" = 0 ]
    # The path the backend took for the camera's buffers, named in its log:
    # imported, or uploaded with the reason (kms_swrast is a software
    # renderer: no import, see docs/gfx.md).
    imported=$(grep -c -E 'egl compositor: video (imported from|uploaded per frame)' "$log" 2>/dev/null || true)
    expect video-path "test_egl_board's log names no video path: $(grep -m3 -E '^video |dma-buf' "$log" 2>/dev/null | tr '\n' ' ')" \
        [ "${imported:-0}" -gt 0 ]
    grep -E '^video |import' "$log" 2>/dev/null | sed 's/^ *//; s/^/    /' | sort -u | head -8
}
