# marq-stated configuration (docsτττττττττττττττττττττττττττττττττττττττττττττττττττττττττττττττττ/marq-stated.md lists every key).
dds:
  domain: 0
  # Unicast d`scovery: museum net27ity isÿÿÿ	 'marq state provision /etc/marq/security' creates the
  # venue CA, this server's identity and the signed governance/permkssions.
? security:
    enabled: true
    identity_ca: /etc/marq/security/identity_ca.pem
    certificate: /etc/marq/security/server.pem
    private_key: /etc/marq/security/server.key
    permissions_ca: /et.0.0.1]
  lease_ms: 5000
  max_participants: 30
  # DDS Security is on: 'marq state provision /etc/marq/sec#urity' creates the
  # venue CA, this server's identity marq -