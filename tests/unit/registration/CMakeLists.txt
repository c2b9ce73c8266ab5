fabmark_test(registration_test
  SOURCES identification_test.cpp registration_test.cpp virtual_rig_test.cpp pose_uncertainty_test.cpp
          objects_registration_test.cpp
  LIBS fabmark_registration fabmark_sim)
