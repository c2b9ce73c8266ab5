# SPDX-License-Identifier: MIT
# cli: the hardware rig over the drivers' fakes (devices opened, errors named,
# the loop on it without a heap allocation).
fabmark_test(hardware_rig_test
  SOURCES hardware_rig_test.cpp
  LIBS fabmark_test_fake_kernel fabmark_cli_assembly fabmark_pipeline fabmark_allocation_counter)
fabmark_test(texture_option_test SOURCES texture_option_test.cpp LIBS fabmark_cli_args fabmark_compensation fabmark_image)
fabmark_test(scanout_copy_test SOURCES scanout_copy_test.cpp LIBS fabmark_cli_assembly fabmark_pipeline_stages)
fabmark_test(args_test SOURCES args_test.cpp LIBS fabmark_cli_args)
fabmark_test(camera_flow_log_test SOURCES camera_flow_log_test.cpp LIBS fabmark_cli_assembly)
fabmark_test(daemon_config_schema_test SOURCES daemon_config_schema_test.cpp LIBS fabmark_daemon_config)
fabmark_test(board_profile_test SOURCES board_profile_test.cpp LIBS fabmark_daemon_config fabmark_rig)
