# SPDX-License-Identifier: MIT
# The commands as a user runs them: fabmarkd (config errors, signals, the virtual
# rig, a hardware rig file whose devices are absent), run, pose, sim render,
# layout, mesh and bench loop; exit codes, messages and JSON.
fabmark_test(commands_cli_test SOURCES commands_cli_test.cpp fabmarkd_cli_test.cpp calibrate_rig_cli_test.cpp
             LIBS fabmark_rig LABELS integration)
target_compile_definitions(commands_cli_test PRIVATE FABMARK_BIN="$<TARGET_FILE:fabmark>"
                                                     FABMARKD_BIN="$<TARGET_FILE:fabmarkd>")
add_dependencies(commands_cli_test fabmark fabmarkd)
