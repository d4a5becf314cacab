# marq images for the emulated arm64 board on scarthgap.
header:
  version: 12
  includes:
    - common.yml

machine: qemuarm64
