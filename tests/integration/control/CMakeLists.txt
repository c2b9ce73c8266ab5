# SPDX-License-Identifier: MIT
# The control page on fabmarkd (label control_page): the API, the token and the
# browser test on the virtual rig (the calibrated virtual rig's cache first).
fabmark_test(control_page_daemon_test SOURCES control_page_daemon_test.cpp LIBS fabmark_image fabmark_platform
             LABELS control_page NEEDS_CALIBRATION)
target_compile_definitions(control_page_daemon_test PRIVATE FABMARKD_BIN="$<TARGET_FILE:fabmarkd>"
                                                            FABMARK_BIN="$<TARGET_FILE:fabmark>"
                                                            FABMARK_ARTEFACTS="${CMAKE_BINARY_DIR}/artefacts")
add_dependencies(control_page_daemon_test fabmarkd fabmark)
