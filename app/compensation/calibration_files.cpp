// SPDX-License-Identifier: MIT
#include "app/compensation/calibration_files.hpp"

#include <cstdint>
#include <cstring>
#include <vector>

#include "platform/atomic_file.hpp"

namespace fabmark::compensation {
namespace {

constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kByteOrder = 0x01020304;
constexpr char kPixelMapMagic[8] = {'F', 'M', 'P', 'X', 'M', 'A', 'P', '\0'};
constexpr char kColourMixingMagic[8] = {'F', 'M', 'C', 'O', 'L', 'M', 'I', 'X'};
constexpr std::int32_t kMaxSide = 16384;  // no camera or projector is larger; bounds what a bad file can ask for

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    const auto* b = reinterpret_cast<const unsigned char*>(&v);
    bytes_.insert(bytes_.end(), b, b + sizeof(T));
  }
  template <typename T>
  void put_array(const std::vector<T>& v) {
    const auto* b = reinterpret_cast<const unsigned char*>(v.data());
    bytes_.insert(bytes_.end(), b, b + v.size() * sizeof(T));
  }
  void put_magic(const char (&m)[8]) { bytes_.insert(bytes_.end(), m, m + 8); }
  [[nodiscard]] const std::vector<unsigned char>& bytes() const { return bytes_; }

 private:
  std::vector<unsigned char> bytes_;
};

class Reader {
 public:
  Reader(const std::string& path, const std::string& bytes) : path_(path), bytes_(bytes) {}
  template <typename T>
  Status get(T& v, const char* field) {
    if (bytes_.size() - offset_ < sizeof(T)) return truncated(field);
    std::memcpy(&v, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return Status::ok();
  }
  template <typename T>
  Status get_array(std::vector<T>& v, std::size_t count, const char* field) {
    if ((bytes_.size() - offset_) / sizeof(T) < count) return truncated(field);
    v.resize(count);
    std::memcpy(v.data(), bytes_.data() + offset_, count * sizeof(T));
    offset_ += count * sizeof(T);
    return Status::ok();
  }
  Status header(const char (&magic)[8], const char* kind) {
    if (bytes_.size() < 16 || std::memcmp(bytes_.data(), magic, 8) != 0) {
      return Status::error(ErrorCode::parse_error, "%s: not a fabmark %s file (bad magic)", path_.c_str(), kind);
    }
    offset_ = 8;
    std::uint32_t version = 0, order = 0;
    FABMARK_TRY(get(version, "version"));
    FABMARK_TRY(get(order, "byte order"));
    if (order != kByteOrder)
      return Status::error(ErrorCode::unsupported, "%s: written with the other byte order", path_.c_str());
    if (version != kVersion)
      return Status::error(ErrorCode::unsupported, "%s: version %u; this build reads version %u", path_.c_str(),
                           version, kVersion);
    return Status::ok();
  }
  Status size(std::int32_t& w, std::int32_t& h, const char* what) {
    FABMARK_TRY(get(w, what));
    FABMARK_TRY(get(h, what));
    if (w <= 0 || h <= 0 || w > kMaxSide || h > kMaxSide) {
      return Status::error(ErrorCode::out_of_range, "%s: field '%s': %dx%d; expected 1..%d on each side", path_.c_str(),
                           what, w, h, kMaxSide);
    }
    return Status::ok();
  }
  Status finish() const {
    if (offset_ != bytes_.size())
      return Status::error(ErrorCode::parse_error, "%s: %zu unexpected bytes after the data", path_.c_str(),
                           bytes_.size() - offset_);
    return Status::ok();
  }

 private:
  Status truncated(const char* field) const {
    return Status::error(ErrorCode::parse_error, "%s: field '%s': file ends early (at byte %zu of %zu)", path_.c_str(),
                         field, offset_, bytes_.size());
  }
  const std::string& path_;
  const std::string& bytes_;
  std::size_t offset_ = 0;
};

}  // namespace

Status write_pixel_map(const std::string& path, const PixelMap& map) {
  Status valid = map.validate();
  if (!valid) return valid.prefix("%s: ", path.c_str());
  Writer w;
  w.put_magic(kPixelMapMagic);
  w.put(kVersion);
  w.put(kByteOrder);
  w.put(static_cast<std::int32_t>(map.camera_width));
  w.put(static_cast<std::int32_t>(map.camera_height));
  w.put(static_cast<std::int32_t>(map.projector_width));
  w.put(static_cast<std::int32_t>(map.projector_height));
  w.put_array(map.projector_of_camera);
  w.put_array(map.camera_of_projector);
  return write_file_atomic(path, std::span<const unsigned char>(w.bytes()));
}

Result<PixelMap> read_pixel_map(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.status();
  Reader r(path, *bytes);
  FABMARK_TRY(r.header(kPixelMapMagic, "pixel map"));
  PixelMap map;
  std::int32_t cw = 0, ch = 0, pw = 0, ph = 0;
  FABMARK_TRY(r.size(cw, ch, "camera size"));
  FABMARK_TRY(r.size(pw, ph, "projector size"));
  map.camera_width = cw;
  map.camera_height = ch;
  map.projector_width = pw;
  map.projector_height = ph;
  FABMARK_TRY(r.get_array(map.projector_of_camera, static_cast<std::size_t>(cw) * static_cast<std::size_t>(ch),
                          "projector_of_camera"));
  FABMARK_TRY(r.get_array(map.camera_of_projector, static_cast<std::size_t>(pw) * static_cast<std::size_t>(ph),
                          "camera_of_projector"));
  FABMARK_TRY(r.finish());
  Status valid = map.validate();
  if (!valid) return valid.prefix("%s: ", path.c_str());
  return map;
}

Status write_colour_mixing(const std::string& path, const ColourMixing& mixing) {
  Status valid = mixing.validate();
  if (!valid) return valid.prefix("%s: ", path.c_str());
  Writer w;
  w.put_magic(kColourMixingMagic);
  w.put(kVersion);
  w.put(kByteOrder);
  w.put(static_cast<std::int32_t>(mixing.width));
  w.put(static_cast<std::int32_t>(mixing.height));
  w.put(mixing.plane_distance_mm);
  std::vector<float> v(9 * mixing.V.size()), e(3 * mixing.E.size());
  for (std::size_t i = 0; i < mixing.V.size(); ++i) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        v[9 * i + 3 * static_cast<std::size_t>(r) + static_cast<std::size_t>(c)] = mixing.V[i](r, c);
      e[3 * i + static_cast<std::size_t>(r)] = mixing.E[i][r];
    }
  }
  w.put_array(v);
  w.put_array(e);
  w.put_array(mixing.distance_mm);
  w.put_array(mixing.valid);
  return write_file_atomic(path, std::span<const unsigned char>(w.bytes()));
}

Result<ColourMixing> read_colour_mixing(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.status();
  Reader r(path, *bytes);
  FABMARK_TRY(r.header(kColourMixingMagic, "colour mixing"));
  ColourMixing m;
  std::int32_t w = 0, h = 0;
  FABMARK_TRY(r.size(w, h, "camera size"));
  m.width = w;
  m.height = h;
  FABMARK_TRY(r.get(m.plane_distance_mm, "plane distance"));
  const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<float> v, e;
  FABMARK_TRY(r.get_array(v, 9 * n, "V"));
  FABMARK_TRY(r.get_array(e, 3 * n, "E"));
  FABMARK_TRY(r.get_array(m.distance_mm, n, "distance"));
  FABMARK_TRY(r.get_array(m.valid, n, "valid"));
  FABMARK_TRY(r.finish());
  m.V.resize(n);
  m.E.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    m.V[i] = Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(&v[9 * i]);
    m.E[i] = Eigen::Map<const Eigen::Vector3f>(&e[3 * i]);
  }
  Status valid = m.validate();
  if (!valid) return valid.prefix("%s: ", path.c_str());
  return m;
}

}  // namespace fabmark::compensation
