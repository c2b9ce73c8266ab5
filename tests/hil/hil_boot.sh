#!/bin/bash
# SPDX-License-Identifier: MIT
# Boot to projection under systemd (toolchain/hil/boot-systemd): runs in the guest
# as fabmark-hil-test.service next to the enabled fabmarkd.service and checks what
# the appliance promises its supervisor:
#   - boot to READY (kernel start to fabmarkd's READY=1, the unit turning active)
#   - still active, not restarted, after more than one watchdog interval
#   - kill -9: systemd restarts it and it projects again
#   - kill -STOP: the watchdog fires, the unit is killed and restarted
#   - systemctl stop (SIGTERM): exits 0, promptly
# Times are the guest's CLOCK_MONOTONIC (systemd's *TimestampMonotonic and
# /proc/uptime) in an emulated machine (qemu TCG): they are far slower than a board.
set -euo pipefail
unit=fabmarkd.service
fail=0
ok() { echo "[hil] ok   $*"; }
bad() { echo "[hil] FAIL $*"; fail=1; }
prop() { systemctl show -p "$1" --value "$unit"; }
# /proc/uptime in microseconds (10 ms resolution), the clock systemd's
# *TimestampMonotonic values are on.
now_us() { awk '{printf "%.0f", $1 * 1000000}' /proc/uptime; }
secs() { awk -v us="$1" 'BEGIN {printf "%.2f", us / 1000000}'; }

# Deadlines are on the clock, not counted in polls: one `systemctl show` can take
# a good part of a second in the emulated machine.
deadline_in() { echo $(($(now_us) + $1 * 1000000)); }
before() { [ "$(now_us)" -lt "$1" ]; }

# Waits until the unit is active with a main process other than $2, entered
# after $1 (µs); prints the ActiveEnterTimestampMonotonic. Gives up after $3 s.
wait_active_since() {
  local since=$1 old_pid=$2 end entered
  end=$(deadline_in "$3")
  while before "$end"; do
    if [ "$(systemctl is-active "$unit" || true)" = active ]; then
      entered=$(prop ActiveEnterTimestampMonotonic)
      if [ "$entered" -gt "$since" ] && [ "$(prop MainPID)" != "$old_pid" ]; then
        echo "$entered"
        return 0
      fi
    fi
    sleep 0.1
  done
  return 1
}

# "Projecting": fabmarkd's STATUS= reports a non-zero frame rate (it is sent with
# each watchdog ping, so at most half a watchdog interval after READY).
wait_projecting() {
  local end status=""
  end=$(deadline_in "$1")
  while before "$end"; do
    status=$(prop StatusText)
    if [[ $status =~ ^([0-9.]+)\ fps ]] && [ "${BASH_REMATCH[1]}" != 0.0 ]; then
      echo "$status"
      return 0
    fi
    sleep 0.2
  done
  echo "${status:-no status}"
  return 1
}

# WatchdogUSec reads like "10s", "1min 30s" or "500ms": whole seconds, rounded up.
wd_s=$(prop WatchdogUSec | awk '{t = 0; for (i = 1; i <= NF; i++) { v = $i;
  if (v ~ /min$/) t += v * 60; else if (v ~ /ms$/) t += v / 1000; else if (v ~ /us$/) t += v / 1e6; else t += v }
  printf "%d", (t == int(t)) ? t : int(t) + 1 }')
echo "[hil] $unit: WatchdogSec=${wd_s}s Restart=$(prop Restart) RestartSec=$(prop RestartUSec)"
[ "$wd_s" -gt 0 ] || { echo "[hil] FAIL $unit has no WatchdogSec"; echo "HIL-FAIL boot"; exit 1; }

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

# 3. kill -9: systemd restarts the unit (Restart=on-failure).
pid=$(prop MainPID)
t0=$(now_us)
kill -9 "$pid" || { echo "[hil] FAIL kill -9 $pid"; echo "HIL-FAIL boot"; exit 1; }
if entered=$(wait_active_since "$t0" "$pid" 120); then
  ok "kill -9 $pid: active again (pid $(prop MainPID)) after $(secs $((entered - t0))) s (RestartSec included)"
  if status=$(wait_projecting $((wd_s + 30))); then ok "projecting again: $status"; else bad "no frames after kill -9: $status"; fi
else
  bad "kill -9: $unit not active again within 120 s ($(systemctl is-active "$unit" || true))"
fi

# 4. kill -STOP: no more pings; systemd's watchdog kills (SIGABRT, then SIGKILL
# after TimeoutAbortSec) and restarts the unit.
pid=$(prop MainPID)
t0=$(now_us)
kill -STOP "$pid" || { echo "[hil] FAIL kill -STOP $pid"; echo "HIL-FAIL boot"; exit 1; }
if entered=$(wait_active_since "$t0" "$pid" $((wd_s * 3 + 120))); then
  fired=$(journalctl -b -u "$unit" -o short-monotonic --no-pager |
    awk -v t0="$t0" '/[Ww]atchdog timeout/ && match($0, /^\[ *[0-9]+\.[0-9]+\]/) {
      t = substr($0, 2, RLENGTH - 2) * 1000000; if (t > t0) {printf "%.0f\n", t; exit}}')
  if [ -n "$fired" ]; then
    ok "kill -STOP $pid: watchdog fired after $(secs $((fired - t0))) s, active again (pid $(prop MainPID)) after $(secs $((entered - t0))) s"
    if status=$(wait_projecting $((wd_s + 30))); then ok "projecting again: $status"; else bad "no frames after the watchdog restart: $status"; fi
  else
    bad "kill -STOP: restarted, but the journal has no watchdog timeout for $unit"
  fi
else
  bad "kill -STOP: $unit not restarted within $((wd_s * 3 + 120)) s ($(systemctl is-active "$unit" || true))"
fi

# 5. systemctl stop: SIGTERM, the loop finishes its frame and the daemon exits 0.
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
