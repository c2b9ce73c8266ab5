#!/bin/bash
# SPDX-License-Identifier: MIT
# fabmark-hil-rig.service in the hil_boot_devices guest: what a board's device
# tree and image would provide before fabmarkd starts. A gpio-sim chip labelled
# fabmark-hil with the named strobe and trigger lines (gpio-sim is made through
# configfs, so no udev rule can stand in), and vivid's HDMI loop set up for the
# IR cameras (feed-ir.sh plays the frames). The printed object's layout is the
# one the frames were rendered with, copied in from the host.
set -euo pipefail
sim=/sys/kernel/config/gpio-sim/fabmark
mkdir "$sim" "$sim/bank0" "$sim/bank0/line0" "$sim/bank0/line1"
echo 4 >"$sim/bank0/num_lines"
echo fabmark-hil >"$sim/bank0/label"
echo ir-strobe >"$sim/bank0/line0/name"
echo cam-trigger >"$sim/bank0/line1/name"
echo 1 >"$sim/live"

# vivid's HDMI loop for IR-left (instance 000) and IR-right (001): both ends at
# 640x480p59.94 (the first of the CEA-861 timings vivid lists; the loop needs
# equal sizes and formats), the loop on, no on-screen text over the frames.
node() {  # vivid instance $1, node kind $2 (vid-cap, vid-out): /dev/videoN
  local d
  for d in /sys/class/video4linux/video*; do
    if [ "$(cat "$d/name")" = "vivid-$1-$2" ]; then echo "/dev/${d##*/}"; return 0; fi
  done
  echo "rig-setup: no vivid-$1-$2 node" >&2
  return 1
}
for inst in 000 001; do
  cap=$(node "$inst" vid-cap)
  out=$(node "$inst" vid-out)
  v4l2-ctl -d "$cap" --set-dv-bt-timings index=0
  v4l2-ctl -d "$out" --set-dv-bt-timings index=0
  v4l2-ctl -d "$cap" -c loop_video=1,osd_text_mode=2
  echo "rig-setup: $cap <- $out: $(v4l2-ctl -d "$cap" --get-dv-timings | grep -m1 'Active width' | tr -s ' ') x" \
    "$(v4l2-ctl -d "$cap" --get-dv-timings | grep -m1 'Active height' | tr -s ' ')"
done
