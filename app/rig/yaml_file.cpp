// SPDX-License-Identifier: MIT
#include "app/rig/yaml_file.hpp"

#include <strings.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <string_view>
#include <vector>

#include "platform/atomic_file.hpp"
#include "platform/child_deadline.hpp"

namespace fabmark::yaml {
namespace {

bool blank(const std::string& text) {
  return std::all_of(text.begin(), text.end(), [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; });
}

// Levenshtein distance, for "did you mean" on a misspelt key.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

bool opencv_matrix_is_sound(const cv::FileNode& n, std::size_t max_elements) {
  if (!n.isMap()) return false;
  const cv::FileNode rows = n["rows"], cols = n["cols"], dt = n["dt"], data = n["data"];
  if (!rows.isInt() || !cols.isInt() || !dt.isString() || !data.isSeq()) return false;
  const long long r = static_cast<int>(rows), c = static_cast<int>(cols);
  const std::string type = static_cast<std::string>(dt);
  if (type.size() != 1 || std::string_view("ucwsifd").find(type[0]) == std::string_view::npos) return false;
  if (r < 1 || c < 1 || static_cast<unsigned long long>(r) * static_cast<unsigned long long>(c) > max_elements)
    return false;
  return data.size() == static_cast<std::size_t>(r * c);
}

std::size_t first_non_text_line(std::string_view text) noexcept {
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') ++line;
    if (c < 0x80) {
      if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') return line;
      if (c == 0x7f) return line;
      ++i;
      continue;
    }
    // A UTF-8 sequence: its lead byte says how many continuation bytes follow.
    const std::size_t extra = c >= 0xc2 && c <= 0xdf ? 1 : c >= 0xe0 && c <= 0xef ? 2 : c >= 0xf0 && c <= 0xf4 ? 3 : 0;
    if (extra == 0 || i + extra >= text.size()) return line;  // not a lead byte, or cut short
    for (std::size_t k = 1; k <= extra; ++k)
      if ((static_cast<unsigned char>(text[i + k]) & 0xc0) != 0x80) return line;
    i += extra + 1;
  }
  return 0;
}

std::size_t misplaced_directive_line(std::string_view text) noexcept {
  std::size_t line = 1;
  for (std::size_t at = 0; at < text.size(); ++line) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    std::size_t first = at;
    while (first < end && (text[first] == ' ' || text[first] == '\t')) ++first;
    if (line > 1 && first < end && text[first] == '%') return line;
    at = end + 1;
  }
  return 0;
}

Status opencv_parse_ends(const std::string& text, std::string_view name) {
  // OpenCV reads 16 MB of YAML in 0.26 s on the development machine (16 ns per
  // byte) and a Cortex-A72 is about 4x slower: 2 s plus 250 ms per MB is over 20x
  // the longest honest parse of any size, and under libFuzzer's 10 s timeout for
  // the fuzzers' small inputs.
  const auto deadline = std::chrono::milliseconds(2000 + static_cast<long long>(text.size() >> 12));
  const auto parse = [&text] {
    cv::FileStorage fs;
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  };
  auto outcome = run_in_child_within(deadline, parse);
  if (!outcome) return Status(outcome.status()).prefix("%.*s: ", static_cast<int>(name.size()), name.data());
  if (*outcome == ChildOutcome::timed_out) {
    return Status::error(ErrorCode::parse_error,
                         "%.*s: OpenCV's YAML parser did not finish within %.1f s on this file (it loops for ever on "
                         "some malformed text): check the indentation, and that '---', '%%' and '#' stand where YAML "
                         "allows them",
                         static_cast<int>(name.size()), name.data(), static_cast<double>(deadline.count()) / 1000.0);
  }
  return Status::ok();
}

namespace {

bool digits(std::string_view s) noexcept {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// What OpenCV's YAML parser gets wrong on a line a person writes, "key: value"
// with a plain value, put right before it sees the text (the line count stays, so
// its messages still name the right line):
//  - a trailing "# comment" is kept as part of a plain string value: it is removed;
//  - three or more dot-separated runs of digits (an IPv4 address, a version) are
//    read as a number that stops at the second dot ("Incorrect indentation"), and
//  - a colon inside the value (a /dev/v4l/by-path link names the USB port as
//    "usb-0:1.1:1.0") is taken for a nested key: both are quoted.
bool misread_plain_value(std::string_view v) noexcept {
  if (v.find(':') != std::string_view::npos) return true;
  int runs = 0;
  for (std::size_t a = 0; a <= v.size();) {
    const std::size_t dot = std::min(v.find('.', a), v.size());
    if (!digits(v.substr(a, dot - a))) return false;
    ++runs;
    a = dot + 1;
  }
  return runs >= 3;
}

// Quoted, a flow collection, a tag, an anchor, an alias or a block scalar: not plain.
bool plain(std::string_view v) noexcept {
  return !v.empty() && std::string_view("\"'{[!&*|>#").find(v.front()) == std::string_view::npos;
}

std::string quote_misread_values(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + start, end - start);
    start = end + 1;
    const std::size_t colon = line.find(": ");
    const std::size_t hash = line.find('#');
    if (colon != std::string_view::npos && (hash == std::string_view::npos || hash > colon)) {
      // The value runs to the end of the line or to a comment (a '#' after a blank).
      std::size_t stop = line.size();
      for (std::size_t i = colon + 2; i < line.size(); ++i)
        if (line[i] == '#' && (line[i - 1] == ' ' || line[i - 1] == '\t')) {
          stop = i;
          break;
        }
      const std::string_view value = line.substr(colon + 2, stop - colon - 2);
      const std::size_t first = value.find_first_not_of(" \t");
      if (first != std::string_view::npos) {
        const std::size_t last = value.find_last_not_of(" \t\r");
        const std::string_view v = value.substr(first, last - first + 1);
        const bool is_plain = plain(v);
        const bool quote = is_plain && misread_plain_value(v);
        if (is_plain && (quote || stop < line.size())) {
          out.append(line.substr(0, colon + 2 + first));
          if (quote) out += '"';
          for (const char c : v) {
            if (quote && (c == '"' || c == '\\')) out += '\\';
            out += c;
          }
          if (quote) out += '"';
          if (end < text.size()) out += '\n';
          continue;
        }
      }
    }
    out.append(line);
    if (end < text.size()) out += '\n';
  }
  return out;
}

}  // namespace

Status parse_yaml(const std::string& text_given, const std::string& name, cv::FileStorage& fs) {
  const std::string text = quote_misread_values(text_given);
  if (blank(text)) return Status::error(ErrorCode::parse_error, "%s: the file is empty (expected YAML)", name.c_str());
  // OpenCV insists on its "%YAML:1.0" directive; a hand-written file rarely has it.
  const std::string with_header = text.rfind("%YAML", 0) == 0 ? text : "%YAML:1.0\n---\n" + text;
  if (const std::size_t bad = first_non_text_line(text); bad > 0) {
    return Status::error(ErrorCode::parse_error,
                         "%s: line %zu: not text (a control character or a byte that is not UTF-8)", name.c_str(), bad);
  }
  if (const std::size_t bad = misplaced_directive_line(text.rfind("%YAML", 0) == 0 ? text : "\n" + text); bad > 0) {
    return Status::error(ErrorCode::parse_error, "%s: line %zu: a '%%' directive is allowed on the first line only",
                         name.c_str(), text.rfind("%YAML", 0) == 0 ? bad : bad - 1);
  }
  FABMARK_TRY(opencv_parse_ends(with_header, name));
  try {
    if (!fs.open(with_header, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML)) {
      return Status::error(ErrorCode::parse_error, "%s: not a YAML file cv::FileStorage can read", name.c_str());
    }
  } catch (const cv::Exception& e) {
    // e.msg is the parser's own sentence ("... : Missing ':'" with the line).
    return Status::error(ErrorCode::parse_error, "%s: YAML syntax error: %s", name.c_str(), e.msg.c_str());
  } catch (const std::exception& e) {
    // Found by fuzz_rig_reader: OpenCV's parser lets a std::length_error out of
    // some malformed files (a string it sizes from garbage).
    return Status::error(ErrorCode::parse_error, "%s: YAML the parser cannot read (%s)", name.c_str(), e.what());
  }
  if (!fs.root().isMap()) {
    return Status::error(ErrorCode::parse_error, "%s: expected a YAML map of keys at the top level", name.c_str());
  }
  return Status::ok();
}

Status open_yaml(const std::string& path, std::size_t max_bytes, cv::FileStorage& fs) {
  auto text = read_file(path, max_bytes);
  if (!text) return text.status();
  return parse_yaml(*text, path, fs);
}

Fields::Fields(std::string file, const cv::FileNode& node, std::string where)
    : file_(std::move(file)), node_(node), where_(std::move(where)) {}

// OpenCV asserts (throws) when a key is looked up below a node that is not a map
// (a block given as a number or a list): read that as "no such key", and the
// caller's "missing" or "expected a map" names it.
cv::FileNode Fields::at(const char* key) const { return node_.isMap() ? node_[key] : cv::FileNode(); }

bool Fields::has(const char* key) const { return !at(key).empty(); }

Fields Fields::child(const char* key) const { return Fields(file_, at(key), path_of(key)); }

std::string Fields::path_of(const char* key) const { return where_.empty() ? key : where_ + "/" + key; }

Status Fields::error(ErrorCode code, const char* key, const char* format, ...) const {
  char text[Status::kMessageCapacity];
  va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof text, format, args);
  va_end(args);
  return Status::error(code, "%s: %s: %s", file_.c_str(), path_of(key).c_str(), text);
}

Status Fields::number(const char* key, double lo, double hi, double& out, Need need) const {
  const cv::FileNode n = at(key);
  if (n.empty()) {
    return need == Need::required ? error(ErrorCode::not_found, key, "missing (a number from %g to %g)", lo, hi)
                                  : Status::ok();
  }
  if (!n.isReal() && !n.isInt()) return error(ErrorCode::parse_error, key, "expected a number from %g to %g", lo, hi);
  const double v = static_cast<double>(n);
  if (!(v >= lo && v <= hi)) return error(ErrorCode::out_of_range, key, "%g is outside %g to %g", v, lo, hi);
  out = v;
  return Status::ok();
}

Status Fields::integer(const char* key, long long lo, long long hi, int& out, Need need) const {
  const cv::FileNode n = at(key);
  if (n.empty()) {
    return need == Need::required ? error(ErrorCode::not_found, key, "missing (an integer from %lld to %lld)", lo, hi)
                                  : Status::ok();
  }
  const double v = n.isInt() || n.isReal() ? static_cast<double>(n) : std::nan("");
  if (!(v == std::floor(v))) return error(ErrorCode::parse_error, key, "expected an integer from %lld to %lld", lo, hi);
  if (v < static_cast<double>(lo) || v > static_cast<double>(hi))
    return error(ErrorCode::out_of_range, key, "%g is outside %lld to %lld", v, lo, hi);
  out = static_cast<int>(v);
  return Status::ok();
}

Status Fields::text(const char* key, std::string& out, Need need) const {
  const cv::FileNode n = at(key);
  if (n.empty()) return need == Need::required ? error(ErrorCode::not_found, key, "missing (a string)") : Status::ok();
  if (!n.isString()) return error(ErrorCode::parse_error, key, "expected a string");
  out = static_cast<std::string>(n);
  return Status::ok();
}

Status Fields::flag(const char* key, bool& out, Need need) const {
  const cv::FileNode n = at(key);
  if (n.empty()) return need == Need::required ? error(ErrorCode::not_found, key, "missing (0 or 1)") : Status::ok();
  if (n.isInt() && (static_cast<int>(n) == 0 || static_cast<int>(n) == 1)) {
    out = static_cast<int>(n) == 1;
    return Status::ok();
  }
  if (n.isString()) {
    const std::string s = static_cast<std::string>(n);
    for (const char* yes : {"true", "yes", "on"})
      if (strcasecmp(s.c_str(), yes) == 0) return out = true, Status::ok();
    for (const char* no : {"false", "no", "off"})
      if (strcasecmp(s.c_str(), no) == 0) return out = false, Status::ok();
  }
  return error(ErrorCode::parse_error, key, "expected 0 or 1 (or true/false, yes/no, on/off)");
}

Status Fields::matrix(const char* key, int rows, int cols, cv::Mat& out, Need need) const {
  const cv::FileNode n = at(key);
  if (n.empty()) {
    if (need == Need::optional) return Status::ok();
    return error(ErrorCode::not_found, key, "missing (a %dx%d matrix)", rows, cols);
  }
  cv::Mat m;
  if (n.isSeq()) {
    std::vector<double> v;
    for (const auto& e : n) v.push_back(e.isReal() || e.isInt() ? static_cast<double>(e) : std::nan(""));
    if (static_cast<int>(v.size()) == rows * cols) m = cv::Mat(v, true).reshape(1, rows);
  } else if (opencv_matrix_is_sound(n, static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols))) {
    try {
      n >> m;
    } catch (const cv::Exception&) {
      m.release();
    }
  }
  if (m.empty() || m.total() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {
    return error(ErrorCode::parse_error, key, "expected a %dx%d matrix (%d numbers)", rows, cols, rows * cols);
  }
  m.convertTo(out, CV_64F);
  out = out.reshape(1, rows);
  if (!cv::checkRange(out)) return error(ErrorCode::invalid_argument, key, "values must be finite numbers");
  return Status::ok();
}

Status Fields::only_keys(std::span<const char* const> known) const {
  if (!node_.isMap()) return Status::ok();
  for (const std::string& key : node_.keys()) {
    if (std::any_of(known.begin(), known.end(), [&](const char* k) { return key == k; })) continue;
    const char* nearest = nullptr;
    std::size_t best = 1000;
    for (const char* k : known) {
      const std::size_t d = edit_distance(key, k);
      if (d < best) best = d, nearest = k;
    }
    if (nearest != nullptr && best <= std::max<std::size_t>(2, key.size() / 3))
      return error(ErrorCode::invalid_argument, key.c_str(), "unknown key; did you mean '%s'?", nearest);
    return error(ErrorCode::invalid_argument, key.c_str(), "unknown key");
  }
  return Status::ok();
}

namespace {

std::string type_text(const Key& k) {
  std::string t;
  switch (k.type) {
    case KeyType::text: return "text";
    case KeyType::flag: return "`true` / `false`";
    case KeyType::map: return "map";
    case KeyType::matrix: return "opencv-matrix";
    case KeyType::number: t = "number"; break;
    case KeyType::integer: t = "integer"; break;
    case KeyType::vector3: t = "`[x, y, z]`"; break;
    case KeyType::map_list: t = "sequence of maps"; break;
  }
  if (k.range.any()) return t;
  char range[80];
  const char* form = k.type == KeyType::vector3 ? ", each %g to %g" : ", %g to %g";
  if (k.type == KeyType::integer) form = ", %.0f to %.0f";  // 1073741824, not 1.07374e+09
  std::snprintf(range, sizeof range, form, k.range.lo, k.range.hi);
  return t + range;
}

// The key's name below its parent: "period_s" of "trajectory/period_s".
const char* leaf(const Key& k) {
  const char* name = k.path;
  for (const char* c = k.path; *c != '\0'; ++c)
    if (*c == '/' || *c == '.') name = c + 1;
  return name;
}

}  // namespace

std::string key_table(std::span<const Key> keys) {
  std::string t = "| key | type | default | meaning |\n|---|---|---|---|\n";
  for (const Key& k : keys)
    t += std::string("| `") + k.path + "` | " + type_text(k) + " | " + k.fallback + " | " + k.meaning + " |\n";
  return t;
}

const Key& key_at(std::span<const Key> keys, std::string_view path) {
  for (const Key& k : keys)
    if (path == k.path) return k;
  std::fprintf(stderr, "yaml::key_at: '%.*s' is not in the schema\n", static_cast<int>(path.size()), path.data());
  std::abort();
}

Status Fields::number(const Key& k, double& out, Need need) const {
  if (k.range.any())
    return number(leaf(k), -std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), out, need);
  return number(leaf(k), k.range.lo, k.range.hi, out, need);
}

Status Fields::integer(const Key& k, int& out, Need need) const {
  const double lo = k.range.any() ? std::numeric_limits<int>::min() : k.range.lo;
  const double hi = k.range.any() ? std::numeric_limits<int>::max() : k.range.hi;
  return integer(leaf(k), static_cast<long long>(lo), static_cast<long long>(hi), out, need);
}

Status Fields::vector3(const Key& k, std::array<double, 3>& out, Need need) const {
  const char* key = leaf(k);
  if (!has(key) && need == Need::optional) return Status::ok();
  cv::Mat v;
  FABMARK_TRY(matrix(key, 1, 3, v, need));  // three finite numbers
  std::array<double, 3> read{};
  for (int i = 0; i < 3; ++i) {
    read[static_cast<std::size_t>(i)] = v.at<double>(0, i);
    const double x = read[static_cast<std::size_t>(i)];
    if (!k.range.any() && !(x >= k.range.lo && x <= k.range.hi))
      return error(ErrorCode::out_of_range, key, "element %d, %g, is outside %g to %g", i, x, k.range.lo, k.range.hi);
  }
  out = read;
  return Status::ok();
}

std::vector<const char*> keys_under(std::span<const Key> keys, std::string_view parent) {
  std::vector<const char*> names;
  for (const Key& k : keys) {
    const std::string_view path = k.path;
    if (path.substr(0, parent.size()) != parent) continue;
    const std::string_view rest = path.substr(parent.size());
    // Only the keys directly under `parent`.
    if (rest.find_first_of("/.[") != std::string_view::npos) continue;
    names.push_back(k.path + parent.size());
  }
  return names;
}

}  // namespace fabmark::yaml
