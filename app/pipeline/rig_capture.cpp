// SPDX-License-Identifier: MIT
#include "app/pipeline/rig_capture.hpp"

#include "app/pipeline/frame_convert.hpp"

namespace fabmark::pipeline {

Result<Capture> grab(hal::Camera& camera, MonoNs not_before_ns, bool colour, const char* name, double timeout_s) {
  const MonoNs deadline = monotonic_now_ns() + static_cast<MonoNs>(timeout_s * 1e9);
  // Bounded: a camera whose clock runs behind would otherwise keep us here.
  for (int tries = 0; tries < 1000; ++tries) {
    auto frame = camera.wait(deadline);
    if (!frame) {
      if (frame.status().code() == ErrorCode::timeout)
        return Status::error(ErrorCode::timeout,
                             "%s: no frame within %.1f s: is the camera streaming (and triggered, if it waits for "
                             "a trigger)?",
                             name, timeout_s);
      return Status(frame.status()).prefix("%s: ", name);
    }
    if (frame->exposure_start_ns < not_before_ns) {
      camera.release(*frame);
      continue;
    }
    Capture c;
    c.exposure_start_ns = frame->exposure_start_ns;
    if (colour) {
      c.image.create(frame->height, frame->width, CV_8UC3);
      const bool ok = to_rgb8(*frame, c.image);
      const hal::PixelFormat format = frame->format;
      camera.release(*frame);
      if (!ok)
        return Status::error(ErrorCode::unsupported, "%s: %s frames carry no colour (RGB3, BGR3 or YUYV needed)", name,
                             hal::fourcc_name(format));
    } else {
      cv::Mat scratch(frame->height, frame->width, CV_8UC1);
      c.image = to_grey8(*frame, scratch).clone();
      camera.release(*frame);
    }
    return c;
  }
  return Status::error(ErrorCode::timeout, "%s: 1000 frames in a row were exposed before the projection changed", name);
}

Result<MonoNs> show(hal::Projector& projector, const cv::Mat& image) {
  auto buffer = projector.acquire();
  if (!buffer) return Status(buffer.status()).prefix("projector: ");
  if (image.cols != buffer->width || image.rows != buffer->height ||
      (image.type() != CV_8UC1 && image.type() != CV_8UC3))
    return Status::error(ErrorCode::invalid_argument, "projector: a %dx%d image for a %dx%d output", image.cols,
                         image.rows, buffer->width, buffer->height);
  const bool grey = image.type() == CV_8UC1;
  for (int y = 0; y < image.rows; ++y) {
    auto* out = reinterpret_cast<std::uint8_t*>(buffer->line(y));
    const std::uint8_t* in = image.ptr<std::uint8_t>(y);
    for (int x = 0; x < image.cols; ++x, out += 4) {
      // XRGB8888 is B, G, R, X in memory.
      out[0] = grey ? in[x] : in[3 * x + 2];
      out[1] = grey ? in[x] : in[3 * x + 1];
      out[2] = grey ? in[x] : in[3 * x];
      out[3] = 255;
    }
  }
  FABMARK_TRY(projector.present(*buffer));
  FABMARK_TRY(projector.wait_vblank(monotonic_now_ns() + 1'000'000'000));
  return projector.last_vblank_ns();
}

Result<MonoNs> show_uniform(hal::Projector& projector, const std::array<std::uint8_t, 3>& rgb) {
  const hal::DisplayMode m = projector.mode();
  const cv::Mat image(m.height, m.width, CV_8UC3, cv::Scalar(rgb[0], rgb[1], rgb[2]));
  return show(projector, image);
}

}  // namespace fabmark::pipeline
