# `fabmark eval compensation` end to end: the command as a user runs it.
fabmark_test(eval_compensation_cli_test SOURCES eval_compensation_cli_test.cpp LIBS fabmark_image LABELS integration)
target_compile_definitions(eval_compensation_cli_test PRIVATE FABMARK_BIN="$<TARGET_FILE:fabmark>")
add_dependencies(eval_compensation_cli_test fabmark)
# `fabmark eval pose`, cut to the cone and one repeat: the rates beside the means.
fabmark_test(eval_pose_cli_test SOURCES eval_pose_cli_test.cpp LIBS fabmark_markers LABELS integration)
target_compile_definitions(eval_pose_cli_test PRIVATE FABMARK_BIN="$<TARGET_FILE:fabmark>")
add_dependencies(eval_pose_cli_test fabmark)
