#!/bin/bash
# SPDX-License-Identifier: MIT
# fabmark-hil-feed.service in the hil_boot_devices guest: the IR pair the virtual
# rig rendered (fabmark sim render --raw, on the host) played into vivid's HDMI
# video outputs of instances 000 (IR-left) and 001 (IR-right), frame after frame;
# vivid loops each output to its own HDMI capture input, which fabmarkd streams
# from. rig-setup.sh set both ends to 640x480p59.94 and turned the loop on. A
# disconnect injected on IR-left unregisters its output node too: v4l2-ctl then
# fails, this script exits, and systemd starts it again once the node is back.
set -euo pipefail
node() {  # vivid instance $1, node kind $2 (vid-cap, vid-out): /dev/videoN
  local d
  for d in /sys/class/video4linux/video*; do
    if [ "$(cat "$d/name")" = "vivid-$1-$2" ]; then echo "/dev/${d##*/}"; return 0; fi
  done
  return 1
}
pids=()
for inst in 000 001; do
  out=$(node "$inst" vid-out) || { echo "feed-ir: no vivid-$inst-vid-out yet" >&2; exit 1; }
  # The format is the output queue's, which a restart after a disconnect resets.
  v4l2-ctl -d "$out" --set-fmt-video-out=width=640,height=480,pixelformat=GREY
  v4l2-ctl -d "$out" --stream-out-mmap=3 --stream-loop --stream-from="/var/lib/fabmark/ir-$inst.grey" &
  pids+=($!)
  echo "feed-ir: /var/lib/fabmark/ir-$inst.grey -> $out (pid $!)"
done
# One feeder gone (its node unplugged): end, so that systemd restarts both.
wait -n
kill "${pids[@]}" 2>/dev/null || true
exit 1
