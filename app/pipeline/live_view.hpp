// SPDX-License-Identifier: MIT
// Small pictures of what the loop sees and shows, for a control page: the IR-left
// view and the projector frame, a few times a second. The frame path only copies a
// point-sampled thumbnail (at most 256 pixels a side: some 65 000 bytes read, a few
// microseconds) into a slot it owns and swaps it out (TripleBuffer); everything
// else (encoding, serving) happens on the reader's thread. Both buffers are
// allocated at construction: offering allocates nothing.
#pragma once

#include <array>
#include <cstdint>
#include <mutex>

#include "hal/frame.hpp"
#include "hal/projector.hpp"
#include "platform/clock.hpp"
#include "platform/triple_buffer.hpp"

namespace fabmark::pipeline {

struct Thumbnail {
  static constexpr int kMaxSide = 256;
  int width = 0, height = 0;
  int channels = 0;         // 1: grey (the IR view), 3: R, G, B (the projector frame)
  std::uint64_t frame = 0;  // the loop's frame count when it was taken
  MonoNs at_ns = 0;         // CLOCK_MONOTONIC
  std::array<std::uint8_t, static_cast<std::size_t>(kMaxSide) * kMaxSide * 3> pixels{};
};

class LiveView {
 public:
  // A thumbnail of each kind at most every `period_s`.
  explicit LiveView(double period_s = 0.25) : period_ns_(static_cast<MonoNs>(period_s * 1e9)) {}

  // Frame path (one thread): copies a thumbnail of the frame when one is due.
  void offer_ir(const hal::FrameView& frame, std::uint64_t count, MonoNs now_ns) noexcept;
  void offer_projector(const hal::BackBuffer& buffer, std::uint64_t count, MonoNs now_ns) noexcept;

  // Any thread but the frame path's: the newest thumbnail of each kind, copied
  // into `out`; false before the first.
  bool ir(Thumbnail& out);
  bool projector(Thumbnail& out);

 private:
  struct Stream {
    TripleBuffer<Thumbnail> buffer;
    MonoNs last_ns = 0;  // the frame path's only
  };
  [[nodiscard]] bool due(const Stream& s, MonoNs now_ns) const noexcept {
    return s.last_ns == 0 || now_ns - s.last_ns >= period_ns_;
  }
  static bool copy_out(Stream& s, Thumbnail& out);
  // The stream's next slot, `width` x `height` thumbnail pixels, stamped with the
  // frame count and time.
  static Thumbnail& start(Stream& s, int width, int height, int channels, std::uint64_t count, MonoNs now_ns) noexcept;

  MonoNs period_ns_;
  Stream ir_, projector_;
  std::mutex readers_;  // readers among themselves; the frame path never takes it
};

}  // namespace fabmark::pipeline
