// SPDX-License-Identifier: MIT
#include "app/compensation/texture_file.hpp"

#include <algorithm>
#include <cctype>
#include <string_view>
#include <vector>

#include "app/geometry/text_scanner.hpp"
#include "platform/atomic_file.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::compensation {
namespace {

// Material files are a few kB and an OBJ a few MB; beyond 64 MiB it is not a model
// a projection appliance shows.
constexpr std::size_t kMaxTextBytes = std::size_t{64} << 20;

bool is_image_extension(const std::string& ext) { return ext == "png" || ext == "jpg" || ext == "jpeg"; }

// `name` as written inside `file`: relative to the folder `file` is in.
std::string beside(const std::string& file, std::string_view name) {
  if (!name.empty() && name.front() == '/') return std::string(name);
  const auto slash = file.find_last_of('/');
  return slash == std::string::npos ? std::string(name) : file.substr(0, slash + 1) + std::string(name);
}

Result<std::string> read_text(const std::string& path) { return read_file(path, kMaxTextBytes); }

// The statement's keyword and the rest of the line (comments dropped).
struct Statement {
  std::string_view keyword;
  std::string_view rest;
};
Statement statement(std::string_view line) {
  if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
  line = geometry::trim(line);
  std::size_t k = 0;
  while (k < line.size() && !geometry::is_space(line[k])) ++k;
  return {line.substr(0, k), geometry::trim(line.substr(k))};
}

// map_Kd [-option values...] file: the file is the last word (options come first).
std::string_view map_file(std::string_view rest) {
  const auto space = rest.find_last_of(" \t");
  return space == std::string_view::npos ? rest : rest.substr(space + 1);
}

struct Material {
  std::string name;
  std::string map_kd;  // resolved against the MTL's folder; empty without one
};

Result<std::vector<Material>> read_mtl(const std::string& path) {
  auto text = read_text(path);
  if (!text) return text.status();
  std::vector<Material> materials;
  geometry::TextScanner sc(*text);
  std::string_view line;
  while (sc.next_line(line)) {
    const Statement s = statement(line);
    if (s.keyword == "newmtl") {
      materials.push_back({std::string(s.rest), {}});
    } else if (s.keyword == "map_Kd") {
      if (materials.empty())
        return Status::error(ErrorCode::parse_error, "%s line %zu: map_Kd before any newmtl", path.c_str(),
                             sc.line_number());
      if (s.rest.empty())
        return Status::error(ErrorCode::parse_error, "%s line %zu: map_Kd names no file", path.c_str(),
                             sc.line_number());
      materials.back().map_kd = beside(path, map_file(s.rest));
    }
  }
  return materials;
}

Result<std::string> image_of_mtl(const std::string& path) {
  auto materials = read_mtl(path);
  if (!materials) return materials.status();
  for (const Material& m : *materials)
    if (!m.map_kd.empty()) return m.map_kd;
  return Status::error(ErrorCode::not_found, "%s: no material has a diffuse map (map_Kd); add 'map_Kd IMAGE.png'",
                       path.c_str());
}

Result<std::string> image_of_obj(const std::string& path) {
  auto text = read_text(path);
  if (!text) return text.status();
  std::vector<std::string> libraries;
  std::string used;  // the first material the faces use
  geometry::TextScanner sc(*text);
  std::string_view line;
  while (sc.next_line(line)) {
    const Statement s = statement(line);
    if (s.keyword == "mtllib") {
      std::string_view rest = s.rest;  // one or more file names
      while (!rest.empty()) {
        std::size_t k = 0;
        while (k < rest.size() && !geometry::is_space(rest[k])) ++k;
        libraries.push_back(beside(path, rest.substr(0, k)));
        rest = geometry::trim(rest.substr(k));
      }
    } else if (s.keyword == "usemtl" && used.empty()) {
      used = std::string(s.rest);
    }
  }
  if (libraries.empty())
    return Status::error(ErrorCode::not_found, "%s: names no material library (mtllib), so no image to show",
                         path.c_str());
  for (const std::string& lib : libraries) {
    auto materials = read_mtl(lib);
    if (!materials) return Status(materials.status()).prefix("%s: mtllib: ", path.c_str());
    for (const Material& m : *materials) {
      if (!used.empty() && m.name != used) continue;
      if (m.map_kd.empty())
        return Status::error(ErrorCode::not_found, "%s: material '%s' (in %s) has no diffuse map (map_Kd)",
                             path.c_str(), m.name.c_str(), lib.c_str());
      return m.map_kd;
    }
  }
  if (!used.empty())
    return Status::error(ErrorCode::not_found, "%s: material '%s' is in none of its mtllib files", path.c_str(),
                         used.c_str());
  return Status::error(ErrorCode::not_found, "%s: its materials have no diffuse map (map_Kd)", path.c_str());
}

}  // namespace

bool names_texture_file(const std::string& name) noexcept {
  const std::string ext = lower_extension(name);
  return is_image_extension(ext) || ext == "mtl" || ext == "obj";
}

Result<std::string> texture_image_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (is_image_extension(ext)) return path;
  if (ext == "mtl") return image_of_mtl(path);
  if (ext == "obj") return image_of_obj(path);
  return Status::error(ErrorCode::unsupported, "%s: a texture is a .png, .jpg or .jpeg image, or an .mtl or .obj file",
                       path.c_str());
}

}  // namespace fabmark::compensation
