fabmark_test(sim_test SOURCES virtual_rig_test.cpp rig_file_test.cpp frame_slots_test.cpp LIBS fabmark_sim fabmark_image opencv_imgproc)
