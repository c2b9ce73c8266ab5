# `fabmark export` end to end: the command as a user runs it.
fabmark_test(export_cli_test SOURCES export_cli_test.cpp LIBS fabmark_markers fabmark_geometry LABELS integration)
target_compile_definitions(export_cli_test PRIVATE FABMARK_BIN="$<TARGET_FILE:fabmark>")
add_dependencies(export_cli_test fabmark)
