%YAML:1.0
---
# fabmarkd's configuration in the hil_boot guest (/etc/fabmark/fabmarkd.yaml).
# The virtual rig renders an IR pair in ~38 ms on the build machine's CPU; under
# qemu TCG it is many times slower, so 10 Hz keeps the loop (and with it the
# watchdog pings, which follow presented frames) ahead of its deadline.
# The virtual rig as `fabmark calibrate rig` measured it on the host (the hil_virtual_rig
# test writes it): the appliance estimates with it, the simulator renders its virtual: world.
rig: /etc/fabmark/rig.yaml
object: cone
appearance: naive
rate_hz: 10
seed: 1
