# Raspberry Pi 5 as a handheld / kiosk.
#
# Where the numbers come from:
#  - GPIO: the header GPIOs are on the RP1 I/O controller, chip label
#    'pinctrl-rp1'. Its gpiochip number changed between kernels (gpiochip4
#    on early Raspberry Pi OS 6.1 kernels, gpiochip0 from 6.6), so lines are
#    given by name: arch/arm64/boot/dts/broadcom/bcm2712-rpi-5-b.dts names
#    RP1 lines 2-27 "GPIO2".."GPIO27" (gpio-line-names). Header pins as on
#    the Pi 4 (the 40-pin header is unchanged): pin 11 = GPIO17, 13 = GPIO27,
#    15 = GPIO22, 16 = GPIO23.
#  - Handheld buttons (thesis 7.5.2: cursor cross, two soft keys, 0-9) go
#    through gpio-keys as on the Pi 4; the Pi 5's own power button is
#    KEY_POWER on 'pwr_button' and is left to the system.
#  - camera: Camera Module 3 on CAM/DISP 0 (PiSP pipeline: needs the
#    Raspberry Pi libcamera fork, docs/dependencies); display: Touch
#    Display 2 (720x1280 portrait panel, DSI-2 on CAM/DISP 1). card numbers
#    as reported by Raspberry Pi OS: card1 = the display (vc4 on bcm2712).
board: raspberry-pi-5
description: Raspberry Pi 5, Camera Module 3, Touch Display 2
camera:
  source: libcamera
  width: 1536
  height: 864
  fps: 30
  sensor: imx708 (Camera Module 3)
display:
  device: /dev/dri/card1
  connector: DSI-2
  width: 720
  height: 1280
calibration: /etc/marq/calibration/raspberry-pi-5-imx708.yaml
gpio:
  chip: pinctrl-rp1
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
      pin: header pin 15 (GPIO22), relay driver input with a 10k pull-down
      description: free-mode relay of hands-on exhibit 1
    exhibit2_mode:
      line: GPIO23
      direction: output
      safe: inactive
      pin: header pin 16 (GPIO23), relay driver input with a 10k pull-down
      description: free-mode relay of hands-on exhibit 2
input:
  keys_device: gpio_keys
  touch_device: Goodix Capacitive TouchScreen
  soft_keys: {left: KEY_F1, right: KEY_F2}
  keys:
    KEY_ENTER: select
    KEY_UP: up
    KEY_DOWN: down
    KEY_LEFT: left
    KEY_RIGHT: right
    KEY_HOME: home
  touch: {width: 720, height: 1280, soft_key_bar: 0.08}
