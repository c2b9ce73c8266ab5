// SPDX-License-Identifier: MIT
// The one YAML opener and the typed field reads every fabmark file uses (rig file,
// daemon config, scene). Files are read size-limited (bad input never makes us
// allocate without bound) and parsed from memory; OpenCV's parse exceptions and
// assertions become a Status that names the file. Every field error names the
// file and the key's path, e.g. "rig.yaml: devices/ir_left/width: expected ...".
#pragma once

#include <array>
#include <cstddef>
#include <initializer_list>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "platform/status.hpp"

namespace fabmark::yaml {

// Opens `path` for reading. A file a person wrote without OpenCV's `%YAML:1.0`
// first line is read as YAML all the same; an empty file gets a message of ours.
Status open_yaml(const std::string& path, std::size_t max_bytes, cv::FileStorage& fs);
// The same from text already in memory; `name` is used in messages.
Status parse_yaml(const std::string& text, const std::string& name, cv::FileStorage& fs);

// Whether an `!!opencv-matrix` map can be handed to OpenCV's reader: integer rows
// and cols, a one-channel `dt`, and exactly rows x cols data values, at most
// `max_elements`. OpenCV allocates rows x cols before it looks at the data, so a
// header that lies would otherwise allocate without bound.
[[nodiscard]] bool opencv_matrix_is_sound(const cv::FileNode& n, std::size_t max_elements);

// The number (from 1) of the first line after the first whose first non-blank
// character is '%', or 0. A directive belongs before the document only, and
// OpenCV 4.6's parser loops for ever on some misplaced ones (found by
// fuzz_rig_reader: "  %YAML:1.0" indented, then "---" and a list item), so such
// text is refused before OpenCV sees it.
[[nodiscard]] std::size_t misplaced_directive_line(std::string_view text) noexcept;

// Where text stops being text: the line (from 1) of the first byte that is a
// control character (other than tab, CR, LF) or not part of valid UTF-8, or 0.
// fabmark's YAML files are text; OpenCV 4.6's parser loops for ever on some
// binary garbage (found by fuzz_layout_reader and fuzz_daemon_config_reader).
[[nodiscard]] std::size_t first_non_text_line(std::string_view text) noexcept;

// Whether OpenCV's parser returns on `text` (exactly what will be handed to
// cv::FileStorage): it is run once in a forked child under a deadline (see
// platform/child_deadline.hpp). OpenCV 4.6's YAML parser loops for ever on some
// malformed text (fuzz_rig_reader: an indented map line, then "1---", then a '#'),
// and there are several loops of that kind, so one refusal per shape would not
// close them. A timed-out parse is a parse_error naming `name`.
Status opencv_parse_ends(const std::string& text, std::string_view name);

enum class Need : bool { optional, required };

enum class KeyType { text, number, integer, flag, vector3, map, map_list, matrix };

// A range accepted, inclusive; {} (lo > hi) when the key has none.
struct Range {
  double lo = 1, hi = 0;
  [[nodiscard]] constexpr bool any() const noexcept { return lo > hi; }
};

// One key of a file kind's schema. The reader takes the key's name and range from
// its table, and the README's table is key_table() of it, tested equal: neither
// the documentation nor a second copy of a range can drift from what is read.
struct Key {
  const char* path;  // "key", "parent/key", or "list[i].key"
  KeyType type;
  Range range;           // of the value (number, integer), of each element (vector3), of the length (map_list)
  const char* fallback;  // what an absent key means ("required" when it must be there)
  const char* meaning;   // and what the reader checks beyond the type and the range
};
// Markdown: key, type (with the range), default, meaning.
std::string key_table(std::span<const Key> keys);
// The last component of each path under `parent` ("" for the top level; "trajectory/",
// "markers[i]."), for Fields::only_keys.
std::vector<const char*> keys_under(std::span<const Key> keys, std::string_view parent);
// The entry at `path`. Every path a reader asks for is in its table: one that is
// not is a programming error and aborts.
const Key& key_at(std::span<const Key> keys, std::string_view path);

// Typed reads below one map node. `where` is the node's key path ("" for the root).
class Fields {
 public:
  Fields(std::string file, const cv::FileNode& node, std::string where);

  [[nodiscard]] bool has(const char* key) const;
  // Empty when absent, or when this node is not a map.
  [[nodiscard]] cv::FileNode node(const char* key) const { return at(key); }
  [[nodiscard]] Fields child(const char* key) const;
  [[nodiscard]] const std::string& where() const noexcept { return where_; }
  [[nodiscard]] const std::string& file() const noexcept { return file_; }

  // Leaves `out` unchanged when the key is absent and optional.
  Status number(const char* key, double lo, double hi, double& out, Need need = Need::optional) const;
  Status integer(const char* key, long long lo, long long hi, int& out, Need need = Need::optional) const;
  Status text(const char* key, std::string& out, Need need = Need::optional) const;
  // 0/1, true/false, yes/no, on/off; anything else is refused (never "any string is true").
  Status flag(const char* key, bool& out, Need need = Need::optional) const;
  // The same with the key's name (its path's last component) and range from its
  // schema entry.
  Status number(const Key& k, double& out, Need need = Need::optional) const;
  Status integer(const Key& k, int& out, Need need = Need::optional) const;
  // Three finite numbers, each within the entry's range when it has one.
  Status vector3(const Key& k, std::array<double, 3>& out, Need need = Need::optional) const;
  // A rows x cols matrix: an `!!opencv-matrix` or a flat list of rows*cols numbers.
  // Values must be finite.
  Status matrix(const char* key, int rows, int cols, cv::Mat& out, Need need = Need::required) const;
  // Refuses a key that is not in `known`, naming the nearest known one.
  Status only_keys(std::initializer_list<const char*> known) const {
    return only_keys(std::span<const char* const>(known.begin(), known.size()));
  }
  Status only_keys(std::span<const char* const> known) const;

  // "FILE: WHERE/KEY: " + message, with `code`.
  [[gnu::format(printf, 4, 5)]] Status error(ErrorCode code, const char* key, const char* format, ...) const;

 private:
  [[nodiscard]] cv::FileNode at(const char* key) const;
  std::string path_of(const char* key) const;
  std::string file_;
  cv::FileNode node_;
  std::string where_;
};

}  // namespace fabmark::yaml
