%YAML:1.0
---
# fabmarkd's configuration in the hil_boot_devices guest: the devices rig above
# and the layout fabmark-hil-rig.service writes before fabmarkd starts. 10 Hz for
# the emulated CPU (see tests/hil/hil_boot.yaml).
rig: /etc/fabmark/rig.yaml
layout: /var/lib/fabmark/layout.yaml
rate_hz: 10
# What vkms scans out, read back through its writeback connector every 2 s, for
# the cross-hair check (hil_crosshairs); /run/fabmark is the unit's RuntimeDirectory.
scanout_copy: /run/fabmark/scanout.ppm
scanout_copy_period_s: 2
# The control page on loopback (no token there): hil_boot_devices.sh asks its API
# what the loop on the real drivers does.
control_page: true
control_port: 8080
