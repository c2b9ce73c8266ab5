%YAML:1.0
---
# fabmarkd configuration (see app/cli/fabmarkd.cpp for every key)
rig: virtual
object: cone
appearance: naive
rate_hz: 60
seed: 1
