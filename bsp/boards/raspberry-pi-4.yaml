# Raspberry Pi 4 Model B as an exhibit controller / kiosk.
#
# Where the numbers come from:
#  - GPIO: the BCM2711's bank on the 40-pin header, chip label
#    'pinctrl-bcm2711' (gpiochip0). Lines are named, not numbered: the kernel
#    device tree (arch/arm/boot/dts/bcm2711-rpi-4-b.dts, gpio-line-names)
#    calls header GPIOs "GPIO5", "GPIO17", ... so the names survive chip
#    renumbering. Header pins from the Raspberry Pi documentation, "GPIO and
#    the 40-pin header" (BCM numbering; pin 11 = GPIO17, 13 = GPIO27,
#    15 = GPIO22, 16 = GPIO23, 18 = GPIO24, 22 = GPIO25).
#  - The pins avoid the header's I2C (2, 3), SPI0 (7-11), UART (14, 15) and
#    PCM/I2S (18-21) functions, and the ID EEPROM pins (0, 1).
#  - Released outputs: the bcm2835/2711 pinctrl driver returns a freed GPIO
#    to input, so the relay board's own pull-down (or the BCM2711's default
#    pull-down on GPIO22-24) holds the released level: the safe state
#    (exhibit1_mute, safe when high: its amplifier's pull-up).
#  - Handheld buttons are wired through the kernel's gpio-keys driver
#    (config.txt: dtoverlay=gpio-key,gpio=5,keycode=59,label=SOFT_LEFT and
#    gpio=6,keycode=60 for F1/F2, gpio=13,keycode=28 for Enter) so they
#    reach the key map as evdev keys, debounced by gpio-keys.
#  - camera: Camera Module 3 (IMX708) on CAM/DISP via libcamera; display: the
#    Raspberry Pi Touch Display (800x480, DSI-1, ft5x06 touch, MT protocol B).
#    On Raspberry Pi OS with vc4-kms-v3d, card0 is v3d (render only) and
#    card1 the display controller.
board: raspberry-pi-4
description: Raspberry Pi 4 Model B, Camera Module 3, Touch Display 7"
camera:
  source: libcamera
  width: 1280
  height: 720
  fps: 30
  sensor: imx708 (Camera Module 3)
display:
  device: /dev/dri/card1
  connector: DSI-1
  width: 800
  height: 480
calibration: /etc/marq/calibration/raspberry-pi-4-imx708.yaml
gpio:
  lines:
    exhibit1_switch:
      line: GPIO17
      direction: input
      active_low: true
      bias: pull-up
      debounce_ms: 20
      pin: header pin 11 (GPIO17), switch to GND on pin 9
      description: staff switch of exhibit 1
    exhibit2_switch:
      line: GPIO27
      direction: input
      active_low: true
      bias: pull-up
      debounce_ms: 20
      pin: header pin 13 (GPIO27), switch to GND on pin 14
      description: staff switch of exhibit 2
    exhibit1_mode:
      line: GPIO22
      direction: output
      safe: inactive
      pin: header pin 15 (GPIO22), relay driver input
      description: free-mode relay of hands-on exhibit 1
    exhibit2_mode:
      line: GPIO23
      direction: output
      safe: inactive
      pin: header pin 16 (GPIO23), relay driver input
      description: free-mode relay of hands-on exhibit 2
    status_lamp:
      line: GPIO24
      direction: output
      safe: inactive
      pin: header pin 18 (GPIO24), lamp driver input
      description: lit while the exhibit controller runs
    exhibit1_mute:
      line: GPIO25
      direction: output
      # Safe is muted, the active level: the amplifier's 10k pull-up to 3.3 V
      # outweighs the BCM2711's default pull-down on GPIO25 (about 50k), so a
      # released pin reads high.
      safe: active
      pin: header pin 22 (GPIO25), amplifier MUTE input (high = muted) with a 10k pull-up
      description: mutes hands-on exhibit 1's sound; silent while nothing drives it
input:
  keys_device: gpio_keys
  touch_device: generic ft5x06
  soft_keys: {left: KEY_F1, right: KEY_F2}
  keys:
    KEY_ENTER: select
    KEY_UP: up
    KEY_DOWN: down
    KEY_LEFT: left
    KEY_RIGHT: right
  touch: {width: 800, height: 480, soft_key_bar: 0.12}
