#!/bin/bash
# SPDX-License-Identifier: MIT
# fabmark-hil-rig.service in the hil_boot_devices guest: what a board's device
# tree and image would provide before fabmarkd starts. A gpio-sim chip labelled
# fabmark-hil with the named strobe and trigger lines (gpio-sim is made through
# configfs, so no udev rule can stand in), and the printed object's layout.
set -euo pipefail
sim=/sys/kernel/config/gpio-sim/fabmark
mkdir "$sim" "$sim/bank0" "$sim/bank0/line0" "$sim/bank0/line1"
echo 4 >"$sim/bank0/num_lines"
echo fabmark-hil >"$sim/bank0/label"
echo ir-strobe >"$sim/bank0/line0/name"
echo cam-trigger >"$sim/bank0/line1/name"
echo 1 >"$sim/live"
mkdir -p /var/lib/fabmark
/usr/local/bin/fabmark layout spread --object cone --markers 17 -o /var/lib/fabmark/layout.yaml
