# SPDX-License-Identifier: MIT
# image: image files (PNG, JPEG, PGM/PPM) to and from cv::Mat.
add_library(fabmark_image image_io.cpp png_writer.cpp)
target_link_libraries(fabmark_image PUBLIC fabmark_platform opencv_core PRIVATE opencv_imgproc PkgConfig::STB fabmark_warnings)
