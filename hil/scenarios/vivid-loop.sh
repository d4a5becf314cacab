# vivid-loop: a recorded video plays into the virtual camera.
# The host turns a `marq synth` clip into raw YUYV 640x480 frames with each
# frame's number stamped into its top rows (hil/tools/y4m2yuyv.py); in the
# guest hil/probes/vloop streams them into vivid's output node with Loop
# Video on and captures from its capture node, decoding every stamp; the
# host checks the stamps and compares dumped captures with their sources
# (hil/tools/check_loop.py).
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marq synth clip -> vivid output -> loop -> capture: frame stamps and pixels match"
timeout=180
width=640 height=480 frames=30

prepare() {
    local clip
    clip=$(test_clip "$width" "$height" "$frames")
    python3 "$hil_dir/tools/y4m2yuyv.py" "$clip" "$1/clip.yuyv"
}

guest() {
    cat <<'EOF'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
cap='' out=''
for d in /sys/class/video4linux/video*; do
    case $(cat "$d/name") in
        vivid-000-vid-cap) cap=/dev/${d##*/} ;;
        vivid-000-vid-out) out=/dev/${d##*/} ;;
    esac
done
f nodes "$cap" "$out"
mkdir -p "$HIL_OUT/frames"
vloop "$cap" "$out" /share/clip.yuyv "$HIL_OUT/frames" >"$HIL_OUT/vloop.txt" 2>&1
f vloop-status $?
EOF
}

check() {
    if [ "$(fact vloop-status)" != 0 ]; then
        fail vloop "the probe failed (status $(fact vloop-status)): $(tail -n 3 "$out/vloop.txt" 2>/dev/null | tr '\n' ' ')"
    else
        pass vloop
        echo "    $(head -n1 "$out/vloop.txt")"
    fi
    [ -f "$out/frames/frames.txt" ] || return 0
    local verdict name reason
    while read -r verdict rest; do
        case $verdict in
            PASS) pass "$rest" ;;
            FAIL) name=${rest%%:*} reason=${rest#*: }; fail "$name" "$reason" ;;
            info) echo "    $rest" ;;
        esac
    done < <(python3 "$hil_dir/tools/check_loop.py" "$out/../clip.yuyv" "$width" "$height" "$out/frames")
}
