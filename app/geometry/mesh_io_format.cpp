// SPDX-License-Identifier: MIT
// Mesh formats by file extension: which reader or writer a path gets.
#include <algorithm>
#include <cctype>
#include <string>

#include "app/geometry/mesh_io.hpp"
#include "platform/atomic_file.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::geometry {
namespace {

// The largest mesh file read: a few million triangles as ascii PLY fit.
constexpr std::size_t kMaxMeshFileBytes = std::size_t{2} << 30;

Result<MeshFormat> format_of(const std::string& path, const char* verb) {
  const std::string ext = lower_extension(path);
  if (ext == "ply") return MeshFormat::ply;
  if (ext == "obj") return MeshFormat::obj;
  if (ext == "stl") return MeshFormat::stl;
  if (ext.empty()) {
    return Status::error(ErrorCode::unsupported, "%s: no file extension; fabmark %s meshes as .ply, .obj or .stl",
                         path.c_str(), verb);
  }
  return Status::error(ErrorCode::unsupported, "%s: unknown mesh type '.%s'; fabmark %s meshes as .ply, .obj or .stl",
                       path.c_str(), ext.c_str(), verb);
}

}  // namespace

Result<MeshFormat> mesh_format_for_writing(const std::string& path) { return format_of(path, "writes"); }

Result<TriangleMesh> read_mesh(const std::string& path) {
  auto format = format_of(path, "reads");
  if (!format) return format.status();
  auto bytes = read_file(path, kMaxMeshFileBytes);
  if (!bytes) return bytes.status();
  switch (*format) {
    case MeshFormat::ply: return parse_ply(*bytes, path);
    case MeshFormat::obj: return parse_obj(*bytes, path);
    case MeshFormat::stl: return parse_stl(*bytes, path);
  }
  return Status::error(ErrorCode::internal, "%s: no reader for this mesh format", path.c_str());
}

Status check_mesh_output(const std::string& path) {
  auto format = mesh_format_for_writing(path);
  if (!format) return format.status();
  return check_output_file(path);
}

Status write_mesh(const std::string& path, const TriangleMesh& mesh) {
  auto format = mesh_format_for_writing(path);
  if (!format) return format.status();
  switch (*format) {
    case MeshFormat::ply: return write_ply(path, mesh);
    case MeshFormat::obj: return write_obj(path, mesh);
    case MeshFormat::stl: return write_stl(path, mesh);
  }
  return Status::error(ErrorCode::internal, "%s: no writer for this mesh format", path.c_str());
}

}  // namespace fabmark::geometry
