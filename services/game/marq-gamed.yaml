# marq-gamed configuration (docs/marq-gamed.md lists every key).
# Where the game's <Chart src> files are (staff edit them there with an
# SCXML editor; docs/hotspots.md).
charts: /etc/marq/hotspots
state:
  # session: museum-gamed   # session name prefix (default <hostname>-gamed), + -PID-RANDOM
  # Devices write their answers into the instances' inboxes in this
  # interest group: the server's watches see changes of their own group.
  group: game
  timeout_ms: 5000
  start_wait_ms: 30000
# As in marq-stated.yaml; the server's certificate needs a grant like a
# device's (marq state provision ... gamed).
dds:
  domain: 0
  peers: [127.0.0.1]
  security:
    enabled: true
    identity_ca: /etc/marq/security/identity_ca.pem
    certificate: /etc/marq/security/gamed.pem
    private_key: /etc/marq/security/gamed.key
    permissions_ca: /etc/marq/security/permissions_ca.pem
    governance: /etc/marq/security/governance.p7s
    permissions: /etc/marq/security/gamed.permissions.p7s
