#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The amd64 package as a board's owner meets it, in a copy of the HIL guest's
# Debian 12 tree (dpkg in a chroot; no emulator, no network):
#   - dpkg -i installs it with the tree's libraries (the Depends: dpkg-shlibdeps wrote);
#   - the installed programs run and find the bunny under /usr/share/fabmark;
#   - the unit is installed disabled, the config is a conffile, the gpio group exists;
#   - after `systemctl enable fabmarkd`, dpkg -r leaves only the conffile and no
#     unit links; dpkg -P leaves nothing of the package (the tree's file list is
#     what it was, but for dpkg's own records and the gpio group).
#   hil_package.sh PACKAGE.deb
# Exit 77 (skipped) unless FABMARK_HIL=1, as the other hil tests.
set -euo pipefail
[ "${FABMARK_HIL:-0}" = 1 ] || { echo "hil: skipped (set FABMARK_HIL=1 or use toolchain/run-hil)"; exit 77; }
deb=$1
top=$(cd "$(dirname "$0")/../.." && pwd)
[ -f "$deb" ] || { echo "hil_package: $deb: no such file (toolchain/run-hil builds it with cpack)" >&2; exit 2; }
tree=$("$top/toolchain/hil/rootfs")/tree
out=${FABMARK_HIL_OUT:-$top/build/hil}/package
rm -rf "$out"
mkdir -p "$out"
root=$out/root
# shellcheck source=toolchain/hil/tree.sh
. "$top/toolchain/hil/tree.sh"
tree_copy "$tree" "$root"
# The programs find their data by /proc/self/exe, as on a running board.
mount -t proc proc "$root/proc"
trap 'umount "$root/proc" 2>/dev/null; rm -rf "$root"' EXIT

fails=0
ok() { echo "[hil] ok   $*"; }
bad() { echo "[hil] FAIL $*"; fails=$((fails + 1)); }
in_root() { chroot "$root" "$@"; }
# Every path in the tree but the kernel's filesystems and dpkg's own records.
listing() {
  (cd "$root" && find . -xdev \( -path ./proc -o -path ./sys -o -path ./dev -o -path ./run -o -path ./tmp \) -prune -o -print) |
    grep -v -E '^\./var/(lib/dpkg|log|cache/(debconf|ldconfig))(/|$)' | sort
}
listing >"$out/before.txt"

if tree_install_deb "$root" "$deb" "$out/install.log"; then
  ok "dpkg -i $(basename "$deb"): installed with the tree's libraries"
else
  bad "dpkg -i $(basename "$deb"):"
  sed 's/^/[hil]   /' "$out/install.log"
  exit 1
fi
depends=$(dpkg-deb -f "$deb" Depends)
echo "[hil] Depends: $depends"
for lib in libopencv-core libopencv-imgproc libdrm2 libgpiod2 libcpp-httplib libstdc++6 passwd; do
  case "$depends" in *"$lib"*) ;; *) bad "Depends: names no $lib" ;; esac
done

# (The tree, like a minimal image, has dpkg leave out /usr/share/doc but copyrights.)
for f in /usr/bin/fabmark /usr/bin/fabmarkd /lib/systemd/system/fabmarkd.service /lib/udev/rules.d/99-fabmark.rules \
  /etc/fabmark/fabmarkd.yaml /usr/share/fabmark/bunny.ply /usr/share/doc/fabmark/copyright \
  /usr/share/fabmark/board/README.md /usr/share/fabmark/board/fabmarkd.yaml \
  /usr/share/fabmark/board/rig.yaml /usr/share/fabmark/board/fabmarkd-board.conf; do
  [ -e "$root$f" ] || bad "$f: not installed"
done
if file -L "$root/usr/bin/fabmarkd" | grep -q 'not stripped'; then bad "/usr/bin/fabmarkd: not stripped"; fi
ok "installed: fabmarkd $(du -h "$root/usr/bin/fabmarkd" | cut -f1), fabmark $(du -h "$root/usr/bin/fabmark" | cut -f1) (stripped)"
if in_root dpkg-query -W -f='${Conffiles}\n' fabmark | grep -q '/etc/fabmark/fabmarkd.yaml'; then
  ok "/etc/fabmark/fabmarkd.yaml is a conffile (an edit survives upgrades)"
else
  bad "/etc/fabmark/fabmarkd.yaml is not a conffile"
fi
if in_root getent group gpio >/dev/null; then ok "the gpio group exists (the udev rule's)"; else bad "no gpio group"; fi
state=$(in_root systemctl is-enabled fabmarkd.service 2>/dev/null || true)
if [ "$state" = disabled ]; then ok "fabmarkd.service installed disabled"; else bad "fabmarkd.service is '$state', not disabled"; fi

# The installed programs, with the tree's libraries: a config check and a layout on
# the bunny the package ships (platform/data_file.hpp finds it by the prefix).
if r=$(in_root /usr/bin/fabmarkd --config /nonexistent.yaml 2>&1); then
  bad "fabmarkd accepted a missing config"
else
  code=$?
  if [ "$code" = 78 ]; then ok "fabmarkd runs: a missing config is exit 78 ($r)"; else bad "fabmarkd: exit $code ($r)"; fi
fi
if r=$(in_root /usr/bin/fabmark layout spread --object bunny --markers 8 --size 8 -o /tmp/bunny-layout.yaml 2>&1) &&
  in_root /usr/bin/fabmark layout info /tmp/bunny-layout.yaml >"$out/layout-info.txt" 2>&1; then
  ok "fabmark layout spread --object bunny: $(head -n 1 "$out/layout-info.txt")"
else
  bad "fabmark layout spread --object bunny: $r"
fi
rm -f "$root/tmp/bunny-layout.yaml"

# A person enables the unit, later removes the package.
in_root systemctl enable fabmarkd.service >/dev/null 2>&1 || bad "systemctl enable fabmarkd.service failed"
[ -L "$root/etc/systemd/system/multi-user.target.wants/fabmarkd.service" ] || bad "enable made no link"
if in_root dpkg -r fabmark >"$out/remove.log" 2>&1; then ok "dpkg -r fabmark"; else bad "dpkg -r:"; sed 's/^/[hil]   /' "$out/remove.log"; fi
if [ -e "$root/etc/systemd/system/multi-user.target.wants/fabmarkd.service" ] ||
  [ -L "$root/etc/systemd/system/multi-user.target.wants/fabmarkd.service" ]; then
  bad "removal left the unit's multi-user.target link"
fi
for f in /usr/bin/fabmark /usr/bin/fabmarkd /lib/systemd/system/fabmarkd.service /usr/share/fabmark/bunny.ply; do
  [ ! -e "$root$f" ] || bad "dpkg -r left $f"
done
[ -f "$root/etc/fabmark/fabmarkd.yaml" ] || bad "dpkg -r removed the conffile (only purge may)"
if in_root dpkg -P fabmark >"$out/purge.log" 2>&1; then ok "dpkg -P fabmark"; else bad "dpkg -P:"; sed 's/^/[hil]   /' "$out/purge.log"; fi

listing >"$out/after.txt"
# What may differ: the gpio group's records (postinst adds it; a group outlives its package).
changed=$(diff "$out/before.txt" "$out/after.txt" | grep '^[<>]' | grep -v -E '^[<>] \./etc/(group|gshadow)-?$' || true)
if [ -z "$changed" ]; then
  ok "after purge the tree holds exactly the files it had before the install"
else
  bad "after purge the tree differs from before the install:"
  echo "$changed" | head -n 20 | sed 's/^/[hil]   /'
fi
[ "$fails" -eq 0 ] || { echo "[hil] hil_package: $fails check(s) failed"; exit 1; }
echo "[hil] hil_package: passed"
