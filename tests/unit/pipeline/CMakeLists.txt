fabmark_test(pipeline_test SOURCES appliance_test.cpp LIBS fabmark_pipeline fabmark_hal_fake fabmark_allocation_counter
             LABELS "unit;tsan")
