# marq-stated configuration (docs/marq-stated.md lists every key).
dds:
  domain: 0
  # Unicast discovery: museum networks filter multicast. List the server's and
  # every device's address (or a subnet's gateway-reachable hosts).
  peers: [127.0.0.1]
  lease_ms: 5000
  max_participants: 30
  # DDS Security is on: 'marq state provision /etc/marq/security' creates the
  # venue CA, this server's identity and the signed governance/permissions,
  # which grant each device its own partitions only. The server refuses to
  # start without this key; 'security: off' serves unauthenticated (for
  # development only, with a warning at every start).
  security:
    enabled: true
    identity_ca: /etc/marq/security/identity_ca.pem
    certificate: /etc/marq/security/server.pem
    private_key: /etc/marq/security/server.key
    permissions_ca: /etc/marq/security/permissions_ca.pem
    governance: /etc/marq/security/governance.p7s
    permissions: /etc/marq/security/server.permissions.p7s
state:
  directory: /var/lib/marq/state
  snapshot_every: 10000
  # Sessions idle this long are forgotten (exactly-once ends for them): keep
  # it above the longest time a device stays offline with requests queued.
  session_idle_s: 604800
log_level: notice
