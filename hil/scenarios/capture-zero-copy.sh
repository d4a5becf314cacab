# capture-zero-copy: the capture test suite's device tests on real vivid nodes.
# The cross-built test_capture_device streams from the single-planar node of
# vivid's first instance and the multi-planar node of its second, and checks
# that over 60 frames the tracker's luminance view points into the driver's
# own mmap()ed buffers (/proc/self/maps names the device), that no heap
# allocation happens from dequeue to the view, and that every frame carries
# an exported dma-buf, for each of grey, nv12, yuv420 and yuyv the node offers;
# and that the orientation overrides are applied: hflip, vflip and rotation
# 180 by the driver (the test pattern's columns come out mirrored, or not),
# rotation 90 and 270 by the pipeline's turning pass (the columns come out as
# rows, in order or reversed).
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="capture device tests on vivid (single- and multi-planar): zero copies, zero allocations, dma-buf per frame"
timeout=180

prepare() {
    local bin=$build_aarch64/tests/capture/test_capture_device
    [ -x "$bin" ] || die "$bin is missing: run scripts/setup-cross"
    share_file "$bin" "$1/test_capture_device"
}

guest() {
    cat <<'EOF'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
for want in vivid-000-vid-cap:single vivid-001-vid-cap:multi; do
    node=''
    for d in /sys/class/video4linux/video*; do
        [ "$(cat "$d/name" 2>/dev/null)" = "${want%%:*}" ] && node=/dev/${d##*/}
    done
    kind=${want#*:}
    f node-$kind "$node"
    [ -n "$node" ] || continue
    MARQ_TEST_V4L2_DEVICE=$node /share/test_capture_device \
        --gtest_filter='V4l2Device.*' >"$HIL_OUT/$kind.log" 2>&1
    f status-$kind $?
done
EOF
}

check() {
    local kind
    for kind in single multi; do
        if [ -z "$(fact node-$kind)" ]; then
            fail "$kind-planar" "no vivid node for the $kind-planar case"
            continue
        fi
        # A skipped test exits 0 too: require the measurement line.
        if [ "$(fact status-$kind)" = 0 ] && grep -q ' 0 allocations, 0 copies' "$out/$kind.log" &&
            grep -q ': orientation: ' "$out/$kind.log" && grep -q ': quarter turns: ' "$out/$kind.log"; then
            pass "$kind-planar"
            grep -E ' allocations, | not offered|: orientation: |: quarter turns: ' "$out/$kind.log" | sed 's/^/    /'
            if [ "$kind" = multi ] && ! grep -q 'nv12, 60 frames' "$out/$kind.log"; then
                fail nv12-multi-planar "the multi-planar node did not stream NV12"
            fi
        else
            fail "$kind-planar" "$(grep -m3 -E 'Failure|error|Expected|lies in' "$out/$kind.log" | tr '\n' ' ')"
        fi
    done
}
