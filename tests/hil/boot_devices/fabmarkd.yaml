%YAML:1.0
---
# fabmarkd's configuration in the hil_boot_devices guest: the devices rig above
# and the layout fabmark-hil-rig.service writes before fabmarkd starts. 10 Hz for
# the emulated CPU (see tests/hil/hil_boot.yaml).
rig: /etc/fabmark/rig.yaml
layout: /var/lib/fabmark/layout.yaml
rate_hz: 10
