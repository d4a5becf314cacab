# kms-ui: the 2D widget layer on the board's real display. `marq replay`
# with compositor.backend kms (planes: one) on vkms and a UI file with
# FreeType text (the board image's DejaVu Sans, hil/board/make-initramfs),
# a progress bar, a button, the red marker frame and a ring inventory. The
# scanout buffers read back must match the host's software backend drawing
# the same clip with the same UI file, and that reference must differ from
# the clip drawn without the UI (so the check fails when no widget reaches
# the display).
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="kms backend on vkms with the widget layer: text in the board's font, buttons, ring, marker frame read back from scanout and checked against the host's software render"
timeout=240

frames=12

# No profiler widget: its fps differ between the board and the host.
write_ui() {
    cat >"$1" <<'UI'
<?xml version="1.0" encoding="UTF-8"?>
<Ui>
  <Layout width="320" height="240">
    <MarkerFrame thickness="4" color="#ff0000"/>
    <Label id="hotspot" x="8" y="6" size="18" text="Mandora — Saal 3"/>
    <Progress id="progress" x="8" y="34" width="140" height="10" value="0.6"/>
    <Button id="map" x="236" y="6" width="76" height="24" size="13" text="Karte" focused="true"/>
    <Ring id="inventory" x="160" y="204" rx="96" ry="14" radius="14" size="12">
      <Item text="Lupe"/>
      <Item text="Kamera"/>
      <Item text="Notiz"/>
      <Item text="Karte"/>
    </Ring>
  </Layout>
</Ui>
UI
}

prepare() {
    local clip
    clip=$(test_clip 320 240 "$frames")
    share_file "$clip" "$1/clip.y4m"
    share_file "${clip%.y4m}.calib.yaml" "$1/clip.calib.yaml"
    write_ui "$1/ui.xml"
}

guest() {
    echo "frames=$frames"
    guest_vkms_card
    cat <<'EOF'
f font "$(ls /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf 2>/dev/null || echo none)"
EOF
    guest_replay_config /tmp/kms.yaml kms "  planes: one" "ui: /share/ui.xml"
    cat <<'EOF'
marq replay --config /tmp/kms.yaml >"$HIL_OUT/replay.txt" 2>"$HIL_OUT/replay.err"
f replay-status $?
EOF
}

# reference NAME UI: the host build's software backend on the same clip,
# with the UI file UI (empty: none), into $out/../NAME.y4m.
reference() {
    local name=$1 ui=$2 dir=$out/..
    {
        printf 'source:\n  path: %s\ncamera:\n  calibration: %s\n' "$dir/clip.y4m" "$dir/clip.calib.yaml"
        printf 'tracker:\n  marker_size: 0.08\ncompositor:\n  backend: software\n'
        [ -n "$ui" ] && printf 'ui: %s\n' "$ui"
        printf 'output: %s\nmax_frames: %s\n' "$dir/$name.y4m" "$frames"
    } >"$dir/$name.yaml"
    "$build_host/firmware/app/marq" replay --config "$dir/$name.yaml" >/dev/null 2>"$dir/$name.err"
}

check() {
    local err=$out/replay.err verdict dir=$out/..
    expect vkms-card "no DRM card on the vkms device" [ "$(fact card)" != none ]
    expect font "the board image has no /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf" \
        [ "$(fact font)" != none ]
    expect replay "marq replay exited with $(fact replay-status): $(tail -c 400 "$err" 2>/dev/null)" \
        [ "$(fact replay-status)" = 0 ]
    if ! reference with-ui "$dir/ui.xml" || ! reference without-ui ''; then
        fail readback "the host reference renders failed: $(tail -c 300 "$dir"/with*-ui.err)"
        return
    fi
    # The UI must be visible at all: the two references differ.
    verdict=$(python3 "$hil_dir/tools/compare_y4m.py" "$dir/with-ui.y4m" "$dir/without-ui.y4m" 2>&1 || true)
    expect ui-drawn "the UI changes too little of the picture to be checked: $verdict" \
        grep -q '^differ' <<<"$verdict"
    echo "    with against without the UI: $verdict"
    verdict=$(python3 "$hil_dir/tools/compare_y4m.py" "$out/readback.y4m" "$dir/with-ui.y4m" 2>&1 || true)
    expect readback "$verdict" grep -q '^match' <<<"$verdict"
    echo "    board against host, both with the UI: $verdict"
}
