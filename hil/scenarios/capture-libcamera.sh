# capture-libcamera: the libcamera backend on vimc, the camera libcamera 0.0.3
# sees on the board (it ignores vivid). The cross-built test_capture_device
# streams 30 frames from vimc's sensor through libcamera's vimc pipeline and
# IPA, checks that sequence numbers rise, that the luminance plane shows the
# test pattern, and that next() allocates nothing; then marqd runs on it.
# libcamera enumerates through libudev, which skips devices udev has not
# initialised, and the quick board has no udevd: the guest writes the udev
# database entries for the media and video nodes itself.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="libcamera backend on vimc: frames flow, no allocation per frame, marqd runs on it"
timeout=240
capture_frames=20

prepare() {
    local bin=$build_aarch64/tests/capture/test_capture_device
    [ -x "$bin" ] || die "$bin is missing: run scripts/setup-cross"
    share_file "$bin" "$1/test_capture_device"
}

guest() {
    cat <<EOF
f() { echo "\$*" >>"\$HIL_OUT/facts.txt"; }
mkdir -p /run/udev/data
for d in /sys/bus/media/devices/* /sys/class/video4linux/* /sys/class/v4l-subdev/*; do
    [ -e "\$d/dev" ] || continue
    : >"/run/udev/data/c\$(cat "\$d/dev")"
done
f media "\$(cat /sys/bus/media/devices/*/model 2>/dev/null | tr '\n' ' ')"
MARQ_TEST_LIBCAMERA_CAMERA=vimc /share/test_capture_device \
    --gtest_filter='LibcameraDevice.*' >"\$HIL_OUT/test.log" 2>&1
f test-status \$?
cat >/tmp/marqd.yaml <<CONF
source:
  type: libcamera
  camera_id: vimc
  width: 640
  height: 480
compositor:
  enabled: false
detections: /share/out/detections.jsonl
stats: /share/out/stats.json
max_frames: $capture_frames
log_level: info
CONF
marqd --config /tmp/marqd.yaml >"\$HIL_OUT/marqd.log" 2>&1
f marqd-status \$?
EOF
}

check() {
    if [ "$(fact test-status)" = 0 ] && grep -q ' 0 allocations' "$out/test.log"; then
        pass frames-flow
        echo "    $(grep '^libcamera ' "$out/test.log")"
    else
        fail frames-flow "$(grep -m4 -E 'Failure|error|Expected|libcamera' "$out/test.log" | tr '\n' ' ')"
    fi
    if [ "$(fact marqd-status)" = 0 ]; then
        pass marqd-exit
    else
        fail marqd-exit "marqd exited with '$(fact marqd-status)': $(tail -n 3 "$out/marqd.log" 2>/dev/null | tr '\n' ' ')"
    fi
    local frames
    frames=$(wc -l <"$out/detections.jsonl" 2>/dev/null || echo 0)
    expect frames "marqd delivered $frames frames, expected $capture_frames" [ "$frames" -eq "$capture_frames" ]
    echo "    $(grep -m1 'marqd: info: libcamera' "$out/marqd.log" 2>/dev/null)"
}
