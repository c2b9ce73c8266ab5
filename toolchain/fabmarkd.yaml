%YAML:1.0
---
# fabmarkd configuration (app/cli/fabmarkd.cpp lists every key; unknown keys are refused).
# rig: virtual runs the built-in virtual rig; a rig file with a `devices:` section
# (app/rig/README.md) runs on those devices and then needs `layout:`.
rig: virtual
object: cone
appearance: naive
rate_hz: 60
seed: 1
# On devices:
# rig: /etc/fabmark/rig.yaml
# layout: /etc/fabmark/layout.yaml
# hold_pose_s: 0.5
# What the projection shows: the closed-loop compensation (needs a rig file that
# `fabmark calibrate rig` wrote) with a texture on the object and a highlight.
# compensation: 1
# texture: brick        # rainbow | brick | giraffe | cheetah | checker | uniform
# specular: 0.2         # 0 (matte) to 1
