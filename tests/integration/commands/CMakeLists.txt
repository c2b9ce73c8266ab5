# SPDX-License-Identifier: MIT
# The commands as a user runs them: fabmarkd (config errors, signals, the virtual
# rig, a hardware rig file whose devices are absent), run, pose, sim render,
# layout, mesh and bench loop; exit codes, messages and JSON.
fabmark_test(commands_cli_test SOURCES commands_cli_test.cpp fabmarkd_cli_test.cpp calibrate_rig_cli_test.cpp files_cli_test.cpp
             LIBS fabmark_rig fabmark_geometry LABELS integration)
target_compile_definitions(commands_cli_test PRIVATE FABMARK_BIN="$<TARGET_FILE:fabmark>"
                                                     FABMARKD_BIN="$<TARGET_FILE:fabmarkd>")
add_dependencies(commands_cli_test fabmark fabmarkd)

# The built-in virtual rig calibrated by `fabmark calibrate rig` (what `fabmark run`
# and fabmarkd estimate with), once per build tree, before the integration tests.
add_test(NAME virtual_rig_calibration COMMAND fabmark calibrate rig --cached)  # the target: run through the emulator on arm64
set_tests_properties(virtual_rig_calibration PROPERTIES FIXTURES_SETUP virtual_rig_calibration LABELS integration
                     ENVIRONMENT "FABMARK_CACHE=${FABMARK_TEST_CACHE}" TIMEOUT 600)
