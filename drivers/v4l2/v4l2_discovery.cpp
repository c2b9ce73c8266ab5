// SPDX-License-Identifier: MIT
#include "drivers/v4l2/v4l2_discovery.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace fabmark::drivers::v4l2 {

Result<std::string> find_capture_node(Sys& sys, const std::string& card, const std::string& bus_info) {
  char seen[160] = "";
  std::size_t used = 0;
  // The kernel numbers video nodes from 0; 64 covers any rig.
  for (int n = 0; n < 64; ++n) {
    char path[32];
    std::snprintf(path, sizeof path, "/dev/video%d", n);
    const int fd = sys.open(path, O_RDWR | O_NONBLOCK);
    if (fd < 0) continue;
    UniqueFd owned(sys, fd);
    v4l2_capability cap{};
    if (xioctl(sys, fd, VIDIOC_QUERYCAP, &cap) == -1) continue;
    const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
    if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0) continue;
    const char* c = reinterpret_cast<const char*>(cap.card);
    const char* b = reinterpret_cast<const char*>(cap.bus_info);
    if ((card.empty() || card == c) && bus_info == b) return std::string(path);
    const int w = std::snprintf(seen + used, sizeof seen - used, "%s%s '%s' at '%s'", used ? "," : "", path, c, b);
    if (w > 0 && static_cast<std::size_t>(w) < sizeof seen - used) used += static_cast<std::size_t>(w);
  }
  return Status::error(ErrorCode::not_found, "no V4L2 capture node with card '%s' and bus_info '%s' (found:%s)",
                       card.c_str(), bus_info.c_str(), used ? seen : " none");
}

}  // namespace fabmark::drivers::v4l2
