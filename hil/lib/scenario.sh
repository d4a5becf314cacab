# shellcheck shell=bash
# Helpers for the host part of a scenario (sourced by hil/run, after
# common.sh, in the subshell that runs one scenario). A scenario file
# hil/scenarios/NAME.sh defines:
#   description   one line for hil/run --list
#   timeout       seconds the board may take, boot to power-off
#   prepare SHARE put the guest's inputs into SHARE (host side)
#   guest         print the guest script (run by /init as /share/scenario.sh
#                 with HIL_OUT=/share/out; it writes facts there)
#   check OUT     judge OUT (the guest's /share/out) with pass/fail
# and optionally:
#   board=full    boot the full board (systemd on the Debian root disk)
#   network=link  give the board a network link to the host (hil/lib/link.sh)
#   host_start SHARE  (network=link) start the host's peers with link_spawn;
#                 they run until after check
# hil/run sets: scenario (the name), results (the file pass/fail append to).

# PASS/FAIL lines: "PASS scenario/check" or "FAIL scenario/check: reason".
pass() { printf 'PASS %s/%s\n' "$scenario" "$1" | tee -a "$results"; }
fail() { printf 'FAIL %s/%s: %s\n' "$scenario" "$1" "$2" | tee -a "$results"; }

# Facts are the "KEY VALUE..." lines a guest script appends to
# $HIL_OUT/facts.txt. fact KEY prints the value of the first KEY line;
# facts KEY all of them, one per line.
# Both print nothing, successfully, when the guest wrote no facts.
fact() { awk -v k="$1" '$1 == k { sub(/^[^ ]+ ?/, ""); print; exit }' "$out/facts.txt" 2>/dev/null || true; }
facts() { awk -v k="$1" '$1 == k { sub(/^[^ ]+ ?/, ""); print }' "$out/facts.txt" 2>/dev/null || true; }

# check NAME "reason if false" test-command...: pass when the command succeeds.
expect() {
    local name=$1 reason=$2
    shift 2
    if "$@"; then pass "$name"; else fail "$name" "$reason"; fi
}

# A synthetic marker video from the host build's `marq synth --stamp` (each
# frame carries its number: hil/probes/stamp.h), cached by the
# marq binary and the size: prints the path of the .y4m (its .calib.yaml and
# .json lie beside it).
test_clip() {
    local w=$1 h=$2 n=$3 marq=$build_host/firmware/app/marq key dir
    [ -x "$marq" ] || die "$marq is missing: build the host tree (scripts/setup)"
    key=$(hash_files "$marq")
    dir=$cache_root/clips
    local clip=$dir/synth-$key-${w}x${h}x$n-stamped.y4m
    if [ ! -f "$clip" ]; then
        mkdir -p "$dir"
        find "$dir" -maxdepth 1 \( -name 'synth-*' ! -name "synth-$key-*" -o -name '.partial-*' \) \
            -exec rm -rf {} +
        # Rendered in a directory of its own and moved into place whole with its
        # ground truth and calibration, the video last: an interrupted render
        # is never taken for a finished clip.
        local tmp=$dir/.partial-$$ name=${clip##*/}
        rm -rf "$tmp"
        mkdir -p "$tmp"
        "$marq" synth --stamp --out "$tmp/$name" --width "$w" --height "$h" --frames "$n" \
            >/dev/null 2>&1 || { rm -rf "$tmp"; die "marq synth --out $tmp/$name failed"; }
        mv "$tmp/${name%.y4m}.json" "${clip%.y4m}.json"
        mv "$tmp/${name%.y4m}.calib.yaml" "${clip%.y4m}.calib.yaml"
        mv "$tmp/$name" "$clip"
        rm -rf "$tmp"
    fi
    printf '%s\n' "$clip"
}

# Puts a file into the share: a hard link when it can, else a copy.
share_file() { ln -f "$1" "$2" 2>/dev/null || cp "$1" "$2"; }

# Guest-script snippets shared by the camera scenarios (print them from guest()).
# guest_vivid_nodes: defines nodes(), which sets $cap and $out to vivid's
# capture and output nodes, and calls it once.
guest_vivid_nodes() {
    cat <<'SNIP'
nodes() {
    cap='' out=''
    for d in /sys/class/video4linux/video*; do
        case $(cat "$d/name" 2>/dev/null) in
            vivid-000-vid-cap) cap=/dev/${d##*/} ;;
            vivid-000-vid-out) out=/dev/${d##*/} ;;
        esac
    done
}
nodes
SNIP
}

# guest_vivid_player SECONDS FACT LOG: defines f (append a fact) and the
# vivid nodes (guest_vivid_nodes), records them as fact FACT, and starts
# `vloop --play` looping /share/clip.yuyv into vivid for SECONDS in the
# background ($player; its output in $HIL_OUT/LOG), then gives it 2 s.
guest_vivid_player() {
    echo 'f() { echo "$*" >>"$HIL_OUT/facts.txt"; }'
    guest_vivid_nodes
    cat <<SNIP
f $2 "\$cap" "\$out"
vloop --play "\$cap" "\$out" /share/clip.yuyv $1 >"\$HIL_OUT/$3" 2>&1 &
player=\$!
sleep 2
SNIP
}

# guest_marqd_config WIDTH HEIGHT FRAMES: writes /tmp/marqd.yaml for marqd on
# vivid's capture node ($cap, YUYV like the player) with the clip's
# calibration, detections to /share/out/detections.jsonl and stats beside.
guest_marqd_config() {
    cat <<SNIP
cat >/tmp/marqd.yaml <<CONF
source:
  type: v4l2
  device: \$cap
  width: $1
  height: $2
  formats: [yuyv]   # what the player plays: Loop Video needs equal formats
  buffers: 4
  dmabuf: true
camera:
  calibration: /share/clip.calib.yaml
tracker:
  marker_size: 0.08
compositor:
  enabled: false
detections: /share/out/detections.jsonl
stats: /share/out/stats.json
max_frames: $3
log_level: info
CONF
SNIP
}

# Shares what the marqd scenarios read: the clip as stamped YUYV, its
# calibration and its ground truth.
share_camera_clip() {
    local clip
    clip=$(test_clip "$2" "$3" "$4")
    python3 "$hil_dir/tools/y4m2yuyv.py" "$clip" "$1/clip.yuyv"
    share_file "${clip%.y4m}.calib.yaml" "$1/clip.calib.yaml"
    share_file "${clip%.y4m}.json" "$1/clip.json"
}

# Turns check_detections.py output into pass/fail lines, names prefixed by $1.
judge_detections() {
    local prefix=$1 verdict rest name reason
    shift
    while read -r verdict rest; do
        case $verdict in
            PASS) pass "$prefix$rest" ;;
            FAIL) name=${rest%%:*} reason=${rest#*: }; fail "$prefix$name" "$reason" ;;
            info) echo "    $rest" ;;
        esac
    done < <(python3 "$hil_dir/tools/check_detections.py" "$@")
}
