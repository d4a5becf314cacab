# marq-exhibitd on a Raspberry Pi 4 exhibit controller (docs/exhibit.md).
board: /usr/share/marq/boards/raspberry-pi-4.yaml
# state_directory: default $STATE_DIRECTORY (/var/lib/marq/exhibit from the unit)
status_lamp: status_lamp
exhibits:
  morse:
    name: Morse station
    switch: exhibit1_switch
    mode_output: exhibit1_mode
    active_modes: [free, input]
  enigma:
    name: Enigma in the virtual showcase
    switch: exhibit2_switch
    mode_output: exhibit2_mode
# The museum's state server (docs/exhibit.md "On the state server"); without
# it the controller keeps the game state in its own store.
# state:
#   enabled: true
#   device: hall2-exhibit     # session name on the server
#   group: exhibits           # the game's exhibit commands are made in this group
# dds:                        # as in marq-stated.yaml
#   domain: 0
#   peers: [10.0.0.1]
#   security:
#     identity_ca: /etc/marq/security/identity_ca.pem
#     certificate: /etc/marq/security/hall2-exhibit.pem
#     private_key: /etc/marq/security/hall2-exhibit.key
#     permissions_ca: /etc/marq/security/permissions_ca.pem
#     governance: /etc/marq/security/governance.p7s
#     permissions: /etc/marq/security/hall2-exhibit.permissions.p7s
