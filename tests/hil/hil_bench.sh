#!/bin/sh
# SPDX-License-Identifier: MIT
# Bench test of `fabmark bench hil` on the emulated rig: two vivid cameras, a
# gpio-sim strobe with a trigger line, a vkms projector. Runs in the guest as
# /bin/test (busybox sh); fabmark comes in with its shared libraries (--with).
sim=/sys/kernel/config/gpio-sim/bench
mkdir $sim $sim/bank0 $sim/bank0/line0 $sim/bank0/line1 || { echo "HIL-FAIL bench (gpio-sim configfs)"; exit 1; }
echo 4 >$sim/bank0/num_lines
echo ir-strobe >$sim/bank0/line0/name
echo cam-trigger >$sim/bank0/line1/name
echo 1 >$sim/live
chip=$(cat $sim/bank0/chip_name)
cat >/tmp/rig.yaml <<RIG
%YAML:1.0
fabmark_rig_version: 2
# The rig file's reader wants at least one camera block; the bench measures only
# the devices, so a nominal IR-left at the cameras' size is enough.
ir_left:
  image_size: [ 640, 480 ]
  camera_matrix: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 800., 0., 319.5, 0., 800., 239.5, 0., 0., 1. ] }
  distortion_coefficients: !!opencv-matrix { rows: 1, cols: 5, dt: d, data: [ 0., 0., 0., 0., 0. ] }
  R: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ] }
  T: !!opencv-matrix { rows: 3, cols: 1, dt: d, data: [ 0., 0., 0. ] }
devices:
  ir_left: { path: /dev/video0, width: 640, height: 480, format: GREY, interval_s: 0.04, buffers: 4 }
  ir_right: { path: /dev/video2, width: 640, height: 480, format: GREY, interval_s: 0.04, buffers: 4 }
  strobe: { chip: $chip, line: ir-strobe, trigger_line: cam-trigger, trigger_mode: external, width_ms: 2.0, delay_ms: 0.5 }
  projector: { card: /dev/dri/card0, buffers: 2 }
RIG
/bin/fabmark bench hil /tmp/rig.yaml --frames 50 --png /tmp/bench.png >/tmp/bench.txt 2>&1
code=$?
sed 's/^/[hil] /' /tmp/bench.txt
fail=0
[ $code -eq 0 ] || { echo "[hil] FAIL fabmark bench hil exited $code"; fail=1; }
for row in "ir_left frame interval" "ir_right frame interval" "stereo exposure skew" "strobe rise - exposure start" \
  "page-flip interval" "exposure start to flip"; do
  # each row: name, count, mean, jitter, min, max; a count of at least 40 of the 50 frames
  n=$(grep "$row" /tmp/bench.txt | awk '{for (i = 1; i <= NF; i++) if ($i ~ /^[0-9]+$/) {print $i; exit}}')
  if [ -n "$n" ] && [ "$n" -ge 40 ]; then echo "[hil] ok   $row ($n samples)"; else echo "[hil] FAIL $row"; fail=1; fi
done
if [ -s /tmp/bench.png ]; then
  echo "[hil] ok   histograms written ($(wc -c </tmp/bench.png) bytes)"
  # The image goes to the console too; toolchain/hil/boot saves it as build/hil/bench/bench.png.
  echo "HIL-FILE-BEGIN bench.png"
  base64 /tmp/bench.png
  echo "HIL-FILE-END"
else
  echo "[hil] FAIL no histogram PNG"
  fail=1
fi
if [ $fail -eq 0 ]; then echo "HIL-PASS bench"; else echo "HIL-FAIL bench"; fi
exit $fail
