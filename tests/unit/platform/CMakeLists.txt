fabmark_test(platform_test SOURCES status_test.cpp log_test.cpp atomic_file_test.cpp sd_notify_test.cpp child_deadline_test.cpp data_file_test.cpp LIBS fabmark_platform
             EMULATED_IN_CI)
fabmark_test(platform_rt_test SOURCES ring_test.cpp triple_buffer_test.cpp LIBS fabmark_platform fabmark_allocation_counter LABELS tsan
             EMULATED_IN_CI)
