# meta-raspberrypi on wrynose: its branches support their own release only.
header:
  version: 12
  includes:
    - common.yml

repos:
  meta-raspberrypi:
    url: https://git.yoctoproject.org/meta-raspberrypi
    # branch wrynose
    refspec: f62c67921474370829d24a4fa01ef88543f3906b
    layers:
      .:

local_conf_header:
  raspberrypi: |
    # The Wi-Fi and Bluetooth firmware of the Pi 4 and 5.
    LICENSE_FLAGS_ACCEPTED += "synaptics-killswitch"
