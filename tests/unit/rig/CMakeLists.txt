# SPDX-License-Identifier: MIT
# rig: the one rig file (every section, version 1, refusals) and the virtual world.
fabmark_test(rig_test SOURCES rig_file_test.cpp virtual_world_test.cpp LIBS fabmark_rig EMULATED_IN_CI)
