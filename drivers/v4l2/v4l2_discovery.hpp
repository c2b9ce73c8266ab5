// SPDX-License-Identifier: MIT
// Finding a V4L2 capture node by the identity VIDIOC_QUERYCAP reports (card name
// and bus_info), for rigs whose cameras have no stable udev link.
#pragma once

#include <string>

#include "drivers/sys/sys.hpp"

namespace fabmark::drivers::v4l2 {

// The /dev/videoN capture node whose card and bus_info match (an empty `card`
// matches any). The message of a miss lists what was found.
Result<std::string> find_capture_node(Sys& sys, const std::string& card, const std::string& bus_info);

}  // namespace fabmark::drivers::v4l2
