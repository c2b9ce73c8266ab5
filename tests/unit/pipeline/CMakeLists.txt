fabmark_test(pipeline_test SOURCES appliance_test.cpp LIBS fabmark_pipeline fabmark_hal_fake fabmark_allocation_counter
             LABELS tsan EMULATED_IN_CI)
# Its own binary: it links the allocation counter and the virtual RGB camera.
fabmark_test(compensation_stage_test
  SOURCES compensation_stage_test.cpp
  LIBS fabmark_pipeline_compensation fabmark_test_synthetic_rig fabmark_image fabmark_allocation_counter opencv_imgproc)
fabmark_test(frame_convert_test SOURCES frame_convert_test.cpp LIBS fabmark_pipeline)
fabmark_test(pose_predictor_test SOURCES pose_predictor_test.cpp LIBS fabmark_pipeline)
