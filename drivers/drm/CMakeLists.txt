# SPDX-License-Identifier: MIT
# drm: the projector output through DRM/KMS (libdrm).
add_library(fabmark_driver_drm drm_projector.cpp drm_select.cpp kms_libdrm.cpp)
target_link_libraries(fabmark_driver_drm PUBLIC fabmark_hal fabmark_driver_sys PkgConfig::LIBDRM PRIVATE
                      fabmark_warnings)
