#!/bin/bash
# SPDX-License-Identifier: MIT
# Helpers for the drivers that run inside toolchain/hil/boot-systemd guests
# (hil_boot.sh, hil_boot_devices.sh), sourced from
# /usr/local/libexec/fabmark-hil/hil_systemd.sh: checks printed as [hil] lines,
# unit properties, the guest's monotonic clock, waits with deadlines. Sets
# `unit` (fabmarkd.service), `fail` and `wd_s` (its WatchdogSec in whole seconds);
# the driver sets `hil_name` (its HIL-PASS/HIL-FAIL name) before sourcing.
# (`fail` is read and `hil_name` set by the sourcing driver.)
# shellcheck disable=SC2034,SC2154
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

# WatchdogSec as the unit files set it (the last assignment wins, drop-ins come
# last). `systemctl show -p WatchdogUSec` is not used: while the unit waits for
# a dependency it can read "infinity". Plain seconds ("10" or "10s") only.
wd_s=$(systemctl cat "$unit" | sed -n 's/^WatchdogSec=\([0-9]*\)s\{0,1\}$/\1/p' | tail -n 1)
if ! [[ $wd_s =~ ^[0-9]+$ ]] || [ "$wd_s" -lt 1 ] || [ "$wd_s" -gt 600 ]; then
  echo "[hil] FAIL $unit: WatchdogSec '$wd_s': expected whole seconds, 1 to 600"
  echo "HIL-FAIL $hil_name"
  exit 1
fi
echo "[hil] $unit: WatchdogSec=${wd_s}s Restart=$(prop Restart) RestartSec=$(prop RestartUSec)"
