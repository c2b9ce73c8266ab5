fabmark_test(image_test SOURCES image_io_test.cpp LIBS fabmark_image EMULATED_IN_CI)
