// SPDX-License-Identifier: MIT
// PLY reader (Turk's format: header of elements and typed properties, then data).
// Texture coordinates per vertex go by several names in the wild: s, t (the
// usual), u, v, texture_u, texture_v, texture_s, texture_t; any pair is read into
// corner_uvs (OBJ convention, v up).
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "app/geometry/mesh_io.hpp"
#include "app/geometry/text_scanner.hpp"

namespace fabmark::geometry {
namespace {

enum class ScalarType { int8, uint8, int16, uint16, int32, uint32, float32, float64, invalid };

ScalarType scalar_type(std::string_view s) {
  if (s == "char" || s == "int8") return ScalarType::int8;
  if (s == "uchar" || s == "uint8") return ScalarType::uint8;
  if (s == "short" || s == "int16") return ScalarType::int16;
  if (s == "ushort" || s == "uint16") return ScalarType::uint16;
  if (s == "int" || s == "int32") return ScalarType::int32;
  if (s == "uint" || s == "uint32") return ScalarType::uint32;
  if (s == "float" || s == "float32") return ScalarType::float32;
  if (s == "double" || s == "float64") return ScalarType::float64;
  return ScalarType::invalid;
}

std::size_t scalar_size(ScalarType t) {
  switch (t) {
    case ScalarType::int8:
    case ScalarType::uint8: return 1;
    case ScalarType::int16:
    case ScalarType::uint16: return 2;
    case ScalarType::int32:
    case ScalarType::uint32:
    case ScalarType::float32: return 4;
    case ScalarType::float64: return 8;
    case ScalarType::invalid: return 0;
  }
  return 0;
}

struct Property {
  std::string name;
  ScalarType type = ScalarType::invalid;
  bool is_list = false;
  ScalarType count_type = ScalarType::invalid;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

// Binary little-endian cursor that never reads past the end.
class BinaryCursor {
 public:
  explicit BinaryCursor(std::string_view data) : data_(data) {}
  [[nodiscard]] std::size_t remaining() const { return data_.size() - pos_; }
  bool read(ScalarType t, double& out) {
    const std::size_t n = scalar_size(t);
    if (n == 0 || remaining() < n) return false;
    const char* p = data_.data() + pos_;
    pos_ += n;
    switch (t) {
      case ScalarType::int8: out = static_cast<std::int8_t>(p[0]); break;
      case ScalarType::uint8: out = static_cast<std::uint8_t>(p[0]); break;
      case ScalarType::int16: out = load<std::int16_t>(p); break;
      case ScalarType::uint16: out = load<std::uint16_t>(p); break;
      case ScalarType::int32: out = load<std::int32_t>(p); break;
      case ScalarType::uint32: out = load<std::uint32_t>(p); break;
      case ScalarType::float32: out = load<float>(p); break;
      case ScalarType::float64: out = load<double>(p); break;
      case ScalarType::invalid: return false;
    }
    return true;
  }

 private:
  template <typename T>
  static T load(const char* p) {
    T v;
    std::memcpy(&v, p, sizeof v);  // x86-64 and arm64 are little endian, as the file
    return v;
  }
  std::string_view data_;
  std::size_t pos_ = 0;
};

struct Header {
  bool binary = false;
  std::vector<Element> elements;
  std::size_t data_offset = 0;
};

Result<Header> parse_header(std::string_view bytes, std::string_view name) {
  Header h;
  TextScanner sc(bytes);
  auto fail = [&](const char* what) {
    return Status::error(ErrorCode::parse_error, "%.*s: PLY header line %zu: %s", static_cast<int>(name.size()),
                         name.data(), sc.line_number(), what);
  };
  std::string_view line;
  if (!sc.next_line(line) || trim(line) != "ply") return fail("expected the magic word 'ply' on the first line");
  bool have_format = false;
  for (;;) {
    if (!sc.next_line(line)) return fail("the header has no 'end_header' line");
    const auto words = split_words<8>(line);
    if (words.count == 0) continue;
    const std::string_view key = words.word[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") break;
    if (key == "format") {
      if (words.count < 3) return fail("'format' needs a type and a version");
      if (words.word[1] == "ascii") {
        h.binary = false;
      } else if (words.word[1] == "binary_little_endian") {
        h.binary = true;
      } else if (words.word[1] == "binary_big_endian") {
        return Status::error(ErrorCode::unsupported,
                             "%.*s: binary_big_endian PLY is not supported; convert to "
                             "binary_little_endian or ascii",
                             static_cast<int>(name.size()), name.data());
      } else {
        return fail("format must be ascii or binary_little_endian");
      }
      have_format = true;
    } else if (key == "element") {
      if (words.count != 3) return fail("'element' needs a name and a count");
      Element e;
      e.name = std::string(words.word[1]);
      const auto count = parse_uint64(words.word[2]);
      if (!count) return fail("the element count is not a whole number");
      e.count = *count;
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty()) return fail("'property' before any 'element'");
      Property p;
      if (words.count == 5 && words.word[1] == "list") {
        p.is_list = true;
        p.count_type = scalar_type(words.word[2]);
        p.type = scalar_type(words.word[3]);
        p.name = std::string(words.word[4]);
        if (p.count_type == ScalarType::invalid || p.count_type == ScalarType::float32 ||
            p.count_type == ScalarType::float64) {
          return fail("a list's count type must be an integer type");
        }
      } else if (words.count == 3) {
        p.type = scalar_type(words.word[1]);
        p.name = std::string(words.word[2]);
      } else {
        return fail("'property' must be 'property TYPE NAME' or 'property list CTYPE TYPE NAME'");
      }
      if (p.type == ScalarType::invalid) return fail("unknown property type");
      h.elements.back().properties.push_back(std::move(p));
    } else {
      return fail("unknown header keyword");
    }
  }
  if (!have_format) return fail("no 'format' line");
  h.data_offset = sc.position();
  return h;
}

}  // namespace

Result<TriangleMesh> parse_ply(std::string_view bytes, std::string_view name) {
  const int nl = static_cast<int>(name.size());
  if (bytes.empty()) return Status::error(ErrorCode::parse_error, "%.*s: the file is empty", nl, name.data());
  auto header = parse_header(bytes, name);
  if (!header) return header.status();
  const Header& h = *header;
  const std::string_view body = bytes.substr(h.data_offset);

  TriangleMesh mesh;
  std::vector<Eigen::Vector2f> vertex_uvs;  // per vertex, when the file has them
  BinaryCursor bin(body);
  TextScanner txt(body);
  std::string_view token;
  auto read_value = [&](ScalarType t, double& v) -> bool {
    if (h.binary) return bin.read(t, v);
    if (!txt.next_token(token)) return false;
    const auto d = parse_double(token);
    if (!d) return false;
    v = *d;
    return true;
  };
  auto remaining = [&]() { return h.binary ? bin.remaining() : txt.remaining(); };

  for (const Element& e : h.elements) {
    // The smallest a record can be: one byte per scalar and per list count (binary),
    // or two characters (digit + separator) per value (ascii). A count that cannot
    // fit in what is left is a lie, refused before we reserve anything.
    std::size_t min_record = 0;
    for (const auto& p : e.properties)
      min_record += h.binary ? (p.is_list ? scalar_size(p.count_type) : scalar_size(p.type)) : 2;
    if (min_record == 0) min_record = 1;
    if (e.count > remaining() / min_record) {
      return Status::error(ErrorCode::out_of_range,
                           "%.*s: element '%s' declares %llu entries, but only %zu bytes "
                           "follow (room for at most %zu)",
                           nl, name.data(), e.name.c_str(), static_cast<unsigned long long>(e.count), remaining(),
                           remaining() / min_record);
    }
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    if (is_vertex) {
      if (e.count > 0xffffffffull) {
        return Status::error(ErrorCode::out_of_range, "%.*s: more than 2^32 vertices", nl, name.data());
      }
      mesh.vertices.reserve(e.count);
    }
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, iidx = -1, ired = -1, igreen = -1, iblue = -1;
    int iu = -1, iv = -1;
    for (int k = 0; k < static_cast<int>(e.properties.size()); ++k) {
      const auto& pn = e.properties[static_cast<std::size_t>(k)].name;
      if (pn == "x") ix = k;
      if (pn == "y") iy = k;
      if (pn == "z") iz = k;
      if (pn == "nx") inx = k;
      if (pn == "ny") iny = k;
      if (pn == "nz") inz = k;
      if (pn == "red") ired = k;
      if (pn == "green") igreen = k;
      if (pn == "blue") iblue = k;
      if (pn == "s" || pn == "u" || pn == "texture_u" || pn == "texture_s") iu = k;
      if (pn == "t" || pn == "v" || pn == "texture_v" || pn == "texture_t") iv = k;
      if ((pn == "vertex_indices" || pn == "vertex_index") && e.properties[static_cast<std::size_t>(k)].is_list)
        iidx = k;
    }
    if (is_vertex && (ix < 0 || iy < 0 || iz < 0)) {
      return Status::error(ErrorCode::parse_error, "%.*s: element 'vertex' lacks property x, y or z", nl, name.data());
    }
    if (is_face && iidx < 0) {
      return Status::error(ErrorCode::parse_error, "%.*s: element 'face' has no list property 'vertex_indices'", nl,
                           name.data());
    }
    const bool with_normals = is_vertex && inx >= 0 && iny >= 0 && inz >= 0;
    if (with_normals) mesh.normals.reserve(e.count);
    const bool with_colours = is_vertex && ired >= 0 && igreen >= 0 && iblue >= 0;
    if (with_colours) mesh.colours.reserve(e.count);
    const bool with_uvs = is_vertex && iu >= 0 && iv >= 0;
    if (with_uvs) vertex_uvs.reserve(e.count);
    std::uint32_t polygon[64];
    for (std::uint64_t i = 0; i < e.count; ++i) {
      Eigen::Vector3f pos = Eigen::Vector3f::Zero(), nor = Eigen::Vector3f::Zero();
      std::array<std::uint8_t, 3> colour{};
      Eigen::Vector2f uv = Eigen::Vector2f::Zero();
      for (int k = 0; k < static_cast<int>(e.properties.size()); ++k) {
        const Property& p = e.properties[static_cast<std::size_t>(k)];
        double v = 0;
        if (p.is_list) {
          double count = 0;
          // The bound keeps the conversion below defined (an ASCII count can say 1e300).
          if (!read_value(p.count_type, count) || count < 0 || count != std::floor(count) || count > 4294967295.0) {
            return Status::error(ErrorCode::parse_error,
                                 "%.*s: element '%s' entry %llu: list '%s' has no valid count "
                                 "(file truncated?)",
                                 nl, name.data(), e.name.c_str(), static_cast<unsigned long long>(i), p.name.c_str());
          }
          const auto n = static_cast<std::size_t>(count);
          if (k == iidx && is_face && (n < 3 || n > 64)) {
            return Status::error(ErrorCode::parse_error, "%.*s: face %llu has %zu vertices; expected 3 to 64", nl,
                                 name.data(), static_cast<unsigned long long>(i), n);
          }
          for (std::size_t j = 0; j < n; ++j) {
            if (!read_value(p.type, v)) {
              return Status::error(ErrorCode::parse_error,
                                   "%.*s: element '%s' entry %llu: list '%s' ends early "
                                   "(file truncated?)",
                                   nl, name.data(), e.name.c_str(), static_cast<unsigned long long>(i), p.name.c_str());
            }
            if (k == iidx && is_face) {
              if (v < 0 || v >= static_cast<double>(mesh.vertices.size()) || v != std::floor(v)) {
                return Status::error(ErrorCode::out_of_range,
                                     "%.*s: face %llu refers to vertex %.0f; expected 0 to %zu", nl, name.data(),
                                     static_cast<unsigned long long>(i), v,
                                     mesh.vertices.empty() ? 0 : mesh.vertices.size() - 1);
              }
              polygon[j] = static_cast<std::uint32_t>(v);
            }
          }
          if (k == iidx && is_face) {
            for (std::size_t j = 1; j + 1 < n; ++j) mesh.triangles.push_back({polygon[0], polygon[j], polygon[j + 1]});
          }
          continue;
        }
        if (!read_value(p.type, v)) {
          return Status::error(ErrorCode::parse_error,
                               "%.*s: element '%s' entry %llu: property '%s' missing or not a "
                               "number (file truncated?)",
                               nl, name.data(), e.name.c_str(), static_cast<unsigned long long>(i), p.name.c_str());
        }
        if (is_vertex) {
          if ((k == ix || k == iy || k == iz) && !std::isfinite(v)) {
            return Status::error(ErrorCode::invalid_argument,
                                 "%.*s: vertex %llu: coordinate '%s' is not a finite "
                                 "number",
                                 nl, name.data(), static_cast<unsigned long long>(i), p.name.c_str());
          }
          if (k == ix) pos.x() = static_cast<float>(v);
          if (k == iy) pos.y() = static_cast<float>(v);
          if (k == iz) pos.z() = static_cast<float>(v);
          if (k == inx) nor.x() = static_cast<float>(v);
          if (k == iny) nor.y() = static_cast<float>(v);
          if (k == inz) nor.z() = static_cast<float>(v);
          if (k == iu || k == iv) {
            if (!std::isfinite(v)) {
              return Status::error(ErrorCode::invalid_argument,
                                   "%.*s: vertex %llu: texture coordinate '%s' is not a finite number", nl, name.data(),
                                   static_cast<unsigned long long>(i), p.name.c_str());
            }
            uv[k == iu ? 0 : 1] = static_cast<float>(v);
          }
          if (k == ired || k == igreen || k == iblue) {
            if (p.type != ScalarType::uint8 || v < 0 || v > 255 || v != std::floor(v)) {
              return Status::error(ErrorCode::invalid_argument,
                                   "%.*s: vertex %llu: colour '%s' must be a uchar from 0 to 255", nl, name.data(),
                                   static_cast<unsigned long long>(i), p.name.c_str());
            }
            colour[k == ired ? 0 : k == igreen ? 1 : 2] = static_cast<std::uint8_t>(v);
          }
        }
      }
      if (is_vertex) {
        mesh.vertices.push_back(pos);
        if (with_colours) mesh.colours.push_back(colour);
        if (with_uvs) vertex_uvs.push_back(uv);
        if (with_normals)
          mesh.normals.push_back(nor.allFinite() && nor.norm() > 0 ? Eigen::Vector3f(nor.normalized())
                                                                   : Eigen::Vector3f::UnitZ());
      }
    }
  }
  if (mesh.vertices.empty()) return Status::error(ErrorCode::parse_error, "%.*s: no vertices", nl, name.data());
  if (mesh.triangles.empty()) return Status::error(ErrorCode::parse_error, "%.*s: no faces", nl, name.data());
  if (!vertex_uvs.empty()) {  // face indices were checked against the vertex count
    mesh.corner_uvs.reserve(mesh.triangles.size());
    for (const Triangle& t : mesh.triangles)
      mesh.corner_uvs.push_back({vertex_uvs[t[0]], vertex_uvs[t[1]], vertex_uvs[t[2]]});
  }
  if (Status s = mesh.validate(); !s) return s.prefix("%.*s: ", nl, name.data());
  if (mesh.normals.empty()) mesh.compute_vertex_normals();
  return mesh;
}

}  // namespace fabmark::geometry
