fabmark_test(registration_test
  SOURCES identification_test.cpp registration_test.cpp virtual_rig_test.cpp pose_uncertainty_test.cpp
          objects_registration_test.cpp motion_prior_test.cpp
  LIBS fabmark_registration fabmark_sim)
# Its own binary: it links the process-wide allocation counter.
fabmark_test(objects_registration_alloc_test
  SOURCES objects_registration_alloc_test.cpp
  LIBS fabmark_registration fabmark_allocation_counter)
