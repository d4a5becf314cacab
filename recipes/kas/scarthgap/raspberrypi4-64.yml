# marq images for the Raspberry Pi 4 (64-bit) on scarthgap.
header:
  version: 12
  includes:
    - raspberrypi.yml

machine: raspberrypi4-64
