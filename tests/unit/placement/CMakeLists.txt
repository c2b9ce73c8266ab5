fabmark_test(placement_test
  SOURCES viewpoints_test.cpp candidate_sites_test.cpp fast_model_test.cpp mgg_test.cpp checkpoint_test.cpp
          agreement_test.cpp
  LIBS fabmark_eval_faithful)
