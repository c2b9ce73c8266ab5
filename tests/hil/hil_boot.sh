#!/bin/bash
# SPDX-License-Identifier: MIT
# Boot to projection under systemd (toolchain/hil/boot-systemd): runs in the guest
# as fabmark-hil-test.service next to the enabled fabmarkd.service and checks what
# the appliance promises its supervisor:
#   - boot to READY (kernel start to fabmarkd's READY=1, the unit turning active)
#   - still active, not restarted, after more than one watchdog interval
#   (kill -9 and the watchdog after kill -STOP: hil_boot_devices.sh, on devices)
#   - systemctl stop (SIGTERM): exits 0, promptly
# Times are the guest's CLOCK_MONOTONIC (systemd's *TimestampMonotonic and
# /proc/uptime) in an emulated machine (qemu TCG): they are far slower than a board.
set -euo pipefail
hil_name=boot
# shellcheck source=tests/hil/hil_systemd.sh
. /usr/local/libexec/fabmark-hil/hil_systemd.sh

# 0. The bench's devices, from modules systemd-modules-load loaded out of
# /lib/modules (options from /etc/modprobe.d): vivid's nodes, vkms' card, gpio-sim.
if [ "$(systemctl is-active systemd-modules-load.service || true)" = active ]; then
  ok "systemd-modules-load: $(tr '\n' ' ' </etc/modules-load.d/fabmark-hil.conf)"
else
  bad "systemd-modules-load.service: $(systemctl is-active systemd-modules-load.service || true)"
fi
for dev in /dev/video0 /dev/video2 /dev/dri/card0 /sys/kernel/config/gpio-sim; do
  if [ -e "$dev" ]; then ok "$dev present"; else bad "$dev missing"; fi
done

# 1. Boot to READY.
if ready=$(wait_active_since 0 0 240); then
  started=$(prop ExecMainStartTimestampMonotonic)
  ok "boot to READY: $(secs "$ready") s after kernel start (TCG; fabmarkd started at $(secs "$started") s, its own start-up $(secs $((ready - started))) s)"
else
  bad "$unit not active 240 s after boot: $(systemctl is-active "$unit" || true)"
  systemctl status "$unit" --no-pager 2>&1 | sed 's/^/[hil] /' || true
  echo "HIL-FAIL boot"
  exit 1
fi
analyze=$(systemd-analyze time 2>/dev/null | head -n 1 || true)
[ -n "$analyze" ] && echo "[hil] systemd-analyze: $analyze"
if status=$(wait_projecting $((wd_s + 30))); then ok "projecting after boot: $status"; else bad "no frames after boot: $status"; fi

# 2. Active and not restarted across more than one watchdog interval: the pings
# follow the loop's progress on this (slow) machine.
sleep $((wd_s + 1))
state=$(systemctl is-active "$unit" || true)
restarts=$(prop NRestarts)
if [ "$state" = active ] && [ "$restarts" = 0 ]; then
  ok "systemctl is-active $unit: active, $restarts restarts after $((wd_s + 1)) s more"
else
  bad "after $((wd_s + 1)) s: is-active $state, NRestarts $restarts"
fi

# 3. kill -9 and kill -STOP (the watchdog) are checked on the devices rig
# (hil_boot_devices.sh), where a restart takes 1.5 s against 12-35 s for the
# virtual rig's start-up under TCG; the same unit, the same supervisor.

# 4. systemctl stop: SIGTERM, the loop finishes its frame and the daemon exits 0.
# On a board that is within 100 ms (issue 14); here a frame alone can take a few
# hundred ms of emulated CPU, so the bound is 10 s: far below TimeoutStopSec
# (90 s, after which systemd would SIGKILL), and a daemon that ignored SIGTERM or
# hung in its shutdown would miss it.
t0=$(now_us)
if systemctl stop "$unit"; then
  t1=$(prop InactiveEnterTimestampMonotonic)
  code=$(prop ExecMainCode)
  status=$(prop ExecMainStatus)
  result=$(prop Result)
  took=$(secs $((t1 - t0)))
  # ExecMainCode 1 is CLD_EXITED (a normal exit, not a signal).
  if [ "$code" = 1 ] && [ "$status" = 0 ] && [ "$result" = success ] && [ $((t1 - t0)) -lt 10000000 ]; then
    ok "systemctl stop: exit 0, inactive $took s after the request"
  else
    bad "systemctl stop: code $code status $status result $result, inactive after $took s"
  fi
else
  bad "systemctl stop $unit failed"
fi

if [ $fail -ne 0 ]; then
  journalctl -b -u "$unit" --no-pager -o short-monotonic | tail -n 40 | sed 's/^/[hil] /'
  echo "HIL-FAIL boot"
  exit 1
fi
echo "HIL-PASS boot"
