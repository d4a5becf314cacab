# The emulated board of hil/ (QEMU -M virt, docs/hil.md). Its "hardware" is
# the virtual drivers the board's initramfs loads:
#  - camera: vivid instance 0, HDMI input (hil/board/modules), /dev/video0
#  - display: virtio-gpu (-device virtio-gpu-pci), 1280x800, card0
#  - GPIO: a gpio-sim bank the scenario makes through configfs with the label
#    'marq-exhibits' and 8 lines (hil/scenarios/gpio-*.sh). The harness plays
#    the switches by writing sim_gpioN/pull and reads the outputs from
#    sim_gpioN/value. Inputs keep bias as-is: gpio-sim turns a requested
#    bias into its pull, which would override the harness. The five outputs
#    cover both safe states on both polarities (safe is logical: an
#    active-low line is safe-inactive at a high pin), so hil's gpio-safe
#    catches a safe level driven with the wrong sign or polarity.
#  - keys and touch: uinput devices made by hil/probes/uinputprobe.c.
board: emulated-qemu
description: QEMU virt (cortex-a72) with vivid, virtio-gpu, gpio-sim and uinput
camera:
  source: v4l2
  device: /dev/video0
  width: 640
  height: 480
  fps: 30
  sensor: vivid-000-vid-cap (HDMI input, loop video)
display:
  device: /dev/dri/card0
  connector: Virtual-1
  width: 1280
  height: 800
calibration: /etc/marq/calibration/emulated-qemu.yaml
gpio:
  chip: marq-exhibits
  lines:
    exhibit1_switch:
      offset: 0
      direction: input
      # A staff key switch to ground with a pull-up: closed (on) reads low.
      active_low: true
      # 50 ms, not the 20 ms of the Pi boards: under TCG the guest's shell
      # writes one sim_gpio0/pull every 10-20 ms, so a played bounce has
      # gaps a real contact's bounce does not.
      debounce_ms: 50
      pin: sim line 0 (sim_gpio0)
      description: staff switch of exhibit 1 (on = exhibit in the game)
    exhibit2_switch:
      offset: 1
      direction: input
      active_low: true
      debounce_ms: 50
      pin: sim line 1 (sim_gpio1)
      description: staff switch of exhibit 2
    exhibit1_mode:
      offset: 4
      direction: output
      safe: inactive
      pin: sim line 4 (sim_gpio4)
      description: puts hands-on exhibit 1 into its free (game) mode; released = low = normal mode
    exhibit2_mode:
      offset: 5
      direction: output
      safe: inactive
      pin: sim line 5 (sim_gpio5)
      description: free-mode relay of exhibit 2
    status_lamp:
      offset: 6
      direction: output
      # The lamp driver sinks the lamp's current: lit when the pin is low.
      active_low: true
      safe: inactive
      pin: sim line 6 (sim_gpio6)
      description: lamp lit while marq-exhibitd runs; released = high = dark
    exhibit1_mute:
      offset: 2
      direction: output
      safe: active
      pin: sim line 2 (sim_gpio2)
      description: MUTE input of exhibit 1's amplifier (high = muted); muted while nothing drives it
    exhibit2_mute:
      offset: 3
      direction: output
      # An amplifier whose mute input is active-low (low = muted).
      active_low: true
      safe: active
      pin: sim line 3 (sim_gpio3)
      description: mute input of exhibit 2's amplifier (low = muted); muted while nothing drives it
input:
  keys_device: marq-hil-keys
  touch_device: marq-hil-touch
  # Thesis 7.5.2: left soft key cancels, right soft key confirms.
  soft_keys: {left: KEY_F1, right: KEY_F2}
  keys:
    KEY_UP: up
    KEY_DOWN: down
    KEY_LEFT: left
    KEY_RIGHT: right
    KEY_ENTER: select
    KEY_HOME: home
    KEY_0: digit0
    KEY_1: digit1
    KEY_2: digit2
    KEY_3: digit3
    KEY_4: digit4
    KEY_5: digit5
    KEY_6: digit6
    KEY_7: digit7
    KEY_8: digit8
    KEY_9: digit9
  touch: {width: 1280, height: 800, soft_key_bar: 0.1}
