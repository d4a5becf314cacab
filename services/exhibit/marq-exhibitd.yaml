# marq-exhibitd on a Raspberry Pi 4 exhibit controller (docs/exhibit.md).
board: /usr/share/marq/boards/raspberry-pi-4.yaml
# state_directory: default $STATE_DIRECTORY (/var/lib/marq-exhibit from the unit)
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
