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
    cat <<'EOF'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
card=''
for c in /sys/class/drm/card*; do
    n=${c##*/}
    case $n in *-*) continue ;; esac
    case $(readlink -f "$c/device") in */vkms) card=/dev/dri/$n ;; esac
done
f card "${card:-none}"
for s in /sys/class/drm/card*-Virtual-*/status; do [ -e "$s" ] && f connector "$s" "$(cat "$s")"; done
cat >/tmp/kms.yaml <<CONF
source:
  path: /share/clip.y4m
camera:
  calibration: /share/clip.calib.yaml
tracker:
  marker_size: 0.08
compositor:
  backend: kms
  device: $card
  planes: one
output: /share/out/readback.y4m
stats: /share/out/stats.json
max_frames: $frames
log_level: info
CONF
marq replay --config /tmp/kms.yaml >"$HIL_OUT/replay.txt" 2>"$HIL_OUT/replay.err"
f replay-status $?
EOF
}

check() {
    local err=$out/replay.err modeset line flips grid total period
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
    line=$(grep -m1 'kms: [0-9]* page flips' "$err" || true)
    flips=$(sed -n 's/.*kms: \([0-9]*\) page flips.*/\1/p' <<<"$line")
    grid=$(sed -n 's/.*; \([0-9]*\) of \([0-9]*\) on the vblank grid.*/\1/p' <<<"$line")
    total=$(sed -n 's/.*; \([0-9]*\) of \([0-9]*\) on the vblank grid.*/\2/p' <<<"$line")
    period=$(sed -n 's/.*period \([0-9.]*\) ms.*/\1/p' <<<"$line")
    expect page-flips "expected $frames page flips, got '${line:-no kms flip line}'" [ "$flips" = "$frames" ]
    if [ -n "$total" ] && [ "$total" -gt 0 ] && [ "$grid" = "$total" ] &&
        awk -v p="${period:-0}" 'BEGIN { exit !(p > 16.5 && p < 16.8) }'; then
        pass flip-rate
    else
        fail flip-rate "every flip must land on a 60 Hz vblank (period 16.67 ms), got '${line:-none}'"
    fi
    [ -n "$line" ] && echo "    ${line#*kms: }"
    # The scanout buffers as marq read them back, against the software
    # backend of the host build on the same clip.
    local ref=$out/../reference.y4m verdict
    if "$build_host/firmware/app/marq" replay "$out/../clip.y4m" --calib "$out/../clip.calib.yaml" \
        --size 0.08 --max-frames "$frames" --out "$ref" >/dev/null 2>"$out/../reference.err"; then
        verdict=$(python3 "$hil_dir/tools/compare_y4m.py" "$out/readback.y4m" "$ref" 2>&1 || true)
        expect readback "$verdict" grep -q '^match' <<<"$verdict"
        echo "    $verdict"
    else
        fail readback "the host reference render failed: $(tail -c 300 "$out/../reference.err")"
    fi
}
