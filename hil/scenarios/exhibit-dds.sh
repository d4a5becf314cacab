# exhibit-dds: marq-exhibitd on the board keeps the museum's game state on
# marq-stated on the host, over the board's network link with DDS Security
# (as in dds-peer). Staff switches are gpio-sim lines bounced through
# sim_gpioN/pull; the game master is a client on the host.
#  - a bounced switch-on puts exhibit 'enigma' into the state server's game,
#    as seen by a second client on the board; a switch-off takes 'morse' out
#    and its hotspot reports 'closed';
#  - the host client commands enigma's mode (in the exhibits group) and the
#    controller drives exhibit2_mode, read back in sim_gpio5/value;
#  - after power-off the host client reads the final game from the server.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marq-exhibitd on the board with the game state on marq-stated on the host: switches -> server, host command -> output"
timeout=300
network=link

# shellcheck source-path=SCRIPTDIR source=../lib/board-io.sh
. "$hil_dir/lib/board-io.sh"

marq_host() { printf '%s\n' "$build_host/firmware/app/marq"; }

prepare() {
    local marq
    marq=$(marq_host)
    "$marq" state provision "$1/venue" server exhibit board-client master
    rm -f "$1/venue/identity_ca.key"
    { link_dds_section 19 "$link_host_addr, $link_board_addr" server "$1/venue"
      cat <<CONF
state:
  directory: $1/server-state
  initial: world.xml
log_level: info
CONF
    } >"$1/server.yaml"
    echo '<Game/>' >"$1/world.xml"
    link_dds_section 19 "$link_host_addr, $link_board_addr" master "$1/venue" >"$1/master.yaml"
    link_dds_section 19 "$link_host_addr" board-client /share/venue >"$1/board-client.yaml"
    { exhibit_config "$1"
      cat <<'CONF'
state:
  enabled: true
  device: hall2-exhibit
  group: exhibits
CONF
      link_dds_section 19 "$link_host_addr" exhibit /share/venue
    } >"$1/exhibitd.yaml"
}

# The server, and the game master: once the board says enigma is in the
# game (out/enigma-on), it commands enigma's mode in the exhibits group.
host_start() {
    local share=$1 marq
    marq=$(marq_host)
    link_state_server "$share" "$share/master.yaml" /Game
    link_spawn bash -c '
        for i in $(seq 1 600); do [ -f "$1/out/enigma-on" ] && break; sleep 0.5; done
        [ -f "$1/out/enigma-on" ] || exit 1
        "$2" state --config "$1/master.yaml" --group exhibits --timeout 20000 \
            set "/Game/Exhibits/Exhibit[@id='\''enigma'\'']/@mode" free >"$1/../master.log" 2>&1' \
        master "$share" "$marq"
}

guest() {
    guest_link_up
    guest_gpio_bank
    guest_exhibit_switches
    cat <<'EOF2'
S="marq state --config /share/board-client.yaml --timeout 30000"
# A second client on the board: the exhibit element as the server has it.
on_server() {  # XPATH present|absent: wait up to 60 s
    i=0
    while [ $i -lt 120 ]; do
        if $S get "$1" >/dev/null 2>&1; then [ "$2" = present ] && return 0
        else [ "$2" = absent ] && return 0; fi
        sleep 0.5; i=$((i + 1))
    done
    return 1
}
marq-exhibitd --config /share/exhibitd.yaml 2>"$HIL_OUT/exhibitd.log" &
d=$!
on_server "/Game/Exhibits/Exhibit[@id='morse']" present; f start $?

bounce 1 pull-down
on_server "/Game/Exhibits/Exhibit[@id='enigma']" present; f enigma-appears $?
$S get "/Game/Hotspots/Hotspot[@id='enigma']/@state" >"$HIL_OUT/enigma-hotspot.txt" 2>&1
touch "$HIL_OUT/enigma-on"
bounce 0 pull-up
on_server "/Game/Exhibits/Exhibit[@id='morse']" absent; f morse-disappears $?
$S get "/Game/Hotspots/Hotspot[@id='morse']/@state" >"$HIL_OUT/morse-hotspot.txt" 2>&1

i=0; while [ "$(cat "$sim/sim_gpio5/value")" != 1 ] && [ $i -lt 600 ]; do sleep 0.1; i=$((i + 1)); done
f enigma-output "$(cat "$sim/sim_gpio5/value")"
kill -TERM $d; wait $d; f term-exit $?
echo 0 >"$g/live"
EOF2
}

check() {
    local marq got
    marq=$(marq_host)
    expect link "the board could not ping the host's end of the link" [ "$(fact link-ping)" = 0 ]
    expect started "morse never reached the state server (see $out/exhibitd.log)" [ "$(fact start)" = 0 ]
    expect switch-on-on-server "a bounced switch-on did not put enigma into the server's game" \
        [ "$(fact enigma-appears)" = 0 ]
    expect hotspot-free "enigma's hotspot on the server: $(cat "$out/enigma-hotspot.txt" 2>/dev/null)" \
        [ "$(cat "$out/enigma-hotspot.txt" 2>/dev/null)" = free ]
    expect switch-off-on-server "a bounced switch-off did not take morse out of the server's game" \
        [ "$(fact morse-disappears)" = 0 ]
    expect hotspot-closed "morse's hotspot on the server: $(cat "$out/morse-hotspot.txt" 2>/dev/null)" \
        [ "$(cat "$out/morse-hotspot.txt" 2>/dev/null)" = closed ]
    expect command-drives-output "sim_gpio5/value was $(fact enigma-output) after the host's command ($(cat "$out/../../master.log" 2>/dev/null | head -c 200))" \
        [ "$(fact enigma-output)" = 1 ]
    # The output's level after SIGTERM is gpio-safe's check: the pull-down
    # here is the safe level, so reading it could not fail.
    expect term-exit "marq-exhibitd exited $(fact term-exit) on SIGTERM" [ "$(fact term-exit)" = 0 ]
    got=$(in_link "$marq" state --config "$out/../master.yaml" get "/Game/Exhibits/Exhibit[@id='enigma']/@mode" 2>&1)
    expect server-keeps-mode "after power-off the server has enigma's mode '$got'" [ "$got" = free ]
    grep -hE 'exhibit (morse|enigma)|output |game state' "$out/exhibitd.log" 2>/dev/null | sed 's/^/    /' | head -12
}
