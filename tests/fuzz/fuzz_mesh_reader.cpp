// SPDX-License-Identifier: MIT
// Feeds arbitrary bytes to the PLY, OBJ and STL parsers: no crash, no huge allocation.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "app/geometry/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  (void)fabmark::geometry::parse_ply(bytes, "fuzz.ply");
  (void)fabmark::geometry::parse_obj(bytes, "fuzz.obj");
  (void)fabmark::geometry::parse_stl(bytes, "fuzz.stl");
  return 0;
}
