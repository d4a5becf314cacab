# shellcheck shell=bash
# The board's network link to the host (sourced by hil/run for scenarios
# that set network=link). The link lives in a network namespace made for
# one scenario run: a tap device there is the host's end, QEMU runs inside
# the namespace (hil/board/boot --net) and the board's virtio card is the
# other end. Nothing else is reachable from either side: host-side peers of a
# scenario run in the namespace too (in_link).
#   host  $link_host_addr on $link_tap      board  $link_board_addr on eth0
link_host_addr=10.213.0.1
link_board_addr=10.213.0.2
link_prefix=24
link_tap=hiltap0
link_netns=''
link_pids=()

# link_up NAME: creates the namespace marq-hil-NAME-PID with lo and the tap.
link_up() {
    link_netns=marq-hil-$1-$$
    ip netns add "$link_netns" || die "cannot create network namespace $link_netns (needs root)"
    ip -n "$link_netns" link set lo up
    ip -n "$link_netns" tuntap add dev "$link_tap" mode tap ||
        die "cannot create tap device $link_tap (is /dev/net/tun there?)"
    ip -n "$link_netns" addr add "$link_host_addr/$link_prefix" dev "$link_tap"
    ip -n "$link_netns" link set "$link_tap" up
}

# in_link CMD...: runs CMD inside the link's namespace.
in_link() { ip netns exec "$link_netns" "$@"; }

# link_spawn CMD...: starts CMD in the background inside the namespace;
# link_down stops it.
link_spawn() {
    in_link "$@" &
    link_pids+=($!)
}

# link_down: stops what link_spawn started (TERM, then KILL) and removes the
# namespace with its tap device.
link_down() {
    local pid
    [ -n "$link_netns" ] || return 0
    for pid in "${link_pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
    for pid in "${link_pids[@]}"; do
        for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 "$pid" 2>/dev/null || break; sleep 0.5; done
        kill -KILL "$pid" 2>/dev/null || true
        wait "$pid" 2>/dev/null || true
    done
    link_pids=()
    ip netns del "$link_netns" 2>/dev/null || true
    link_netns=''
}

# The board's end, for guest(): brings eth0 up with the board's address and
# records "link-ping STATUS" (0 when the host's end answers).
guest_link_up() {
    cat <<SNIP
ip link set lo up
ip addr add $link_board_addr/$link_prefix dev eth0 && ip link set eth0 up
i=0; until ping -c 1 -W 1 $link_host_addr >/dev/null 2>&1 || [ \$i -ge 20 ]; do i=\$((i + 1)); done
ping -c 1 -W 2 $link_host_addr >/dev/null 2>&1; echo "link-ping \$?" >>"\$HIL_OUT/facts.txt"
SNIP
}
