# SPDX-License-Identifier: MIT
# drm: the projector output through DRM/KMS (libdrm).
add_library(fabmark_driver_drm drm_projector.cpp drm_select.cpp kms_libdrm.cpp)
# libdrm by name (-ldrm) so the static bench binaries (tests/hil) link libdrm.a;
# its headers are public because kms_device.hpp uses drmModeModeInfo.
target_include_directories(fabmark_driver_drm SYSTEM PUBLIC ${LIBDRM_INCLUDE_DIRS})
target_link_libraries(fabmark_driver_drm PUBLIC fabmark_hal fabmark_driver_sys ${LIBDRM_LIBRARIES} PRIVATE
                      fabmark_warnings)
