// SPDX-License-Identifier: MIT
// The image textures the compensation can show, loaded off the frame path and
// shared with it without a lock.
//
// Why this shape: a SurfaceTexture reaches the frame path through a Mailbox,
// which copies plain words, so it cannot carry an image. It carries a slot index
// instead (SurfaceTexture::image). The library has a fixed number of slots; a
// loader fills the next free one completely (decode, mip pyramid) and only then
// publishes it by storing the new slot count with release order. The frame path
// loads the count with acquire order, so every slot below it is fully built and
// visible, and it never changes again: a slot is filled once and freed only with
// the library, which the stage holds (a shared_ptr) for as long as it lives. The
// frame path thus reads immutable memory behind one atomic load: no lock, no
// allocation, no reference counting. Loaders take a mutex among themselves (a
// control page and a config reload may race); the frame path never touches it.
// Loading the same image again returns its slot, so flipping between pictures on
// a control page does not fill the library.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "app/compensation/mip_pyramid.hpp"
#include "platform/status.hpp"

namespace fabmark::compensation {

class TextureLibrary {
 public:
  // Eight pictures to switch between live; with MipPyramid::kMaxSide that bounds
  // the library at 512 MiB.
  static constexpr int kSlots = 8;

  // Off the frame path: the image `path` names (an image, or an MTL / OBJ whose
  // material's map_Kd names it, texture_file.hpp), decoded and its pyramid built.
  // Returns its slot. Refusals name the file: unreadable or undecodable, too
  // large, an MTL without map_Kd, the library full.
  Result<int> load(const std::string& path);

  // Frame path, any thread: the pyramid in `slot`, or nullptr if the slot is not
  // (yet) filled. Lock-free and allocation-free.
  [[nodiscard]] const MipPyramid* at(int slot) const noexcept;
  // The image file a filled slot holds ("" for an empty one): for messages.
  [[nodiscard]] const char* image_path(int slot) const noexcept;
  [[nodiscard]] int size() const noexcept { return count_.load(std::memory_order_acquire); }

 private:
  struct Entry {
    std::string image_path;
    MipPyramid pyramid;
  };
  std::mutex loading_;  // loaders only
  std::array<std::unique_ptr<const Entry>, kSlots> slots_{};
  std::atomic<int> count_{0};
};

}  // namespace fabmark::compensation
