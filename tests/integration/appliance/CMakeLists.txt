fabmark_test(appliance_integration_test SOURCES virtual_rig_loop_test.cpp
             LIBS fabmark_pipeline_stages fabmark_sim fabmark_markers fabmark_allocation_counter LABELS integration)
