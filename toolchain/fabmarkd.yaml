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
# texture: brick        # rainbow | brick | giraffe | cheetah | checker | uniform,
#                       # or a picture mapped by the mesh's UVs: /etc/fabmark/photo.png
#                       # (.png/.jpg/.jpeg, or an .mtl/.obj whose material's map_Kd names it)
# specular: 0.2         # 0 (matte) to 1, lit by the projector
# viewer: [0, -400, 300] # where the person looking stands (mm, rig frame = the IR-left
#                       # camera's): the highlight is where they see it (default: at the projector)
# The control page, for a phone's browser: the texture, the highlight, compensation
# on or off, pictures uploaded, the frame rate, the pose and live views (README,
# "The control page"). Changing the look needs compensation: 1.
# control_page: true
# control_address: 0.0.0.0   # beyond loopback: a token is made at first start, printed once
# control_port: 8080
