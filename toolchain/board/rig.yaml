%YAML:1.0
---
# The board profile's rig: a Raspberry Pi 5 class arm64 board (4 cores) with two
# monochrome global-shutter USB cameras behind IR-pass filters, a colour USB
# camera beside the projector, an 850 nm LED ring switched by a MOSFET on a GPIO
# line (the cameras' trigger on a second line), and the projector on HDMI.
# It is the file `fabmark calibrate rig --rig rig.yaml -o /etc/fabmark/rig.yaml`
# starts from: the devices alone (calibrate measures the camera blocks, the
# projector's model and the radiometry, and writes them beside this section).
#
# Names to check on your board (toolchain/board/README.md, "Finding your devices"):
#   cameras:   ls -l /dev/v4l/by-path/     (a USB port's path stays the camera's)
#   formats:   v4l2-ctl -d NODE --list-formats-ext
#   GPIO:      gpioinfo                    (the chip's label and the line names)
#   projector: modetest -c                 (connector names and modes)
fabmark_rig_version: 2
devices:
   # 1280x800 at 60 Hz: one IR pair per projector frame; 4 buffers each (one being
   # filled, one in the capture thread, two of slack for a late pass).
   ir_left:
      path: /dev/v4l/by-path/platform-xhci-hcd.0-usb-0:1:1.0-video-index0
      format: GREY
      width: 1280
      height: 800
      interval_s: 0.016667
      buffers: 4
      exposure_us: 1500          # inside the 2 ms strobe pulse below
      gain: 4
   ir_right:
      path: /dev/v4l/by-path/platform-xhci-hcd.1-usb-0:1:1.0-video-index0
      format: GREY
      width: 1280
      height: 800
      interval_s: 0.016667
      buffers: 4
      exposure_us: 1500
      gain: 4
   # The closed loop's colour camera: YUYV at 30 Hz is what USB 2 carries at 720p.
   rgb:
      path: /dev/v4l/by-path/platform-xhci-hcd.0-usb-0:2:1.0-video-index0
      format: YUYV
      width: 1280
      height: 720
      interval_s: 0.033333
      buffers: 4
   strobe:
      chip: pinctrl-rp1          # the Pi 5's GPIO header chip, by label
      line: GPIO17               # header pin 11: the LED driver's gate
      trigger_line: GPIO27       # header pin 13: both cameras' trigger input
      trigger_mode: external
      width_ms: 2.0
      delay_ms: 0.1
   # 1280x720 at 60 Hz: the compensation works on every projector pixel, and 0.92
   # Mpx at 60 Hz is what the processing core keeps up with (README, "Deploying to
   # a board", for the numbers); double buffering, atomic modesetting.
   projector:
      card: /dev/dri/card1
      connector: HDMI-A-1
      width: 1280
      height: 720
      refresh_hz: 60
      buffers: 2
