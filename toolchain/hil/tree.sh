# SPDX-License-Identifier: MIT
# Sourced by the HIL scripts that install the package in a copy of the cached
# Debian tree (toolchain/hil/rootfs): boot-systemd (a guest's image) and
# tests/hil/hil_package.sh (a throwaway chroot).

# tree_copy TREE ROOT: ROOT becomes TREE as hard links (cheap, and mkfs.ext4 -d or a
# chroot reads them either way), but for real copies of what dpkg, groupadd and
# the package's scripts rewrite (their database, logs, caches and /etc), so the
# cached tree is never written. Anything else added to ROOT afterwards must replace
# a link (rm -f, install, ln -sf), not write through it.
tree_copy() {
  local tree=$1 root=$2 d
  cp -al "$tree" "$root"
  for d in etc var/lib/dpkg var/log var/cache; do
    rm -rf "${root:?}/$d"
    cp -a "$tree/$d" "$root/$d"
  done
}

# tree_install_deb ROOT PACKAGE LOG: dpkg -i in ROOT, as `apt install ./PACKAGE`
# does on a board (its dependencies must be in the tree: dpkg names a missing one);
# dpkg's output goes to LOG. Returns dpkg's status.
tree_install_deb() {
  local root=$1 deb=$2 log=$3 rc=0
  cp "$deb" "$root/tmp/fabmark.deb"
  chroot "$root" dpkg -i /tmp/fabmark.deb >"$log" 2>&1 || rc=$?
  rm -f "$root/tmp/fabmark.deb"
  return "$rc"
}
