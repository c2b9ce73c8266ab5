# SPDX-License-Identifier: MIT
# hil: driver tests that run inside an emulated machine on real kernel drivers
# (vivid, gpio-sim, vkms). Each binary is linked static so the busybox initramfs
# needs no libraries; each CTest test boots one machine (toolchain/hil/boot), is
# labelled `hil` and is skipped (exit 77) unless FABMARK_HIL=1 (toolchain/run-hil).
if(FABMARK_SANITIZE)
  return()  # sanitizer runtimes do not link statically
endif()

function(fabmark_hil_test name)
  cmake_parse_arguments(H "" "SMP" "SOURCES;LIBS;MODULES" ${ARGN})
  add_executable(hil_${name} ${H_SOURCES})
  target_link_libraries(hil_${name} PRIVATE ${H_LIBS} fabmark_warnings)
  target_link_options(hil_${name} PRIVATE -static)
  set(_args)
  foreach(m ${H_MODULES})
    list(APPEND _args --module "${m}")
  endforeach()
  if(H_SMP)
    list(APPEND _args --smp ${H_SMP})
  endif()
  add_test(NAME hil_${name} COMMAND ${PROJECT_SOURCE_DIR}/toolchain/hil/boot ${name} $<TARGET_FILE:hil_${name}> ${_args})
  set_tests_properties(hil_${name} PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 400)
endfunction()

fabmark_hil_test(v4l2 SOURCES hil_v4l2.cpp LIBS fabmark_driver_v4l2
                 MODULES "vivid n_devs=2 node_types=0x101,0x101")
fabmark_hil_test(gpiod SOURCES hil_gpiod.cpp LIBS fabmark_driver_gpiod MODULES "gpio-sim")
fabmark_hil_test(drm SOURCES hil_drm.cpp LIBS fabmark_driver_drm MODULES "vkms")

# `fabmark bench hil` end to end on all three emulated devices at once.
add_test(NAME hil_bench
         COMMAND ${PROJECT_SOURCE_DIR}/toolchain/hil/boot bench ${CMAKE_CURRENT_SOURCE_DIR}/hil_bench.sh
                 --with $<TARGET_FILE:fabmark> --module "vivid n_devs=2 node_types=0x101,0x101"
                 --module gpio-sim --module vkms)
set_tests_properties(hil_bench PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 400)

# Boot to projection: a Debian 12 userland with systemd as init, fabmarkd.service
# enabled with the virtual rig, the bench's modules loaded by systemd-modules-load
# (toolchain/hil/boot-systemd); hil_boot.sh checks READY, restarts and the watchdog.
# Two vCPUs, as on the appliance's multi-core board: fabmarkd's frame loop runs
# SCHED_FIFO, and under TCG a frame takes longer than its period, so with one vCPU
# the loop would hold the only CPU and its watchdog pinger would get nothing but
# the kernel's RT-throttling slack (the watchdog then fires on a healthy daemon).
# The guest's appliance estimates with a rig file that `fabmark calibrate rig` wrote
# on the virtual rig (calibrating inside the emulated machine would take minutes):
# the one the test suite's cache holds (`--cached` calibrates it there once, ~1 min,
# if the suite has not yet), as `fabmark run` and fabmarkd use on the host.
add_test(NAME hil_virtual_rig
         COMMAND sh -c "rig=$(\"$1\" calibrate rig --cached) && cp \"$rig\" \"$2\""
                 hil_virtual_rig $<TARGET_FILE:fabmark> ${CMAKE_CURRENT_BINARY_DIR}/hil-virtual-rig.yaml)
set_tests_properties(hil_virtual_rig PROPERTIES LABELS hil FIXTURES_SETUP hil_virtual_rig TIMEOUT 400
                     ENVIRONMENT "FABMARK_CACHE=${FABMARK_TEST_CACHE}")
# The guests run what the amd64 package installs (toolchain/cmake/packaging.cmake),
# not binaries copied in: toolchain/run-hil builds it with cpack first.
set(_deb ${CMAKE_BINARY_DIR}/fabmark_${PROJECT_VERSION}_amd64.deb)
# The package on its own: installed, run, enabled, removed and purged in a copy of
# the guest's tree, leaving nothing behind (no emulator: dpkg in a chroot).
add_test(NAME hil_package COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hil_package.sh ${_deb})
set_tests_properties(hil_package PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 400)
add_test(NAME hil_boot
         COMMAND ${PROJECT_SOURCE_DIR}/toolchain/hil/boot-systemd boot ${CMAKE_CURRENT_SOURCE_DIR}/hil_boot.sh
                 --deb ${_deb}
                 --file ${CMAKE_CURRENT_SOURCE_DIR}/hil_boot_watchdog.conf:/etc/systemd/system/fabmarkd.service.d/hil.conf
                 --file ${CMAKE_CURRENT_SOURCE_DIR}/hil_boot.yaml:/etc/fabmark/fabmarkd.yaml
                 --file ${CMAKE_CURRENT_BINARY_DIR}/hil-virtual-rig.yaml:/etc/fabmark/rig.yaml
                 --file ${CMAKE_CURRENT_SOURCE_DIR}/hil_systemd.sh:/usr/local/libexec/fabmark-hil/hil_systemd.sh
                 --enable fabmarkd.service
                 --module "vivid n_devs=2 node_types=0x101,0x101" --module gpio-sim --module vkms --smp 2)
set_tests_properties(hil_boot PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 400 FIXTURES_REQUIRED hil_virtual_rig)

# Boot to projection on devices: the same guest, fabmarkd on the hardware rig of
# boot_devices/rig.yaml (three vivid instances, the gpio-sim strobe, vkms), with
# vivid's error injection mid-run (hil_boot_devices.sh).
set(_bd ${CMAKE_CURRENT_SOURCE_DIR}/boot_devices)
# The IR pair the guest's cameras show: the virtual rig renders the cone with its
# test layout at the working volume's centre through the calibration blocks of
# boot_devices/rig.yaml, as raw GREY frames for vivid's video outputs, with the
# truth the cross-hairs are checked against.
set(_frames ${CMAKE_CURRENT_BINARY_DIR}/hil-boot-frames)
add_test(NAME hil_boot_frames
         COMMAND $<TARGET_FILE:fabmark> sim render --rig ${_bd}/rig.yaml --frames 1 --raw --force --out ${_frames})
set_tests_properties(hil_boot_frames PROPERTIES LABELS hil FIXTURES_SETUP hil_boot_frames TIMEOUT 120)
# The cross-hair check inside the guest (dynamic: the systemd userland has the libraries).
add_executable(hil_crosshairs hil_crosshairs.cpp)
target_link_libraries(hil_crosshairs PRIVATE fabmark_rig fabmark_markers fabmark_platform fabmark_warnings)
add_test(NAME hil_boot_devices
         COMMAND ${PROJECT_SOURCE_DIR}/toolchain/hil/boot-systemd boot_devices ${CMAKE_CURRENT_SOURCE_DIR}/hil_boot_devices.sh
                 --deb ${_deb}
                 --file ${_bd}/fabmarkd-hil.conf:/etc/systemd/system/fabmarkd.service.d/hil.conf
                 --file ${_bd}/fabmarkd.yaml:/etc/fabmark/fabmarkd.yaml
                 --file ${_bd}/rig.yaml:/etc/fabmark/rig.yaml
                 --file ${_bd}/fabmark-hil-rig.service:/etc/systemd/system/fabmark-hil-rig.service
                 --file ${_bd}/rig-setup.sh:/usr/local/libexec/fabmark-hil/rig-setup.sh
                 --file ${_bd}/fabmark-hil-feed.service:/etc/systemd/system/fabmark-hil-feed.service
                 --file ${_bd}/feed-ir.sh:/usr/local/libexec/fabmark-hil/feed-ir.sh
                 --file ${_frames}/0000_ir_left.grey:/var/lib/fabmark/ir-000.grey
                 --file ${_frames}/0000_ir_right.grey:/var/lib/fabmark/ir-001.grey
                 --file ${_frames}/0000_truth.yaml:/var/lib/fabmark/truth.yaml
                 --file ${_frames}/layout.yaml:/var/lib/fabmark/layout.yaml
                 --file $<TARGET_FILE:hil_crosshairs>:/usr/local/bin/hil_crosshairs
                 --file ${CMAKE_CURRENT_SOURCE_DIR}/hil_systemd.sh:/usr/local/libexec/fabmark-hil/hil_systemd.sh
                 --enable fabmarkd.service --enable fabmark-hil-rig.service --enable fabmark-hil-feed.service
                 # IR-left and IR-right: one HDMI input and one HDMI output each (the loop);
                 # RGB: vivid's default inputs and outputs.
                 --module "vivid n_devs=3 node_types=0x101,0x101,0x101 num_inputs=1,1,4 input_types=0x3,0x3,0xe4 num_outputs=1,1,2 output_types=0x1,0x1,0x2"
                 --module gpio-sim --module vkms --smp 2)
set_tests_properties(hil_boot_devices PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 400
                     FIXTURES_REQUIRED hil_boot_frames)
