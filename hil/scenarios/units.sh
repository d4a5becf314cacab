# units: the three shipped units, as shipped, on the full board's hardware
# (Debian 12 arm64 root disk with systemd and udev, marq from its packages,
# hil/board/make-image). The guest is the board's installer first:
#  - the venue is provisioned with `marq state provision` on the host (the
#    CA's key stays there); the board gets the server's and kiosk1's
#    identities in /etc/marq/security (root:marq, keys 0640), and
#    `apt-get install marq-stated` from the local repository starts the
#    state server on its shipped configuration, DDS Security on;
#  - /etc/marq/marqd.yaml keeps every shipped line and gains what this
#    board needs (docs/install.md, "Setting up a device"): the camera's
#    format (vivid loops the player's YUYV only when capture and output
#    formats match), the display (vkms, not virtio-gpu), the UI with its
#    font, the board file's keys, and kiosk1 in the venue's shared state;
#    the demo drop-in the image carries is removed, so marqd runs from the
#    package's unit alone;
#  - /etc/marq/marq-exhibitd.yaml names the emulated board's file (the
#    shipped one names the Raspberry Pi 4's), and the unit is enabled.
# vimc is unloaded first: libcamera would offer its sensor to source.type
# auto before any V4L2 node, and a kiosk has one camera. Then the checks:
# marqd READY from its unit with source auto on vivid (the clip looping
# through vloop --play), markers in the server's game state and heartbeats
# from kiosk1, frames on the vkms display (CRCs the kernel computes of what
# the CRTC scans out, and the plane's framebuffer owner), a uinput keypad's
# keys as the UI's actions in the journal; marq-exhibitd under its unit on
# gpio-sim (a bounced switch, a command driving an output, the stop making
# it safe); marq-stated serving with security (a provisioned client reads
# kiosk1's element, an unauthenticated one gets nothing); and each unit's
# `systemd-analyze security` exposure no worse than units-exposure.txt.
# Last, marqd starts again with no keypad: it runs, says it waits, and
# takes a keypad that comes later, goes and comes again, both times with
# its keys, without a restart.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marqd, marq-exhibitd and marq-stated from their shipped units: camera auto, vkms CRCs, uinput keys (also plugged in late and replugged), gpio-sim, DDS Security, exposure baseline"
board=full
timeout=1200
width=640 height=480 frames=30

# shellcheck source-path=SCRIPTDIR source=../lib/board-io.sh
. "$hil_dir/lib/board-io.sh"

exposure_baseline=$hil_dir/scenarios/units-exposure.txt

prepare() {
    local marq=$build_host/firmware/app/marq probes
    share_camera_clip "$1" "$width" "$height" "$frames"
    # The full board's disk has the firmware, not the probes.
    probes=$("$hil_dir/board/build-probes")
    cp "$probes/vloop" "$probes/uinputprobe" "$1/"
    # The venue's administrator provisions on their own machine; only the
    # identities go to the board, never the CA's key.
    "$marq" state provision "$1/venue" server kiosk1 operator >/dev/null
    rm -f "$1/venue/identity_ca.key"
    # The integrator's UI: a button per soft key and one for the 7 key, away
    # from the middle of the picture (uinputprobe taps it) and above the
    # touch screen's soft-key bar; its font beside it.
    mkdir -p "$1/ui"
    cp /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf "$1/ui/"
    cat >"$1/ui/kiosk.xml" <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<Ui font="DejaVuSans.ttf">
  <Layout width="640" height="480">
    <MarkerFrame thickness="6" color="#ff0000"/>
    <Label id="title" x="12" y="8" size="20" text="marq kiosk"/>
    <Button id="back" x="12" y="400" width="120" height="40" size="16" text="Back" key="cancel" action="back"/>
    <Button id="seven" x="260" y="400" width="120" height="40" size="16" text="7" key="digit7" action="seven"/>
    <Button id="ok" x="508" y="400" width="120" height="40" size="16" text="OK" key="confirm" action="ok"/>
  </Layout>
</Ui>
XML
}

guest() {
    guest_vivid_nodes
    guest_gpio_bank
    guest_exhibit_switches
    cat <<'EOF'
prop() { systemctl show -p "$2" --value "$1"; }
# wait_running UNIT SECONDS: until active/running.
wait_running() {
    for _ in $(seq "$2"); do
        [ "$(prop "$1" ActiveState)/$(prop "$1" SubState)" = active/running ] && return 0
        sleep 1
    done
    return 1
}
running() { echo "$(prop "$1" ActiveState)/$(prop "$1" SubState) user=$(ps -o user= -p "$(prop "$1" MainPID)" 2>/dev/null | tr -d ' ') restarts=$(prop "$1" NRestarts)"; }
# shipped PACKAGE FILE: the file as the package in the local repository has it.
shipped() { dpkg-deb --fsys-tarfile /srv/marq-apt/"$1"_*.deb | tar -xO ".$2"; }
uptime_s() { cut -d' ' -f1 /proc/uptime; }
t_start=$(uptime_s)
wait_running marqd.service 120
f boot-marqd "$(running marqd.service)"

# --- The board's one camera, the player, the keypad ------------------------
modprobe -r vimc; f vimc-unloaded $?
/share/vloop --play "$cap" "$out" /share/clip.yuyv 1200 >"$HIL_OUT/play.txt" 2>&1 &
player=$!
/share/uinputprobe 600 5 >"$HIL_OUT/uinput.txt" 2>&1 &
keypad=$!
for _ in $(seq 100); do
    grep -q '^ready' "$HIL_OUT/uinput.txt" 2>/dev/null &&
        grep -q 'vloop: playing' "$HIL_OUT/play.txt" 2>/dev/null && break
    sleep 0.1
done
udevadm settle --timeout=30
f camera "$cap"

# --- Installer: the venue's identities and the state server ----------------
install -d -m 0750 -o root -g marq /etc/marq/security
for file in identity_ca.pem permissions_ca.pem governance.p7s \
    server.pem server.permissions.p7s kiosk1.pem kiosk1.permissions.p7s; do
    install -m 0644 -o root -g marq "/share/venue/$file" /etc/marq/security/
done
install -m 0640 -o root -g marq /share/venue/server.key /share/venue/kiosk1.key /etc/marq/security/
DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends marq-stated \
    >"$HIL_OUT/apt.log" 2>&1
f stated-installed $?
wait_running marq-stated.service 120
f stated "$(running marq-stated.service)"
f stated-dropins "$(prop marq-stated.service DropInPaths)"
f stated-verify "$(dpkg --verify marq-stated | tr '\n' ';')"

# --- Installer: marqd for this board ---------------------------------------
card=''
for d in /sys/class/drm/card[0-9]; do
    [ "$(basename "$(readlink -f "$d/device")")" = vkms ] && card=/dev/dri/${d##*/}
done
f display "$card"
install -d -m 0755 /etc/marq/ui
install -m 0644 /share/ui/kiosk.xml /share/ui/DejaVuSans.ttf /etc/marq/ui/
sed -i -e '/^  height: 480$/a\  formats: [yuyv]             # the camera: vivid loops YUYV' \
    -e "/^  backend: kms/a\  device: $card              # the display: vkms" /etc/marq/marqd.yaml
cat >>/etc/marq/marqd.yaml <<CONF
# This board (hil units): its UI and keys, and kiosk1 in the venue's state.
ui: /etc/marq/ui/kiosk.xml
input:
  board: /usr/share/marq/boards/emulated-qemu.yaml
state:
  enabled: true
  device: kiosk1
dds:
  domain: 0
  peers: [127.0.0.1]
  security:
    identity_ca: /etc/marq/security/identity_ca.pem
    certificate: /etc/marq/security/kiosk1.pem
    private_key: /etc/marq/security/kiosk1.key
    permissions_ca: /etc/marq/security/permissions_ca.pem
    governance: /etc/marq/security/governance.p7s
    permissions: /etc/marq/security/kiosk1.permissions.p7s
CONF
shipped marq /etc/marq/marqd.yaml >"$HIL_OUT/marqd.yaml.shipped"
cp /etc/marq/marqd.yaml "$HIL_OUT/marqd.yaml.installed"
marqd --check /etc/marq/marqd.yaml >"$HIL_OUT/marqd-check.txt" 2>&1; f marqd-check $?
# The image's demo drop-in goes: from now on the package's unit alone.
rm -f /etc/systemd/system/marqd.service.d/10-hil-demo.conf
systemctl daemon-reload
t_marqd=$(uptime_s)
systemctl restart marqd.service
wait_running marqd.service 180
f marqd-ready-s "$t_marqd $(uptime_s)"
f marqd "$(running marqd.service)"
f marqd-type "$(prop marqd.service Type) $(prop marqd.service WatchdogUSec)"
f marqd-unit "$(prop marqd.service FragmentPath) dropins=$(prop marqd.service DropInPaths)"
f marqd-exec "$(systemctl cat marqd.service | sed -n 's/^ExecStart=//p' | tr '\n' ';')"
f marq-verify "$(dpkg --verify marq | tr '\n' ';')"
marqd_pid=$(prop marqd.service MainPID)

# --- The display: what the kernel scans out --------------------------------
dbg=''
mountpoint -q /sys/kernel/debug || mount -t debugfs debugfs /sys/kernel/debug
for d in /sys/kernel/debug/dri/[0-9]*; do
    grep -qs '^vkms ' "$d/name" && dbg=$d
done
f debugfs "$dbg"
sleep 3
cp "$dbg/state" "$HIL_OUT/drm-state-1.txt"
echo auto >"$dbg/crtc-0/crc/control"
timeout 5 cat "$dbg/crtc-0/crc/data" >"$HIL_OUT/crc.txt" 2>"$HIL_OUT/crc.err"
cp "$dbg/state" "$HIL_OUT/drm-state-2.txt"

# --- The keypad: keys and taps into the UI --------------------------------
kill -USR1 "$keypad"
wait "$keypad"; f keypad-exit $?
sleep 3

# --- The shared state: what the server has of kiosk1 -----------------------
mkdir -p /root/operator
for file in identity_ca.pem permissions_ca.pem governance.p7s operator.pem operator.key \
    operator.permissions.p7s; do
    cp "/share/venue/$file" /root/operator/
done
cat >/root/operator/operator.yaml <<'CONF'
dds:
  domain: 0
  peers: [127.0.0.1]
  security:
    identity_ca: /root/operator/identity_ca.pem
    certificate: /root/operator/operator.pem
    private_key: /root/operator/operator.key
    permissions_ca: /root/operator/permissions_ca.pem
    governance: /root/operator/governance.p7s
    permissions: /root/operator/operator.permissions.p7s
CONF
printf 'dds:\n  domain: 0\n  peers: [127.0.0.1]\n' >/root/operator/noauth.yaml
S="marq state --config /root/operator/operator.yaml --timeout 30000"
i=0
while [ $i -lt 30 ]; do
    m=$($S get "/Game/Devices/Device[@id='kiosk1']/@markers" 2>"$HIL_OUT/state-get.err")
    [ -n "$m" ] && break
    sleep 1; i=$((i + 1))
done
f server-markers "$m"
$S get "/Game/Devices/Device[@id='kiosk1']" >"$HIL_OUT/server-kiosk1.xml" 2>&1
# Discovery and the DDS Security handshakes of a new participant take several
# seconds on the emulated board under load (the first run gave up after 8 s):
# wait for five heartbeats, up to 40 s.
marq telemetry watch --config /root/operator/operator.yaml --device kiosk1 --count 5 \
    --timeout-ms 40000 >"$HIL_OUT/telemetry.txt" 2>"$HIL_OUT/telemetry.err"
marq state --config /root/operator/noauth.yaml --timeout 15000 get /Game \
    >"$HIL_OUT/noauth.txt" 2>"$HIL_OUT/noauth.err"
f noauth $?

# --- marq-exhibitd on the gpio-sim bank ------------------------------------
udevadm settle --timeout=30
f chip-group "$(stat -c %G "/dev/$chip")"
sed -i -e 's|^board: .*|board: /usr/share/marq/boards/emulated-qemu.yaml|' /etc/marq/marq-exhibitd.yaml
shipped marq-exhibitd /etc/marq/marq-exhibitd.yaml >"$HIL_OUT/marq-exhibitd.yaml.shipped"
cp /etc/marq/marq-exhibitd.yaml "$HIL_OUT/marq-exhibitd.yaml.installed"
systemctl enable --now marq-exhibitd.service >>"$HIL_OUT/apt.log" 2>&1
wait_running marq-exhibitd.service 60
f exhibitd "$(running marq-exhibitd.service)"
f exhibitd-unit "$(prop marq-exhibitd.service FragmentPath) dropins=$(prop marq-exhibitd.service DropInPaths)"
f exhibitd-verify "$(dpkg --verify marq-exhibitd | tr '\n' ';')"
exhibitd_pid=$(prop marq-exhibitd.service MainPID)
bounce 1 pull-down
for _ in $(seq 100); do
    journalctl -b -u marq-exhibitd.service --no-pager | grep -q 'exhibit enigma: on by switch' && break
    sleep 0.1
done
echo "mode enigma free game master" >/run/marq-exhibit/control
wait_for_value "$sim/sim_gpio5/value" 1
f exhibitd-output "$(cat "$sim/sim_gpio5/value")"
systemctl stop marq-exhibitd.service
f exhibitd-stop "$(prop marq-exhibitd.service ActiveState) result=$(prop marq-exhibitd.service Result) output=$(cat "$sim/sim_gpio5/value")"

# --- Exposure, then marqd's stop ------------------------------------------
for unit in marqd marq-exhibitd marq-stated; do
    systemd-analyze security --no-pager "$unit.service" >"$HIL_OUT/security-$unit.txt" 2>&1
    f exposure "$unit.service $(sed -n 's/.*Overall exposure level for .*: \([0-9.]*\) .*/\1/p' "$HIL_OUT/security-$unit.txt")"
done
f marqd-after "$(running marqd.service) pid-was=$marqd_pid pid=$(prop marqd.service MainPID)"
systemctl stop marqd.service
f marqd-stop "$(prop marqd.service ActiveState) result=$(prop marqd.service Result) status=$(prop marqd.service ExecMainStatus)"

# --- A keypad that comes later and is replugged -----------------------------
# marqd starts with no keypad (the first probe's devices are gone): it runs
# and waits for it. Then a keypad comes, plays, goes and comes again: both
# times its keys reach the UI, with no restart.
restarts_before=$(prop marqd.service NRestarts)
systemctl start marqd.service
wait_running marqd.service 180
late_pid=$(prop marqd.service MainPID)
late_journal() { journalctl -b -u marqd.service --no-pager -o cat _PID="$late_pid"; }
for _ in $(seq 60); do late_journal | grep -q "no input device named 'marq-hil-keys' yet" && break; sleep 1; done
for round in 1 2; do
    /share/uinputprobe 120 5 >"$HIL_OUT/uinput-late-$round.txt" 2>&1 &
    late_keypad=$!
    for _ in $(seq 60); do
        [ "$(late_journal | grep -c '(marq-hil-keys) connected')" -ge "$round" ] && break
        sleep 1
    done
    kill -USR1 "$late_keypad"
    wait "$late_keypad"; f late-keypad-exit-$round $?
done
sleep 3
f marqd-late "$(running marqd.service) restarts-before=$restarts_before pid-was=$late_pid pid=$(prop marqd.service MainPID)"
systemctl stop marqd.service
late_journal >"$HIL_OUT/marqd-late-journal.txt" 2>&1
kill "$player" 2>/dev/null; wait "$player" 2>/dev/null
f elapsed-s "$t_start $(uptime_s)"
journalctl -b -u marqd.service --no-pager -o cat _PID="$marqd_pid" >"$HIL_OUT/marqd-journal.txt" 2>&1
journalctl -b -u marqd.service --no-pager -o short-monotonic >"$HIL_OUT/marqd-unit-journal.txt" 2>&1
journalctl -b -u marq-exhibitd.service --no-pager -o cat _PID="$exhibitd_pid" >"$HIL_OUT/exhibitd-journal.txt" 2>&1
journalctl -b -u marq-stated.service --no-pager -o cat >"$HIL_OUT/stated-journal.txt" 2>&1
EOF
}

# The clip's marker ids (its ground truth), space-separated.
clip_ids() {
    python3 -c 'import json, sys
ids = {m["id"] for f in json.load(open(sys.argv[1]))["frames"] for m in f["markers"]}
print(" ".join(str(i) for i in sorted(ids)))' "$1"
}

check() {
    local ids crcs distinct
    # --- marq-stated ---
    expect stated-installed "apt-get install marq-stated exited $(fact stated-installed) (see $out/apt.log)" \
        [ "$(fact stated-installed)" = 0 ]
    expect stated-ready "marq-stated.service: $(fact stated)" \
        [ "$(fact stated)" = "active/running user=marq restarts=0" ]
    expect stated-as-shipped "marq-stated: drop-ins '$(fact stated-dropins)', dpkg --verify '$(fact stated-verify)'" \
        [ "$(fact stated-dropins)|$(fact stated-verify)" = "|" ]
    expect stated-security "marq-stated did not log serving with DDS Security" \
        grep -q 'on DDS domain 0 with DDS Security' "$out/stated-journal.txt"
    expect unauthenticated-refused "a client without the venue's identity got an answer (exit $(fact noauth))" \
        sh -c "[ '$(fact noauth)' != 0 ] && [ ! -s '$out/noauth.txt' ]"

    # --- marqd: the unit and its configuration as shipped ---
    expect marqd-as-shipped "marqd.service: $(fact marqd-unit)" \
        [ "$(fact marqd-unit)" = "/lib/systemd/system/marqd.service dropins=" ]
    expect marqd-package-files "dpkg --verify marq: '$(fact marq-verify)' (only the conffile may differ)" \
        [ "$(fact marq-verify)" = "??5?????? c /etc/marq/marqd.yaml;" ]
    expect config-only-added "the installer changed shipped lines of marqd.yaml: $(diff "$out/marqd.yaml.shipped" "$out/marqd.yaml.installed" | grep '^<' | head -n 3 | tr '\n' ' ')" \
        sh -c "[ -s '$out/marqd.yaml.shipped' ] && ! diff '$out/marqd.yaml.shipped' '$out/marqd.yaml.installed' | grep -q '^<'"
    expect config-check "marqd --check: $(head -c 300 "$out/marqd-check.txt" 2>/dev/null)" \
        [ "$(fact marqd-check)" = 0 ]
    expect marqd-ready "marqd.service: $(fact marqd)" \
        [ "$(fact marqd)" = "active/running user=marq restarts=0" ]
    expect marqd-notify "type and watchdog: $(fact marqd-type)" [ "$(fact marqd-type)" = "notify 10s" ]
    expect camera-auto "marqd's source auto did not take vivid's capture node $(fact camera)" \
        grep -qE "source auto: $(fact camera) \(vivid" "$out/marqd-journal.txt"
    expect vimc-unloaded "modprobe -r vimc exited $(fact vimc-unloaded)" [ "$(fact vimc-unloaded)" = 0 ]

    # --- marqd: markers tracked, as the state server and telemetry have it ---
    ids=" $(clip_ids "$out/../clip.json") "
    expect server-markers "the server's kiosk1 element has markers '$(fact server-markers)' (clip ids:$ids)" \
        bash -c 'm=$1 ids=$2; [ -n "$m" ] || exit 1
                 for id in $m; do [[ $ids == *" $id "* ]] || exit 1; done' _ "$(fact server-markers)" "$ids"
    expect telemetry "no five heartbeats from kiosk1 said online with fps > 0 (see $out/telemetry.txt)" \
        awk '/^heartbeat kiosk1 / && /status=online/ { split($5, a, "="); if (a[2] > 0) n++ }
             END { exit !(n >= 5) }' "$out/telemetry.txt"

    # --- marqd: frames on the vkms display ---
    crcs=$(awk 'NF >= 2 { n++ } END { print n + 0 }' "$out/crc.txt" 2>/dev/null)
    distinct=$(awk 'NF >= 2 { print $2 }' "$out/crc.txt" 2>/dev/null | sort -u | wc -l)
    expect display-crc "vkms computed $crcs CRCs of the scanout in 5 s, $distinct distinct (wanted >= 30 and >= 3: $(head -c 200 "$out/crc.err" 2>/dev/null))" \
        test "$crcs" -ge 30 -a "$distinct" -ge 3
    expect display-owner "no vkms plane scans out a framebuffer marqd allocated (drm-state-2.txt)" \
        grep -q 'allocated by = marqd' "$out/drm-state-2.txt"

    # --- marqd: keys ---
    expect input-opened "marqd did not open the keypad" \
        grep -q 'input for the UI: .*(marq-hil-keys)' "$out/marqd-journal.txt"
    expect keypad "uinputprobe exited $(fact keypad-exit)" [ "$(fact keypad-exit)" = 0 ]
    local actions
    actions=$(grep -o 'ui: .*' "$out/marqd-journal.txt" 2>/dev/null | tr '\n' '|')
    expect keys-mapped "the UI's events were '$actions'" \
        [ "$actions" = 'ui: button "back" action back|ui: button "ok" action ok|ui: button "seven" action seven|ui: button "back" action back|ui: button "ok" action ok|' ]
    expect marqd-stays "marqd after the checks: $(fact marqd-after)" \
        awk '$1 == "marqd-after" { split($5, a, "="); split($6, b, "=");
             exit !($2 == "active/running" && $4 == "restarts=0" && a[2] == b[2]) }' "$out/facts.txt"
    expect marqd-clean-stop "stop: $(fact marqd-stop)" \
        [ "$(fact marqd-stop)" = "inactive result=success status=0" ]

    # --- marqd: a keypad that comes later and is replugged ---
    local late="$out/marqd-late-journal.txt" sequence
    sequence='ui: button "back" action back|ui: button "ok" action ok|ui: button "seven" action seven|ui: button "back" action back|ui: button "ok" action ok|'
    expect late-start "marqd did not start without its keypad and say it waits (see $late)" \
        grep -q "no input device named 'marq-hil-keys' yet" "$late"
    expect late-keypads "the late keypads exited $(fact late-keypad-exit-1) and $(fact late-keypad-exit-2)" \
        [ "$(fact late-keypad-exit-1) $(fact late-keypad-exit-2)" = "0 0" ]
    expect late-connected "marqd did not take the keypad twice, with one unplug between (see $late)" \
        bash -c '[ "$(grep -c "(marq-hil-keys) connected" "$1")" = 2 ] &&
                 [ "$(grep -c "event[0-9]*: input device gone" "$1")" -ge 1 ]' _ "$late"
    actions=$(grep -o 'ui: .*' "$late" 2>/dev/null | tr '\n' '|')
    expect late-keys "the late keypads' UI events were '$actions'" [ "$actions" = "$sequence$sequence" ]
    expect late-stays "marqd through both keypads: $(fact marqd-late)" \
        awk '$1 == "marqd-late" { split($4, r, "="); split($5, rb, "="); split($6, a, "="); split($7, b, "=");
             exit !($2 == "active/running" && r[2] == rb[2] && a[2] == b[2]) }' "$out/facts.txt"

    # --- marq-exhibitd ---
    expect chip-group "the gpio-sim chip's group is '$(fact chip-group)', not gpio" [ "$(fact chip-group)" = gpio ]
    expect exhibitd-ready "marq-exhibitd.service: $(fact exhibitd)" \
        [ "$(fact exhibitd)" = "active/running user=marq restarts=0" ]
    expect exhibitd-as-shipped "marq-exhibitd.service: $(fact exhibitd-unit); dpkg --verify '$(fact exhibitd-verify)'" \
        [ "$(fact exhibitd-unit)|$(fact exhibitd-verify)" = "/lib/systemd/system/marq-exhibitd.service dropins=|??5?????? c /etc/marq/marq-exhibitd.yaml;" ]
    expect exhibitd-switch "marq-exhibitd did not log enigma's bounced switch-on once" \
        [ "$(grep -c 'exhibit enigma: on by switch exhibit2_switch' "$out/exhibitd-journal.txt")" = 1 ]
    expect exhibitd-output "sim_gpio5/value read $(fact exhibitd-output) after 'mode enigma free'" \
        [ "$(fact exhibitd-output)" = 1 ]
    expect exhibitd-stop-safe "after systemctl stop: $(fact exhibitd-stop)" \
        [ "$(fact exhibitd-stop)" = "inactive result=success output=0" ]

    # --- exposure against the baseline ---
    local unit score base
    while read -r unit base; do
        case $unit in ''|'#'*) continue ;; esac
        score=$(facts exposure | awk -v u="$unit" '$1 == u { print $2 }')
        expect "exposure-${unit%.service}" "$unit: exposure '$score', baseline $base (hil/scenarios/units-exposure.txt)" \
            awk -v s="$score" -v b="$base" 'BEGIN { exit !(s != "" && s + 0 <= b + 0) }'
    done <"$exposure_baseline"

    echo "    marqd READY: $(fact marqd-ready-s | awk '{ printf "%.1f s after its start", $2 - $1 }')"
    echo "    server's kiosk1 markers: $(fact server-markers); CRCs: $crcs, $distinct distinct"
    echo "    exposure: $(facts exposure | tr '\n' ' ')"
    echo "    guest: $(fact elapsed-s | awk '{ printf "%.0f s from the scenario start", $2 - $1 }'); boot: $(head -n1 "$out/boot-time.txt" 2>/dev/null)"
}
