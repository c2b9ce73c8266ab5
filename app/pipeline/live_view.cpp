// SPDX-License-Identifier: MIT
#include "app/pipeline/live_view.hpp"

#include <algorithm>
#include <cstring>

namespace fabmark::pipeline {

namespace {

// The sampling step that fits a w x h frame into Thumbnail::kMaxSide.
int step_for(int w, int h) noexcept {
  const int longest = std::max(w, h);
  return std::max(1, (longest + Thumbnail::kMaxSide - 1) / Thumbnail::kMaxSide);
}

// One IR pixel as 8 bits, whatever the camera's format (luminance only).
std::uint8_t grey_at(const hal::FrameView& f, int x, int y) noexcept {
  const auto* line = reinterpret_cast<const std::uint8_t*>(f.line(y));
  const auto word = [&](int shift) {
    const unsigned v = line[2 * x] | (static_cast<unsigned>(line[2 * x + 1]) << 8);
    return static_cast<std::uint8_t>(std::min(255u, v >> shift));
  };
  switch (f.format) {
    case hal::PixelFormat::grey: return line[x];
    case hal::PixelFormat::y10: return word(2);
    case hal::PixelFormat::y12: return word(4);
    case hal::PixelFormat::y16: return word(8);
    case hal::PixelFormat::yuyv: return line[2 * x];
    case hal::PixelFormat::rgb24:
    case hal::PixelFormat::bgr24: return line[3 * x + 1];  // green: the closest to luminance alone
  }
  return 0;
}

}  // namespace

Thumbnail& LiveView::start(Stream& s, int width, int height, int channels, std::uint64_t count,
                           MonoNs now_ns) noexcept {
  s.last_ns = now_ns;
  Thumbnail& t = s.buffer.back();
  t.width = width;
  t.height = height;
  t.channels = channels;
  t.frame = count;
  t.at_ns = now_ns;
  return t;
}

void LiveView::offer_ir(const hal::FrameView& frame, std::uint64_t count, MonoNs now_ns) noexcept {
  if (!due(ir_, now_ns) || !frame.valid() || frame.width <= 0 || frame.height <= 0) return;
  // A frame whose buffer is shorter than its lines say is not read.
  if (frame.pixels.size() < static_cast<std::size_t>(frame.stride) * static_cast<std::size_t>(frame.height) ||
      frame.stride < frame.width * hal::bytes_per_pixel(frame.format))
    return;
  const int step = step_for(frame.width, frame.height);
  Thumbnail& t = start(ir_, frame.width / step, frame.height / step, 1, count, now_ns);
  for (int y = 0; y < t.height; ++y) {
    std::uint8_t* out = t.pixels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(t.width);
    if (frame.format == hal::PixelFormat::grey) {  // the usual IR format: no per-pixel dispatch
      const auto* line = reinterpret_cast<const std::uint8_t*>(frame.line(y * step + step / 2));
      for (int x = 0; x < t.width; ++x) out[x] = line[x * step + step / 2];
    } else {
      for (int x = 0; x < t.width; ++x) out[x] = grey_at(frame, x * step + step / 2, y * step + step / 2);
    }
  }
  ir_.buffer.publish();
}

void LiveView::offer_projector(const hal::BackBuffer& buffer, std::uint64_t count, MonoNs now_ns) noexcept {
  if (!due(projector_, now_ns) || !buffer.valid() || buffer.width <= 0 || buffer.height <= 0 ||
      buffer.stride < 4 * buffer.width ||
      buffer.pixels.size() < static_cast<std::size_t>(buffer.stride) * static_cast<std::size_t>(buffer.height))
    return;
  const int step = step_for(buffer.width, buffer.height);
  Thumbnail& t = start(projector_, buffer.width / step, buffer.height / step, 3, count, now_ns);
  for (int y = 0; y < t.height; ++y) {
    const auto* line = reinterpret_cast<const std::uint8_t*>(buffer.line(y * step + step / 2));
    std::uint8_t* out = t.pixels.data() + 3 * static_cast<std::size_t>(y) * static_cast<std::size_t>(t.width);
    for (int x = 0; x < t.width; ++x) {
      const std::uint8_t* px = line + 4 * (x * step + step / 2);  // XRGB8888: B, G, R, X in memory
      out[3 * x + 0] = px[2];
      out[3 * x + 1] = px[1];
      out[3 * x + 2] = px[0];
    }
  }
  projector_.buffer.publish();
}

bool LiveView::copy_out(Stream& s, Thumbnail& out) {
  const Thumbnail* t = s.buffer.take();
  if (t == nullptr) return false;
  out.width = t->width;
  out.height = t->height;
  out.channels = t->channels;
  out.frame = t->frame;
  out.at_ns = t->at_ns;
  std::memcpy(
      out.pixels.data(), t->pixels.data(),
      static_cast<std::size_t>(t->width) * static_cast<std::size_t>(t->height) * static_cast<std::size_t>(t->channels));
  return true;
}

bool LiveView::ir(Thumbnail& out) {
  const std::lock_guard<std::mutex> lock(readers_);
  return copy_out(ir_, out);
}

bool LiveView::projector(Thumbnail& out) {
  const std::lock_guard<std::mutex> lock(readers_);
  return copy_out(projector_, out);
}

}  // namespace fabmark::pipeline
