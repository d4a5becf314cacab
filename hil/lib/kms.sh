# Pieces shared by the KMS scenarios (kms-vkms, kms-overlay, kms-egl, kms-ui).
# shellcheck shell=bash disable=SC2154 # $out, $build_host, $hil_dir, $frames: hil/run's and the scenario's

# guest_vkms_card: guest-script snippet (print it from guest()): defines f
# (append a fact), sets $card to vkms's DRM node and records it as fact
# `card` ("none" without one).
guest_vkms_card() {
    cat <<'SNIP'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
card=''
for c in /sys/class/drm/card*; do
    n=${c##*/}
    case $n in *-*) continue ;; esac
    case $(readlink -f "$c/device") in */vkms) card=/dev/dri/$n ;; esac
done
f card "${card:-none}"
SNIP
}

# check_page_flips PREFIX EXPECTED LOG: the backend's summary line in LOG,
# "PREFIX N page flips, period P ms; intervals ...; K of M on the vblank grid":
# `page-flips` passes when N = EXPECTED, `flip-rate` when every interval is
# on the 60 Hz vblank grid.
check_page_flips() {
    local prefix=$1 expected=$2 log=$3 line flips grid total period
    line=$(grep -m1 "$prefix [0-9]* page flips" "$log" || true)
    flips=$(sed -n "s/.*$prefix \([0-9]*\) page flips.*/\1/p" <<<"$line")
    grid=$(sed -n 's/.*; \([0-9]*\) of \([0-9]*\) on the vblank grid.*/\1/p' <<<"$line")
    total=$(sed -n 's/.*; \([0-9]*\) of \([0-9]*\) on the vblank grid.*/\2/p' <<<"$line")
    period=$(sed -n 's/.*period \([0-9.]*\) ms.*/\1/p' <<<"$line")
    expect page-flips "expected $expected page flips, got '${line:-no $prefix flip line}'" \
        [ "$flips" = "$expected" ]
    if [ -n "$total" ] && [ "$total" -gt 0 ] && [ "$grid" = "$total" ] &&
        awk -v p="${period:-0}" 'BEGIN { exit !(p > 16.5 && p < 16.8) }'; then
        pass flip-rate
    else
        fail flip-rate "every flip must land on a 60 Hz vblank (period 16.67 ms), got '${line:-none}'"
    fi
    [ -n "$line" ] && echo "    ${line#*"$prefix" }"
}

# check_readback BACKEND: `readback` passes when the pictures the board read
# back (share/out/readback.y4m) match the host build's BACKEND rendering the
# same clip (compare_y4m.py).
check_readback() {
    local backend=$1 ref=$out/../reference.y4m verdict
    cat >"$out/../reference.yaml" <<CONF
source:
  path: $out/../clip.y4m
camera:
  calibration: $out/../clip.calib.yaml
tracker:
  marker_size: 0.08
compositor:
  backend: $backend
output: $ref
max_frames: $frames
CONF
    if "$build_host/firmware/app/marq" replay --config "$out/../reference.yaml" >/dev/null \
        2>"$out/../reference.err"; then
        verdict=$(python3 "$hil_dir/tools/compare_y4m.py" "$out/readback.y4m" "$ref" 2>&1 || true)
        expect readback "$verdict" grep -q '^match' <<<"$verdict"
        echo "    $verdict"
    else
        fail readback "the host reference render ($backend) failed: $(tail -c 300 "$out/../reference.err")"
    fi
}

# guest_replay_config FILE BACKEND [LINE...]: guest-script snippet writing
# the KMS scenarios' `marq replay` configuration to FILE: the shared clip and
# its calibration, compositor.backend BACKEND on vkms's $card, the read-back
# output and stats in the share, $frames frames, info logs. Each LINE is
# added after compositor.device (indent it by two to stay in that section).
guest_replay_config() {
    local file=$1 backend=$2 line
    shift 2
    # $card and $frames are the guest's: the heredoc expands them there.
    # shellcheck disable=SC2016
    printf 'cat >%s <<CONF\nsource:\n  path: /share/clip.y4m\ncamera:\n  calibration: /share/clip.calib.yaml\ntracker:\n  marker_size: 0.08\ncompositor:\n  backend: %s\n  device: $card\n' \
        "$file" "$backend"
    for line in "$@"; do printf '%s\n' "$line"; done
    # shellcheck disable=SC2016
    printf 'output: /share/out/readback.y4m\nstats: /share/out/stats.json\nmax_frames: $frames\nlog_level: info\nCONF\n'
}
