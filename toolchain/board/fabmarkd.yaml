%YAML:1.0
---
# The board profile's appliance (/etc/fabmark/fabmarkd.yaml): the calibrated rig
# and the printed object's layout, the closed-loop compensation, the control page
# for a phone on the same network, and which core runs which thread.
rig: /etc/fabmark/rig.yaml         # written by `fabmark calibrate rig` (README.md in this folder)
layout: /etc/fabmark/layout.yaml   # the printed object's (`fabmark place` / `fabmark layout`)
rate_hz: 60
compensation: true
texture: brick
# Four cores: the capture thread (IR pairs in, the strobe) on CPU 2 and the
# processing thread (registration, the compensation, page flips) on CPU 3, each
# alone at SCHED_FIFO; everything else (the control page's threads, the journal,
# the kernel's housekeeping) stays on CPUs 0 and 1 by the unit's CPUAffinity=
# (fabmarkd-board.conf beside this file).
capture_cpu: 2
process_cpu: 3
capture_priority: 60
process_priority: 55
hold_pose_s: 0.5
control_page: true
control_address: 0.0.0.0           # a token is made at first start and printed once (journalctl -u fabmarkd)
control_port: 8080
