fabmark_test(platform_test SOURCES status_test.cpp log_test.cpp atomic_file_test.cpp LIBS fabmark_platform)
