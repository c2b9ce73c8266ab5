// SPDX-License-Identifier: MIT
// Marker layout files (YAML through cv::FileStorage; keys below and in app/markers/README.md):
// the mesh, each marker's centre, normal, tangent and size, and the inter-marker
// distance table of paper section 3.3, computed once when the layout is made and
// stored with it. Written atomically; the reader checks every key and names the
// file and the key in its message.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "app/markers/layout.hpp"
#include "app/rig/yaml_file.hpp"
#include "platform/status.hpp"

namespace fabmark::markers {

Result<std::string> encode_layout(const MarkerLayout& layout);
Status write_layout(const std::string& path, const MarkerLayout& layout);

Result<MarkerLayout> parse_layout(std::string_view text, std::string_view name);
Result<MarkerLayout> read_layout(const std::string& path);

// The file's keys, once: the reader refuses any other (naming the nearest), and
// the README's table is layout_file_table() (LayoutFile.TheReadmeTableIsTheSchemas).
// `path` is "key" at the top level, "markers[i].key" in a marker.
std::span<const yaml::Key> layout_file_keys();
std::string layout_file_table();  // Markdown: yaml::key_table

}  // namespace fabmark::markers
