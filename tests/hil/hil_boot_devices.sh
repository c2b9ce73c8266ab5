#!/bin/bash
# SPDX-License-Identifier: MIT
# Boot to projection on devices under systemd (toolchain/hil/boot-systemd):
# fabmarkd.service runs the hardware rig of tests/hil/boot_devices/rig.yaml
# (vivid IR-left, IR-right and RGB cameras named by card + bus_info, the gpio-sim
# strobe and trigger, the vkms projector). The IR cameras show the pair the
# virtual rig rendered on the host at a known pose (hil_boot_frames), played into
# vivid's HDMI outputs and looped to the HDMI inputs fabmarkd streams from
# (feed-ir.sh). Checks:
#   - boot to READY on devices (READY comes once the first frame is on screen)
#   - active, not restarted, presenting frames across a watchdog interval
#   - tracking the object, and the cross-hairs where the markers are: what vkms
#     scanned out, read back through its writeback connector (fabmarkd's
#     scanout_copy), against the rendered pose (hil_crosshairs: mean <= 1 px)
#   - the control page's API on loopback: the status (IR pairs flowing), a
#     projector thumbnail, a look change refused with its reason (no
#     compensation stage on devices)
#   - vivid's error injection on IR-left mid-run: a buffer flagged
#     V4L2_BUF_FLAG_ERROR, a fatal streaming error (every later VIDIOC_DQBUF
#     fails with EIO) and a disconnect (ENODEV; the node comes back when the last
#     user closes it): after each the daemon is still active, was not restarted,
#     presents frames and tracks again; after the disconnect it holds the
#     re-registered node
#   - kill -9: restarted by systemd, projecting and tracking again, cross-hairs
#     on the markers
#   - kill -STOP: the watchdog fires, the unit is killed and restarted, and it
#     projects again
#   - systemctl stop (SIGTERM): exit 0
set -euo pipefail
hil_name=boot_devices
# shellcheck source=tests/hil/hil_systemd.sh
. /usr/local/libexec/fabmark-hil/hil_systemd.sh

# The set-up runs beside this driver: wait for it (fabmark layout takes seconds here).
end=$(deadline_in 120)
while before "$end" && [ "$(systemctl is-active fabmark-hil-rig.service || true)" = activating ]; do sleep 0.5; done
if [ "$(systemctl is-active fabmark-hil-rig.service || true)" = active ] && [ -s /var/lib/fabmark/layout.yaml ]; then
  ok "rig set-up: gpio-sim chip fabmark-hil, vivid's HDMI loops, layout of $(wc -c </var/lib/fabmark/layout.yaml) bytes"
else
  bad "fabmark-hil-rig.service: $(systemctl is-active fabmark-hil-rig.service || true)"
  journalctl -b -u fabmark-hil-rig.service --no-pager | tail -n 20 | sed 's/^/[hil] /'
fi

# 1. Boot to READY on the devices.
if ready=$(wait_active_since 0 0 240); then
  started=$(prop ExecMainStartTimestampMonotonic)
  ok "boot to READY on devices: $(secs "$ready") s after kernel start (TCG; fabmarkd's own start-up to its first frame on vkms $(secs $((ready - started))) s)"
else
  bad "$unit not active 240 s after boot: $(systemctl is-active "$unit" || true)"
  journalctl -b -u "$unit" --no-pager | tail -n 30 | sed 's/^/[hil] /'
  echo "HIL-FAIL $hil_name"
  exit 1
fi
journalctl -b -u "$unit" --no-pager -o cat | grep -m 3 '^fabmarkd' | sed 's/^/[hil] /' || true
if status=$(wait_projecting $((wd_s + 30))); then ok "projecting on vkms: $status"; else bad "no frames: $status"; fi

# "tracking on N markers" in STATUS= (sent each half watchdog interval): a pose
# from IR frames exposed since the last status. Prints the status; gives up after $1 s.
wait_tracking() {
  local end status=""
  end=$(deadline_in "$1")
  while before "$end"; do
    status=$(prop StatusText)
    if [[ $status == *"tracking on"* ]]; then
      echo "$status"
      return 0
    fi
    sleep 0.5
  done
  echo "${status:-no status}"
  return 1
}
# The cross-hairs in a scan-out copy written after this call (every 2 s), scored
# against the pose the frames were rendered at.
check_crosshairs() {
  local copy=/run/fabmark/scanout.ppm t0 end out
  t0=$(date +%s)
  end=$(deadline_in 30)
  while before "$end" && ! { [ -f "$copy" ] && [ "$(stat -c %Y "$copy")" -gt "$t0" ]; }; do sleep 0.5; done
  if [ ! -f "$copy" ] || [ "$(stat -c %Y "$copy")" -le "$t0" ]; then
    bad "$1: no scan-out copy written in 30 s"
    return
  fi
  if out=$(hil_crosshairs --rig /etc/fabmark/rig.yaml --layout /var/lib/fabmark/layout.yaml \
    --truth /var/lib/fabmark/truth.yaml --image "$copy" --max-mean-px 1); then
    ok "$1: $(tail -n 1 <<<"$out") (vkms writeback)"
  else
    bad "$1: $(tail -n 1 <<<"$out")"
  fi
  sed 's/^/[hil]   /' <<<"$out"
}
t0=$(now_us)
if status=$(wait_tracking 90); then
  ok "tracking the rendered pair through vivid's loop: $status ($(secs $(($(now_us) - t0))) s after projecting)"
  check_crosshairs "cross-hairs at the rendered pose"
else
  bad "not tracking 90 s after projecting: $status"
  journalctl -b -u fabmark-hil-feed.service --no-pager -o cat | tail -n 10 | sed 's/^/[hil] feeder: /'
fi

# 1b. The control page on the devices: its API on loopback (bash's /dev/tcp, the
# guest has no HTTP client) says what the loop on the real drivers does; a look
# change is refused with the reason, the hardware appliance running without the
# compensation stage. Prints the reply; fails if none came in 10 s.
http() {
  local method=$1 path=$2 body=${3:-}
  exec 7<>/dev/tcp/127.0.0.1/8080 || return 1
  printf '%s %s HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: %d\r\n\r\n%s' \
    "$method" "$path" "${#body}" "$body" >&7
  timeout 10 cat <&7 | tr -d '\000' | head -c 4096
  exec 7<&-
}
if reply=$(http GET /api/status) && [[ $reply == "HTTP/1.1 200"* ]] && [[ $reply == *'"ir_pairs_flow": true'* ]] &&
  [[ $reply == *'"frames": '* ]]; then
  ok "control page on the devices: /api/status $(grep -o '"pose": {[^}]*}' <<<"$reply")"
else
  bad "control page: /api/status gave: $(head -c 300 <<<"${reply:-nothing}")"
fi
if reply=$(http GET /api/thumbnails/projector.png) && [[ $reply == "HTTP/1.1 200"* ]] &&
  [[ $reply == *"Content-Type: image/png"* ]]; then
  ok "control page: a projector thumbnail ($(grep -o 'X-Fabmark-Frame: [0-9]*' <<<"$reply"))"
else
  bad "control page: no projector thumbnail: $(head -c 200 <<<"${reply:-nothing}")"
fi
if reply=$(http POST /api/look '{"texture": "giraffe"}') && [[ $reply == "HTTP/1.1 409"* ]] &&
  [[ $reply == *"without the compensation stage"* ]]; then
  ok "control page: a look change refused with the reason (409, no compensation on devices)"
else
  bad "control page: POST /api/look gave: $(head -c 300 <<<"${reply:-nothing}")"
fi

# Active, not restarted (NRestarts as given) and presenting frames, $1 s from now.
still_running() {
  local what=$1 restarts=$2 state now_restarts status
  sleep "$3"
  state=$(systemctl is-active "$unit" || true)
  now_restarts=$(prop NRestarts)
  if [ "$state" = active ] && [ "$now_restarts" = "$restarts" ]; then
    if status=$(wait_projecting $((wd_s + 10))); then
      ok "$what: active, not restarted, $status"
    else
      bad "$what: active but no frames ($status)"
    fi
  else
    bad "$what: is-active $state, NRestarts $now_restarts (was $restarts)"
  fi
}
restarts=$(prop NRestarts)
still_running "after a watchdog interval" "$restarts" $((wd_s + 1))

# 2. vivid's error injection on IR-left, one fault at a time. The control sits on
# the capture node fabmarkd streams from; v4l2-ctl opens it beside the daemon.
ir_left=/dev/video0
# fabmarkd's journal lines about the IR stream (camera_flow_log.hpp).
ir_flow_lines() { journalctl -b -u "$unit" --no-pager -o cat | grep -E 'fabmarkd: (IR-(left|right) lost|IR pairs|no IR pairs)' || true; }
# What the loop looked like, for a failure's report.
dump_ir_state() {
  ir_flow_lines | tail -n 6 | sed 's/^/[hil] daemon: /'
  journalctl -b -u fabmark-hil-feed.service --no-pager -o cat | grep -v '^ *[<>]*$' | tail -n 8 | sed 's/^/[hil] feeder: /'
  v4l2-ctl -d "$ir_left" --get-input --get-fmt-video -C loop_video 2>&1 | tr -s ' \t' ' ' | grep -E 'Input|Width|Pixel|loop' | sed 's/^/[hil] video0: /'
}
for fault in inject_v4l2_buf_flag_error inject_fatal_streaming_error disconnect; do
  backs=$(ir_flow_lines | grep -c 'IR pairs again' || true)
  if v4l2-ctl -d "$ir_left" -c "$fault=1"; then
    echo "[hil] injected $fault on $ir_left at $(secs "$(now_us)") s"
    if [ "$fault" = inject_fatal_streaming_error ]; then
      # vivid errors every streaming queue of the instance, its video output too:
      # the feeder (scaffolding standing in for the scene) may be left with a broken
      # output queue and the loop then shows noise. Restart it; the daemon's capture
      # side must recover on its own.
      systemctl restart fabmark-hil-feed.service || bad "restarting the feeder failed"
    fi
    # Three seconds: the camera is reopened with a back-off of up to 1 s; that
    # tracking came back is waited for below.
    still_running "after $fault" "$restarts" 3
    if [ "$fault" = inject_fatal_streaming_error ]; then
      # vivid decides whether a capture shows its output's loop only when one of the
      # two starts streaming while the other streams (can_loop_video, set at either
      # STREAMON and cleared at either STREAMOFF). The daemon's reopen and the
      # feeder's restart above race: a capture started while the output was down
      # shows vivid's own pattern until the next STREAMON. Restarting the feeder once
      # the daemon's journal says its new stream delivers settles it. (CI's failures
      # on 013d019 and e18aa09 were the daemon's own: QBUF's EIO was not taken for a
      # broken stream and no pair came for 60 s; drivers/README.md.)
      end=$(deadline_in 20)
      while before "$end" && [ "$(ir_flow_lines | grep -c 'IR pairs again' || true)" -le "$backs" ]; do sleep 0.25; done
      if [ "$(ir_flow_lines | grep -c 'IR pairs again' || true)" -gt "$backs" ]; then
        ok "after $fault: the daemon's journal: $(ir_flow_lines | grep 'lost:' | tail -n 1 | cut -c 11-) / $(ir_flow_lines | tail -n 1 | cut -c 11-)"
      else
        bad "after $fault: no \"IR pairs again\" in the daemon's journal within 20 s"
      fi
      systemctl restart fabmark-hil-feed.service || bad "restarting the feeder again failed"
    fi
    t0=$(now_us)
    if status=$(wait_tracking 60); then
      ok "after $fault: tracking again $(secs $(($(now_us) - t0))) s later: $status"
    else
      bad "after $fault: not tracking 60 s later: $status"
      dump_ir_state
    fi
    if [ "$fault" = disconnect ]; then
      # The unplugged node is gone (the daemon's old descriptor reads "(deleted)")
      # and vivid registers it again once that descriptor is closed: a daemon that
      # reopened holds the new node.
      links=$(find "/proc/$(prop MainPID)/fd" -type l -exec readlink {} + 2>/dev/null | grep '^/dev/video0' || true)
      if [ -n "$links" ] && ! grep -q deleted <<<"$links"; then
        ok "after disconnect: IR-left reopened ($(wc -l <<<"$links") descriptor on the new $ir_left)"
      else
        bad "after disconnect: the daemon's IR-left descriptors: ${links:-none}"
      fi
    fi
  else
    bad "v4l2-ctl -d $ir_left -c $fault=1 failed"
  fi
done
journalctl -b -u "$unit" --no-pager -o cat | grep -i -E 'ir_left|video0|camera|IR pairs' | tail -n 10 | sed 's/^/[hil] daemon: /' || true

# 3. kill -9: systemd restarts it and it takes the devices again.
pid=$(prop MainPID)
t0=$(now_us)
kill -9 "$pid" || { echo "[hil] FAIL kill -9 $pid"; echo "HIL-FAIL $hil_name"; exit 1; }
if entered=$(wait_active_since "$t0" "$pid" 120); then
  ok "kill -9 $pid: first frame on vkms again (pid $(prop MainPID)) after $(secs $((entered - t0))) s (RestartSec included)"
  if status=$(wait_projecting $((wd_s + 30))); then ok "projecting again: $status"; else bad "no frames after kill -9: $status"; fi
  if status=$(wait_tracking 90); then
    ok "kill -9: tracking again: $status"
    check_crosshairs "kill -9: cross-hairs at the rendered pose"
  else
    bad "kill -9: not tracking 90 s after the restart: $status"
  fi
else
  bad "kill -9: $unit not active again within 120 s ($(systemctl is-active "$unit" || true))"
fi

# 4. kill -STOP: no more pings; systemd's watchdog kills (SIGABRT, then SIGKILL
# after TimeoutAbortSec) and restarts the unit.
pid=$(prop MainPID)
t0=$(now_us)
kill -STOP "$pid" || { echo "[hil] FAIL kill -STOP $pid"; echo "HIL-FAIL $hil_name"; exit 1; }
if entered=$(wait_active_since "$t0" "$pid" $((wd_s * 3 + 120))); then
  fired=$(journalctl -b -u "$unit" -o short-monotonic --no-pager |
    awk -v t0="$t0" '/[Ww]atchdog timeout/ && match($0, /^\[ *[0-9]+\.[0-9]+\]/) {
      t = substr($0, 2, RLENGTH - 2) * 1000000; if (t > t0) {printf "%.0f\n", t; exit}}')
  if [ -n "$fired" ]; then
    ok "kill -STOP $pid: watchdog fired after $(secs $((fired - t0))) s, active again (pid $(prop MainPID)) after $(secs $((entered - t0))) s"
    if status=$(wait_projecting $((wd_s + 30))); then ok "projecting again: $status"; else bad "no frames after the watchdog restart: $status"; fi
    if status=$(wait_tracking 90); then ok "after the watchdog restart: tracking again: $status"; else bad "not tracking after the watchdog restart: $status"; fi
  else
    bad "kill -STOP: restarted, but the journal has no watchdog timeout for $unit"
  fi
else
  bad "kill -STOP: $unit not restarted within $((wd_s * 3 + 120)) s ($(systemctl is-active "$unit" || true))"
fi

# 5. systemctl stop: exit 0 (the bound and its reason as in hil_boot.sh).
t0=$(now_us)
if systemctl stop "$unit"; then
  t1=$(prop InactiveEnterTimestampMonotonic)
  if [ "$(prop ExecMainCode)" = 1 ] && [ "$(prop ExecMainStatus)" = 0 ] && [ $((t1 - t0)) -lt 10000000 ]; then
    ok "systemctl stop: exit 0, inactive $(secs $((t1 - t0))) s after the request"
  else
    bad "systemctl stop: code $(prop ExecMainCode) status $(prop ExecMainStatus) after $(secs $((t1 - t0))) s"
  fi
else
  bad "systemctl stop $unit failed"
fi

if [ $fail -ne 0 ]; then
  journalctl -b -u "$unit" --no-pager -o short-monotonic | tail -n 40 | sed 's/^/[hil] /'
  echo "HIL-FAIL $hil_name"
  exit 1
fi
echo "HIL-PASS $hil_name"
