# marq images for the Raspberry Pi 5 on wrynose.
header:
  version: 12
  includes:
    - raspberrypi.yml

machine: raspberrypi5
