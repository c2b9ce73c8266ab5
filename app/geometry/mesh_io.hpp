// SPDX-License-Identifier: MIT
// Mesh files: PLY (ascii and binary little endian), OBJ and STL (ascii and binary)
// in; PLY (binary little endian), OBJ and binary STL out. PLY carries per-vertex colour (uchar
// red, green, blue) both ways; the OBJ reader keeps texture coordinates (vt). Readers treat the file as hostile:
// every count is checked against the bytes that remain before anything is
// reserved, every index against the vertex count, every coordinate for NaN, and
// every error names the file, the element and what was expected.
#pragma once

#include <string>
#include <string_view>

#include "app/geometry/mesh.hpp"
#include "platform/status.hpp"

namespace fabmark::geometry {

enum class MeshFormat { ply, obj, stl };

// The format a path names by its extension (.ply, .obj, .stl; case-insensitive);
// any other extension, or none, is refused with the list of those written.
Result<MeshFormat> mesh_format_for_writing(const std::string& path);

// Picks the reader by extension (.ply, .obj, .stl; case-insensitive).
Result<TriangleMesh> read_mesh(const std::string& path);

// Picks the writer by extension, as mesh_format_for_writing.
Status write_mesh(const std::string& path, const TriangleMesh& mesh);
// Before the work that makes a mesh: its extension is one fabmark writes and the
// destination is writable and a regular file or absent (platform/file_kind.hpp).
Status check_mesh_output(const std::string& path);

// Parsers over bytes already in memory; `name` is used in messages.
Result<TriangleMesh> parse_ply(std::string_view bytes, std::string_view name);
Result<TriangleMesh> parse_obj(std::string_view bytes, std::string_view name);
Result<TriangleMesh> parse_stl(std::string_view bytes, std::string_view name);

// Written atomically (temporary file, fsync, rename).
Status write_ply(const std::string& path, const TriangleMesh& mesh);
Status write_obj(const std::string& path, const TriangleMesh& mesh);
// Binary STL: 80-byte header, triangle count, per triangle its unit normal and corners.
std::string encode_stl(const TriangleMesh& mesh);
Status write_stl(const std::string& path, const TriangleMesh& mesh);

}  // namespace fabmark::geometry
