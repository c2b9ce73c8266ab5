// SPDX-License-Identifier: MIT
#include "app/compensation/texture_library.hpp"

#include "app/compensation/texture_file.hpp"
#include "app/image/image_io.hpp"

namespace fabmark::compensation {

Result<int> TextureLibrary::load(const std::string& path) {
  auto image_path = texture_image_path(path);
  if (!image_path) return image_path.status();
  const std::lock_guard<std::mutex> lock(loading_);
  const int n = count_.load(std::memory_order_relaxed);  // only loaders change it, under the lock
  for (int k = 0; k < n; ++k)
    if (slots_[static_cast<std::size_t>(k)]->image_path == *image_path) return k;
  if (n == kSlots)
    return Status::error(ErrorCode::out_of_range,
                         "%s: the texture library is full (%d images loaded, the most one run keeps); restart to "
                         "choose others",
                         image_path->c_str(), kSlots);
  auto image = image::read_image(*image_path);
  if (!image) {
    Status s = image.status();
    if (*image_path != path) s.prefix("%s: map_Kd: ", path.c_str());
    return s;
  }
  auto pyramid = MipPyramid::build(*image, image_path->c_str());
  if (!pyramid) return pyramid.status();
  slots_[static_cast<std::size_t>(n)] = std::make_unique<const Entry>(Entry{*image_path, std::move(*pyramid)});
  // Publishes the slot: a reader that sees the count sees the filled slot.
  count_.store(n + 1, std::memory_order_release);
  return n;
}

const MipPyramid* TextureLibrary::at(int slot) const noexcept {
  if (slot < 0 || slot >= count_.load(std::memory_order_acquire)) return nullptr;
  return &slots_[static_cast<std::size_t>(slot)]->pyramid;
}

const char* TextureLibrary::image_path(int slot) const noexcept {
  if (slot < 0 || slot >= count_.load(std::memory_order_acquire)) return "";
  return slots_[static_cast<std::size_t>(slot)]->image_path.c_str();
}

}  // namespace fabmark::compensation
