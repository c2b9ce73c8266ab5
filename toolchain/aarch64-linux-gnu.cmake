# SPDX-License-Identifier: MIT
# Cross build for the small board: arm64 Debian 12 (Raspberry Pi 4/5, Jetson class)
# from an amd64 Debian 12 machine with the arm64 packages installed beside the
# amd64 ones (multiarch; `toolchain/bootstrap --arch arm64` installs them).
#
# Multiarch, not a sysroot: the arm64 libraries live in /usr/lib/aarch64-linux-gnu
# and share /usr/include, so CMake looks there through CMAKE_LIBRARY_ARCHITECTURE
# and pkg-config through PKG_CONFIG_LIBDIR. Binaries run through qemu-aarch64 (user
# mode): it finds the arm64 loader at /lib/ld-linux-aarch64.so.1 and the loader
# finds the arm64 libraries by the multiarch paths. Passing -L /usr/aarch64-linux-gnu
# instead would mix the cross toolchain's glibc with the multiarch one and hang.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# find_library looks in /usr/lib/aarch64-linux-gnu (the architecture above), never
# in the amd64 directory; pkg-config reads the arm64 .pc files only.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# Tests (gtest_discover_tests, ctest) run the binaries through the emulator.
find_program(FABMARK_QEMU_AARCH64 qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${FABMARK_QEMU_AARCH64})
