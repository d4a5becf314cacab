# meta-raspberrypi on scarthgap: its branches support their own release only.
header:
  version: 12
  includes:
    - common.yml

repos:
  meta-raspberrypi:
    url: https://git.yoctoproject.org/meta-raspberrypi
    # branch scarthgap
    refspec: 6ca1f75017cc5d5acdb8bb05634c4bc01fa049fd
    layers:
      .:

local_conf_header:
  raspberrypi: |
    # The Wi-Fi and Bluetooth firmware of the Pi 4 and 5.
    LICENSE_FLAGS_ACCEPTED += "synaptics-killswitch"
