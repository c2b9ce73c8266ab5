fabmark_test(hal_test SOURCES fakes_test.cpp LIBS fabmark_hal_fake)
