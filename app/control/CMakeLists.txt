# SPDX-License-Identifier: MIT
# control: the control page (section 4.4's phone page): an HTTP API and page that
# reach the loop only through its lock-free mailboxes. cpp-httplib is confined to
# control_server.cpp.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(fabmark_control_api control_api.cpp control_page.cpp control_token.cpp json_object.cpp upload_decoder.cpp appliance_control.cpp)
target_link_libraries(fabmark_control_api PUBLIC fabmark_pipeline_compensation fabmark_compensation fabmark_platform
                      PRIVATE fabmark_image opencv_imgproc fabmark_warnings)

add_library(fabmark_control control_server.cpp)
target_link_libraries(fabmark_control PUBLIC fabmark_control_api PRIVATE PkgConfig::CPP_HTTPLIB fabmark_warnings)
