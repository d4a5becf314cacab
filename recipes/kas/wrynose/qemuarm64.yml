# marq images for the emulated arm64 board on wrynose.
header:
  version: 12
  includes:
    - common.yml

machine: qemuarm64
