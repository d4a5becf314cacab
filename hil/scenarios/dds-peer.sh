# dds-peer: the board's shared-state client reaches marq-stated on the host
# over the board's network link (a virtio card on a tap device in a network
# namespace made for the run), with DDS Security on and unicast discovery,
# as a museum network needs. The venue CA, the server's, the board's and a
# host client's identities are provisioned fresh for the run.
#  - the board, joining late, reads what the server loaded at start;
#  - the board adds its element and wins a conditional update (the lock);
#  - an asynchronous watch on the board fires when a host client changes
#    the watched attribute;
#  - after power-off, a host client finds the board's changes on the server;
#  - a board client with a certificate from another CA is refused.
# shellcheck shell=bash disable=SC2034,SC2154 # sourced by hil/run
description="marq state on the board <-> marq-stated on the host over a virtual network link, DDS Security on"
timeout=240
network=link

marq_host() { printf '%s\n' "$build_host/firmware/app/marq"; }

prepare() {
    local marq
    marq=$(marq_host)
    "$marq" state provision "$1/venue" server board host
    # A second venue: its board certificate must be refused by this server.
    "$marq" state provision "$1/rogue" board
    rm -f "$1/venue/identity_ca.key" "$1/rogue/identity_ca.key"
    link_dds_section 17 "$link_host_addr, $link_board_addr" server "$1/venue" "$link_tap" >"$1/server.yaml"
    cat >>"$1/server.yaml" <<CONF
state:
  directory: $1/server-state
  initial: world.xml
log_level: info
CONF
    cat >"$1/world.xml" <<'XML'
<World><Greeting from="host"/><Lock owner="none"/><Signal n="0"/></World>
XML
    link_dds_section 17 "$link_host_addr, $link_board_addr" host "$1/venue" "$link_tap" >"$1/host-client.yaml"
    link_dds_section 17 "$link_host_addr" board /share/venue eth0 >"$1/board.yaml"
    link_dds_section 17 "$link_host_addr" board /share/rogue eth0 >"$1/rogue.yaml"
}

# The host's peers: the server, and a host client that changes Signal once
# the board's watch is registered (the board writes out/watching).
host_start() {
    local share=$1 marq
    marq=$(marq_host)
    link_state_server "$share" "$share/host-client.yaml" /World/Greeting/@from
    link_spawn bash -c '
        for i in $(seq 1 600); do [ -f "$1/out/watching" ] && break; sleep 0.5; done
        [ -f "$1/out/watching" ] || exit 1
        "$2" state --config "$1/host-client.yaml" --timeout 20000 set /World/Signal/@n 7 \
            >"$1/../signal.log" 2>&1' signal "$share" "$marq"
}

guest() {
    guest_link_up
    cat <<'EOF2'
f() { echo "$*" >>"$HIL_OUT/facts.txt"; }
S="marq state --config /share/board.yaml --timeout 60000"
t0=$(cut -d' ' -f1 /proc/uptime)
v=$($S get /World/Greeting/@from 2>"$HIL_OUT/get.err"); f late-joiner $? "$v"
f first-reply-s "$t0 $(cut -d' ' -f1 /proc/uptime)"
$S add /World '<Device id="board" arch="aarch64"/>' 2>"$HIL_OUT/add.err"; f add $?
$S set /World/Lock/@owner board --expect none 2>"$HIL_OUT/lock.err"; f lock $?
$S set /World/Lock/@owner board2 --expect none 2>"$HIL_OUT/lock2.err"; f lock-again $?
$S watch /World/Signal/@n --count 1 >"$HIL_OUT/watch.txt" 2>"$HIL_OUT/watch.err" &
w=$!
i=0; until grep -qs '^watching' "$HIL_OUT/watch.err" || [ $i -ge 600 ]; do sleep 0.1; i=$((i + 1)); done
touch "$HIL_OUT/watching"
i=0; while kill -0 $w 2>/dev/null && [ $i -lt 600 ]; do sleep 0.1; i=$((i + 1)); done
kill $w 2>/dev/null; wait $w; f watch $? "$(head -1 "$HIL_OUT/watch.txt")"
marq state --config /share/rogue.yaml --timeout 15000 get /World/Greeting/@from \
    >"$HIL_OUT/rogue.txt" 2>"$HIL_OUT/rogue.err"; f rogue $?
EOF2
}

check() {
    local marq dev
    marq=$(marq_host)
    expect link "the board could not ping the host's end of the link" [ "$(fact link-ping)" = 0 ]
    expect late-joiner "the board read '$(fact late-joiner)' (wanted '0 host': see $out/get.err)" \
        [ "$(fact late-joiner)" = "0 host" ]
    expect add "adding the board's element failed (status $(fact add); $out/add.err)" [ "$(fact add)" = 0 ]
    expect lock "the conditional update failed (status $(fact lock); $out/lock.err)" [ "$(fact lock)" = 0 ]
    expect lock-held "a second conditional update on the held lock did not fail (status $(fact lock-again))" \
        [ "$(fact lock-again)" = 1 ]
    expect async-watch "the watch on the board printed '$(fact watch)' (wanted '0 7'; $out/watch.err)" \
        [ "$(fact watch)" = "0 7" ]
    dev=$(in_link "$marq" state --config "$out/../host-client.yaml" get "/World/Device[@id='board']/@arch" 2>&1)
    expect server-sees-board "the server has no board element (host client read '$dev')" [ "$dev" = aarch64 ]
    dev=$(in_link "$marq" state --config "$out/../host-client.yaml" get /World/Lock/@owner 2>&1)
    expect server-sees-lock "the lock's owner on the server is '$dev', not board" [ "$dev" = board ]
    expect rogue-refused "a board with another venue's certificate got an answer (status $(fact rogue))" \
        [ "$(fact rogue)" = 1 ]
    expect rogue-reason "the server's log does not show the rogue certificate refused" \
        grep -qs 'Certificate not valid.*subject: /CN=board' "$out/../../server.log"
    read -r a b <<<"$(fact first-reply-s)"
    echo "    first secure reply on the board after $(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.1f", b - a }') s"
}
