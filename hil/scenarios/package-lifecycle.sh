# package-lifecycle: marq's Debian packages on the full board, through their
# whole life with apt and the image's local repository (/srv/marq-apt; the
# board has no network). At boot marq and marq-exhibitd are installed (by
# hil/board/make-image, with apt) and marqd runs from the package's unit.
# The guest starts marq-exhibitd from its unit on a gpio-sim bank (a drop-in
# in /run names the emulated board's board file), leaves data in
# /var/lib/marq, then:
#  - apt-get remove: the services stop, programs and units go, the
#    conffiles stay (status rc), the data stays;
#  - apt-get purge: nothing of the packages is left (every path dpkg listed,
#    /etc/marq, /var/cache/marq, the units' enablement links), except the
#    data in /var/lib/marq (marq-exhibitd's in /var/lib/marq/exhibit) and
#    the marq user who owns it;
#  - apt-get install again: marqd reaches READY from its unit, enabled,
#    marq-exhibitd runs again, and the data from before is all there.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marq's packages: installed with apt, marqd and marq-exhibitd from their units, remove, purge (data kept, nothing else), reinstall"
board=full
timeout=900

# shellcheck source-path=SCRIPTDIR source=../lib/board-io.sh
. "$hil_dir/lib/board-io.sh"

prepare() { :; }

guest() {
    guest_gpio_bank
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
# state NAME: the data directories, every entry with mode, owner and the
# content's hash, into $HIL_OUT/state-NAME.txt.
state() {
    find /var/lib/marq -printf '%y %m %u:%g %p\n' 2>/dev/null | sort |
        while read -r type mode owner path; do
            sum=-
            [ "$type" = f ] && sum=$(sha256sum "$path" | cut -d' ' -f1)
            echo "$type $mode $owner $path $sum"
        done >"$HIL_OUT/state-$1.txt"
}
# status PACKAGE: dpkg's abbreviated status and the version ("ii 0.1.0",
# "rc 0.1.0"), or none once dpkg has forgotten it.
status() {
    s=$(dpkg-query -W -f='${db:Status-Abbrev}${Version}' "$1" 2>/dev/null) || s=none
    case $s in un*) s=none ;; esac
    echo "$s"
}
running() { echo "$(prop "$1" ActiveState)/$(prop "$1" SubState) user=$(ps -o user= -p "$(prop "$1" MainPID)" 2>/dev/null | tr -d ' ')"; }
apt_quiet() { DEBIAN_FRONTEND=noninteractive apt-get -y -q "$@" >>"$HIL_OUT/apt.log" 2>&1; }

# Installed at image build, running from the package's unit.
wait_running marqd.service 90
f marqd-boot "$(running marqd.service)"
f marq-status "$(status marq)"
f exhibitd-status "$(status marq-exhibitd)"
f unit-owner "$(dpkg -S /lib/systemd/system/marqd.service 2>&1 | cut -d: -f1)"
f from-repo "$(apt-cache policy marq | grep -c 'file:/srv/marq-apt')"
f enabled-boot "$(systemctl is-enabled marqd.service)"

# marq-exhibitd from its unit, on the gpio-sim bank of the emulated board.
cat >/run/marq-exhibitd.yaml <<'CONF'
board: /usr/share/marq/boards/emulated-qemu.yaml
exhibits:
  morse:
    name: Morse station
    switch: exhibit1_switch
    mode_output: exhibit1_mode
CONF
mkdir -p /run/systemd/system/marq-exhibitd.service.d
cat >/run/systemd/system/marq-exhibitd.service.d/board.conf <<'CONF'
[Service]
ExecStart=
ExecStart=/usr/bin/marq-exhibitd --config /run/marq-exhibitd.yaml --control /run/marq-exhibit/control
ExecStopPost=
ExecStopPost=/usr/bin/marq-exhibitd --config /run/marq-exhibitd.yaml --safe
CONF
udevadm settle
f chip-group "$(stat -c %G "/dev/$chip")"
systemctl daemon-reload
systemctl start marq-exhibitd.service
wait_running marq-exhibitd.service 30
f exhibitd-boot "$(running marq-exhibitd.service)"

# The venue's data beside what the daemons keep.
printf 'venue data\n' >/var/lib/marq/venue.txt
chown marq:marq /var/lib/marq/venue.txt
# A reinstall renders the demo video again unless it is cached: under
# emulation that takes minutes, so the image's pre-rendered copy is put back.
cp -a /var/cache/marq /root/demo-cache
dpkg -L marq marq-exhibitd >"$HIL_OUT/files.txt"
systemctl stop marqd.service marq-exhibitd.service
state before

apt_quiet remove marq marq-exhibitd
f removed "$(status marq) $(status marq-exhibitd)"
f removed-unit "$(prop marqd.service LoadState) $(prop marq-exhibitd.service LoadState)"
f removed-programs "$(ls /usr/bin/marq /usr/bin/marqd /usr/bin/marq-exhibitd 2>/dev/null | wc -l)"
f removed-conffiles "$(ls /etc/marq/marqd.yaml /etc/marq/marq-exhibitd.yaml 2>/dev/null | wc -l)"
state removed

apt_quiet purge marq marq-exhibitd
f purged "$(status marq) $(status marq-exhibitd)"
{
    # Every path of the packages (shared directories such as /usr/bin aside).
    grep marq "$HIL_OUT/files.txt" | while read -r p; do
        if [ -e "$p" ] || [ -L "$p" ]; then echo "$p"; fi
    done
    # Anything else named after marq, except what the image added as the
    # board's administrator (hil/board/make-image): the local repository's
    # apt source, the demo configuration and its drop-in.
    find /etc /usr /var/cache /var/lib/systemd /var/lib/dpkg/info -name '*marq*' \
        ! -path /etc/apt/sources.list.d/marq-local.list ! -path /etc/hil/marqd-demo.yaml \
        ! -path '/etc/systemd/system/marqd.service.d*' 2>/dev/null
} | sort -u >"$HIL_OUT/leftovers.txt"
f leftovers "$(wc -l <"$HIL_OUT/leftovers.txt")"
f user-after-purge "$(getent passwd marq | cut -d: -f1,6)"
state purged

cp -a /root/demo-cache /var/cache/marq
apt_quiet install --no-install-recommends marq marq-exhibitd
f reinstalled "$(status marq) $(status marq-exhibitd)"
wait_running marqd.service 90
f marqd-reinstalled "$(running marqd.service)"
f enabled-reinstalled "$(systemctl is-enabled marqd.service)"
wait_running marq-exhibitd.service 30
f exhibitd-reinstalled "$(running marq-exhibitd.service)"
state reinstalled
journalctl -b -u marqd.service -u marq-exhibitd.service --no-pager >"$HIL_OUT/units-journal.txt" 2>&1
EOF
}

check() {
    local version
    version=$(fact marq-status)
    version=${version#ii }
    expect installed "marq '$(fact marq-status)', marq-exhibitd '$(fact exhibitd-status)', not installed" \
        [ "$(fact marq-status) $(fact exhibitd-status)" = "ii $version ii $version" ]
    expect from-repo "apt's policy for marq does not name file:/srv/marq-apt" [ "$(fact from-repo)" -ge 1 ]
    expect unit-owner "/lib/systemd/system/marqd.service belongs to '$(fact unit-owner)'" \
        [ "$(fact unit-owner)" = marq ]
    expect ready "marqd.service after boot: $(fact marqd-boot), enabled: $(fact enabled-boot)" \
        [ "$(fact marqd-boot) $(fact enabled-boot)" = "active/running user=marq enabled" ]
    expect chip-group "the gpio-sim chip belongs to group '$(fact chip-group)', not gpio (60-marq-gpio.rules)" \
        [ "$(fact chip-group)" = gpio ]
    expect exhibitd-runs "marq-exhibitd.service: $(fact exhibitd-boot)" \
        [ "$(fact exhibitd-boot)" = "active/running user=marq" ]
    expect remove "after apt-get remove: status '$(fact removed)', units '$(fact removed-unit)', $(fact removed-programs) programs left" \
        [ "$(fact removed) $(fact removed-unit) $(fact removed-programs)" = "rc $version rc $version not-found not-found 0" ]
    expect remove-keeps-conffiles "after apt-get remove $(fact removed-conffiles) of 2 conffiles are left" \
        [ "$(fact removed-conffiles)" = 2 ]
    expect remove-keeps-data "the data changed on apt-get remove" \
        cmp -s "$out/state-before.txt" "$out/state-removed.txt"
    expect purge "after apt-get purge: '$(fact purged)'" [ "$(fact purged)" = "none none" ]
    expect purge-leaves-nothing "$(fact leftovers) paths left: $(head -n 5 "$out/leftovers.txt" | tr '\n' ' ')" \
        [ "$(fact leftovers)" = 0 ]
    expect purge-keeps-data "the data changed on apt-get purge: $(diff "$out/state-before.txt" "$out/state-purged.txt" | head -n 4 | tr '\n' ' ')" \
        cmp -s "$out/state-before.txt" "$out/state-purged.txt"
    expect purge-keeps-data-owner "the marq user is '$(fact user-after-purge)' after purge" \
        [ "$(fact user-after-purge)" = marq:/var/lib/marq ]
    expect data-nonempty "no venue data in the snapshot" grep -q ' /var/lib/marq/venue.txt ' "$out/state-before.txt"
    expect reinstall "after apt-get install: '$(fact reinstalled)'" \
        [ "$(fact reinstalled)" = "ii $version ii $version" ]
    expect reinstall-ready "marqd.service after the reinstall: $(fact marqd-reinstalled), $(fact enabled-reinstalled)" \
        [ "$(fact marqd-reinstalled) $(fact enabled-reinstalled)" = "active/running user=marq enabled" ]
    expect reinstall-exhibitd "marq-exhibitd.service after the reinstall: $(fact exhibitd-reinstalled)" \
        [ "$(fact exhibitd-reinstalled)" = "active/running user=marq" ]
    expect reinstall-keeps-data "data from before the removal missing after the reinstall: $(comm -23 "$out/state-before.txt" "$out/state-reinstalled.txt" | head -n 3 | tr '\n' ' ')" \
        [ -z "$(comm -23 "$out/state-before.txt" "$out/state-reinstalled.txt")" ]
    echo "    data: $(grep -c . "$out/state-before.txt") entries in /var/lib/marq"
}
