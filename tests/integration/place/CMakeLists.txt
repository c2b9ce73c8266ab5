# `fabmark place` end to end: the command as a user runs it.
fabmark_test(place_cli_test SOURCES place_cli_test.cpp LIBS fabmark_markers fabmark_image LABELS integration)
target_compile_definitions(place_cli_test PRIVATE FABMARK_BIN="$<TARGET_FILE:fabmark>")
add_dependencies(place_cli_test fabmark)
