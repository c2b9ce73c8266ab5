# SPDX-License-Identifier: MIT
fabmark_test(fixed_imgproc_test
  SOURCES fixed_imgproc_test.cpp
  LIBS fabmark_markers fabmark_allocation_counter opencv_imgproc EMULATED_IN_CI)
