%YAML:1.0
---
# The emulated rig of hil_boot_devices (/etc/fabmark/rig.yaml in the guest): three
# vivid instances as IR-left, IR-right and RGB camera, a gpio-sim chip as strobe
# and trigger (made by fabmark-hil-rig.service, label fabmark-hil), vkms as the
# projector at its preferred 1024x768. The calibration blocks are a plausible
# rig at 640x480 (f = 800 px, 120 mm baseline), not a calibration. The IR cameras
# show what the virtual rig rendered with these very blocks (fabmark sim render
# --raw on the host): vivid's HDMI output loops it to its HDMI input at 640x480p60
# (feed-ir.sh). The RGB camera shows vivid's test pattern; the cross-hair
# projection does not open it.
# vivid's instances all sit on one platform device, so their /dev/v4l/by-path
# links collide (udev keeps one); the cameras are named by card + bus_info.
fabmark_rig_version: 2
ir_left:
   image_size: [ 640, 480 ]
   camera_matrix: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 800., 0., 319.5, 0., 800., 239.5, 0., 0., 1. ] }
   distortion_coefficients: !!opencv-matrix { rows: 1, cols: 5, dt: d, data: [ 0., 0., 0., 0., 0. ] }
   R: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ] }
   T: !!opencv-matrix { rows: 3, cols: 1, dt: d, data: [ 0., 0., 0. ] }
ir_right:
   image_size: [ 640, 480 ]
   camera_matrix: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 800., 0., 319.5, 0., 800., 239.5, 0., 0., 1. ] }
   distortion_coefficients: !!opencv-matrix { rows: 1, cols: 5, dt: d, data: [ 0., 0., 0., 0., 0. ] }
   R: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ] }
   T: !!opencv-matrix { rows: 3, cols: 1, dt: d, data: [ -120., 0., 0. ] }
   pose_calibrated: 1
rgb:
   image_size: [ 640, 480 ]
   camera_matrix: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 800., 0., 319.5, 0., 800., 239.5, 0., 0., 1. ] }
   distortion_coefficients: !!opencv-matrix { rows: 1, cols: 5, dt: d, data: [ 0., 0., 0., 0., 0. ] }
   R: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ] }
   T: !!opencv-matrix { rows: 3, cols: 1, dt: d, data: [ -60., 0., 0. ] }
   pose_calibrated: 1
projector:
   model: coaxial
   image_size: [ 1024, 768 ]
   camera_matrix: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 1280., 0., 511.5, 0., 1280., 383.5, 0., 0., 1. ] }
devices:
   ir_left: { card: vivid, bus_info: "platform:vivid-000", format: GREY, width: 640, height: 480, interval_s: 0.0167, buffers: 4 }
   ir_right: { card: vivid, bus_info: "platform:vivid-001", format: GREY, width: 640, height: 480, interval_s: 0.0167, buffers: 4 }
   rgb: { card: vivid, bus_info: "platform:vivid-002", format: YUYV, width: 640, height: 480, interval_s: 0.04, buffers: 4 }
   strobe: { chip: fabmark-hil, line: ir-strobe, trigger_line: cam-trigger, trigger_mode: external, width_ms: 2.0, delay_ms: 0.5 }
   projector: { card: /dev/dri/card0, width: 0, height: 0, buffers: 2 }
