// SPDX-License-Identifier: MIT
// OBJ and STL readers, and the mesh writers.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "app/geometry/mesh_io.hpp"
#include "app/geometry/text_scanner.hpp"
#include "platform/atomic_file.hpp"

namespace fabmark::geometry {
namespace {

Result<TriangleMesh> finish(TriangleMesh mesh, std::string_view name) {
  const int nl = static_cast<int>(name.size());
  if (mesh.vertices.empty()) return Status::error(ErrorCode::parse_error, "%.*s: no vertices", nl, name.data());
  if (mesh.triangles.empty()) return Status::error(ErrorCode::parse_error, "%.*s: no faces", nl, name.data());
  if (Status s = mesh.validate(); !s) return s.prefix("%.*s: ", nl, name.data());
  if (mesh.normals.size() != mesh.vertices.size()) mesh.compute_vertex_normals();
  return mesh;
}

// STL stores each triangle's corners; identical corners are welded into one vertex
// so the mesh is indexed (and closed meshes stay watertight).
class VertexWelder {
 public:
  explicit VertexWelder(TriangleMesh& mesh) : mesh_(mesh) {}
  std::uint32_t add(const Eigen::Vector3f& p) {
    std::uint32_t bits[3];
    std::memcpy(bits, p.data(), sizeof bits);
    const std::uint64_t h = (static_cast<std::uint64_t>(bits[0]) * 73856093u) ^
                            (static_cast<std::uint64_t>(bits[1]) * 19349663u << 1) ^
                            (static_cast<std::uint64_t>(bits[2]) * 83492791u << 2);
    auto [it, end] = index_.equal_range(h);
    for (; it != end; ++it) {
      if (mesh_.vertices[it->second] == p) return it->second;
    }
    const auto i = static_cast<std::uint32_t>(mesh_.vertices.size());
    mesh_.vertices.push_back(p);
    index_.emplace(h, i);
    return i;
  }

 private:
  TriangleMesh& mesh_;
  std::unordered_multimap<std::uint64_t, std::uint32_t> index_;
};

}  // namespace

Result<TriangleMesh> parse_obj(std::string_view bytes, std::string_view name) {
  const int nl = static_cast<int>(name.size());
  if (bytes.empty()) return Status::error(ErrorCode::parse_error, "%.*s: the file is empty", nl, name.data());
  TriangleMesh mesh;
  TextScanner sc(bytes);
  std::string_view line;
  std::vector<std::uint32_t> polygon;
  std::vector<std::int64_t> polygon_uv;  // index into uvs per corner, -1 without one
  std::vector<Eigen::Vector2f> uvs;
  bool any_uv = false;
  // vn: kept as vertex normals when every corner names one and each vertex always
  // the same (a smooth mesh as exporters write it); otherwise recomputed.
  std::vector<Eigen::Vector3f> vns;
  std::vector<std::int64_t> vertex_vn;  // per vertex: its vn, -1 not yet seen
  bool vn_per_vertex = true;
  while (sc.next_line(line)) {
    const auto w = split_words<8>(line);
    if (w.count == 0 || w.word[0].front() == '#') continue;
    const auto key = w.word[0];
    if (key == "v") {
      if (w.count < 4) {
        return Status::error(ErrorCode::parse_error, "%.*s: line %zu: 'v' needs x y z", nl, name.data(),
                             sc.line_number());
      }
      Eigen::Vector3f p;
      for (int k = 0; k < 3; ++k) {
        const auto d = parse_double(w.word[static_cast<std::size_t>(k) + 1]);
        if (!d || !std::isfinite(*d)) {
          return Status::error(ErrorCode::invalid_argument,
                               "%.*s: line %zu: vertex coordinate '%.*s' is not a finite "
                               "number",
                               nl, name.data(), sc.line_number(),
                               static_cast<int>(w.word[static_cast<std::size_t>(k) + 1].size()),
                               w.word[static_cast<std::size_t>(k) + 1].data());
        }
        p(k) = static_cast<float>(*d);
      }
      mesh.vertices.push_back(p);
    } else if (key == "vn") {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      for (int k = 0; k < 3 && static_cast<std::size_t>(k) + 1 < w.count; ++k) {
        const auto d = parse_double(w.word[static_cast<std::size_t>(k) + 1]);
        n(k) = d && std::isfinite(*d) ? static_cast<float>(*d) : 0.f;
      }
      vns.push_back(n);
    } else if (key == "vt") {
      if (w.count < 3) {
        return Status::error(ErrorCode::parse_error, "%.*s: line %zu: 'vt' needs u v", nl, name.data(),
                             sc.line_number());
      }
      Eigen::Vector2f uv;
      for (int k = 0; k < 2; ++k) {
        const auto d = parse_double(w.word[static_cast<std::size_t>(k) + 1]);
        if (!d || !std::isfinite(*d)) {
          return Status::error(ErrorCode::invalid_argument, "%.*s: line %zu: texture coordinate is not a finite number",
                               nl, name.data(), sc.line_number());
        }
        uv(k) = static_cast<float>(*d);
      }
      uvs.push_back(uv);
    } else if (key == "f") {
      // Faces may have more corners than split_words stores: rescan the line.
      polygon.clear();
      polygon_uv.clear();
      TextScanner fs(line);
      std::string_view tok;
      fs.next_token(tok);  // "f"
      while (fs.next_token(tok)) {
        const auto slash = tok.find('/');
        const auto idx = parse_int64(tok.substr(0, slash));
        const auto nv = static_cast<std::int64_t>(mesh.vertices.size());
        if (!idx || *idx == 0 || *idx > nv || *idx < -nv) {
          return Status::error(ErrorCode::out_of_range,
                               "%.*s: line %zu: face corner '%.*s' is not a vertex index "
                               "between 1 and %lld (or -1 to -%lld)",
                               nl, name.data(), sc.line_number(), static_cast<int>(tok.size()), tok.data(),
                               static_cast<long long>(nv), static_cast<long long>(nv));
        }
        polygon.push_back(static_cast<std::uint32_t>(*idx > 0 ? *idx - 1 : nv + *idx));
        // v/vt, v/vt/vn or v//vn: the texture coordinate index, when there is one.
        std::int64_t uv_index = -1, vn_index = -1;
        if (slash != std::string_view::npos) {
          const auto rest = tok.substr(slash + 1);
          const auto second = rest.find('/');
          if (second != std::string_view::npos) {
            const auto n = parse_int64(rest.substr(second + 1));
            const auto nn = static_cast<std::int64_t>(vns.size());
            if (n && *n != 0 && *n <= nn && *n >= -nn) vn_index = *n > 0 ? *n - 1 : nn + *n;
          }
          const auto uv_text = rest.substr(0, rest.find('/'));
          if (!uv_text.empty()) {
            const auto t = parse_int64(uv_text);
            const auto nt = static_cast<std::int64_t>(uvs.size());
            if (!t || *t == 0 || *t > nt || *t < -nt) {
              return Status::error(ErrorCode::out_of_range,
                                   "%.*s: line %zu: face corner '%.*s' names texture coordinate outside 1 to %lld", nl,
                                   name.data(), sc.line_number(), static_cast<int>(tok.size()), tok.data(),
                                   static_cast<long long>(nt));
            }
            uv_index = *t > 0 ? *t - 1 : nt + *t;
            any_uv = true;
          }
        }
        polygon_uv.push_back(uv_index);
        const std::uint32_t v = polygon.back();
        if (vertex_vn.size() < mesh.vertices.size()) vertex_vn.resize(mesh.vertices.size(), -1);
        if (vn_index < 0 || (vertex_vn[v] >= 0 && vertex_vn[v] != vn_index)) vn_per_vertex = false;
        vertex_vn[v] = vn_index;
      }
      if (polygon.size() < 3) {
        return Status::error(ErrorCode::parse_error, "%.*s: line %zu: a face needs at least 3 corners", nl, name.data(),
                             sc.line_number());
      }
      for (std::size_t j = 1; j + 1 < polygon.size(); ++j) {
        mesh.triangles.push_back({polygon[0], polygon[j], polygon[j + 1]});
        auto uv_of = [&](std::size_t c) {
          return polygon_uv[c] >= 0 ? uvs[static_cast<std::size_t>(polygon_uv[c])] : Eigen::Vector2f(0, 0);
        };
        mesh.corner_uvs.push_back({uv_of(0), uv_of(j), uv_of(j + 1)});
      }
    }
    // o, g, s, usemtl, mtllib: not needed for geometry.
  }
  if (!any_uv) mesh.corner_uvs.clear();
  // finish() recomputes normals unless there is one per vertex, of unit length.
  if (vn_per_vertex && !mesh.triangles.empty() && vertex_vn.size() == mesh.vertices.size()) {
    mesh.normals.reserve(mesh.vertices.size());
    for (const std::int64_t i : vertex_vn) {
      const Eigen::Vector3f n = i >= 0 ? vns[static_cast<std::size_t>(i)] : Eigen::Vector3f::Zero();
      if (!(n.norm() > 1e-6f) || !n.allFinite()) {
        mesh.normals.clear();
        break;
      }
      mesh.normals.push_back(n.normalized());
    }
  }
  return finish(std::move(mesh), name);
}

Result<TriangleMesh> parse_stl(std::string_view bytes, std::string_view name) {
  const int nl = static_cast<int>(name.size());
  if (bytes.empty()) return Status::error(ErrorCode::parse_error, "%.*s: the file is empty", nl, name.data());
  TriangleMesh mesh;
  VertexWelder weld(mesh);
  // Binary STL: 80-byte header, uint32 count, 50 bytes a triangle. Some binary files
  // start with "solid" too, so the size decides.
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    const bool looks_ascii = bytes.substr(0, 5) == "solid" && bytes.find("facet") != std::string_view::npos;
    if (static_cast<std::uint64_t>(count) * 50 + 84 == bytes.size() || !looks_ascii) {
      if (static_cast<std::uint64_t>(count) * 50 + 84 > bytes.size()) {
        return Status::error(ErrorCode::out_of_range,
                             "%.*s: binary STL declares %u triangles (%llu bytes) but the file "
                             "has %zu bytes",
                             nl, name.data(), count, static_cast<unsigned long long>(count) * 50 + 84, bytes.size());
      }
      mesh.triangles.reserve(count);
      for (std::uint32_t i = 0; i < count; ++i) {
        const char* rec = bytes.data() + 84 + static_cast<std::size_t>(i) * 50;
        Triangle t{};
        for (int c = 0; c < 3; ++c) {
          float xyz[3];
          std::memcpy(xyz, rec + 12 + 12 * c, 12);
          const Eigen::Vector3f p(xyz[0], xyz[1], xyz[2]);
          if (!p.allFinite()) {
            return Status::error(ErrorCode::invalid_argument,
                                 "%.*s: triangle %u has a corner that is not a finite "
                                 "number",
                                 nl, name.data(), i);
          }
          t[static_cast<std::size_t>(c)] = weld.add(p);
        }
        if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) mesh.triangles.push_back(t);
      }
      return finish(std::move(mesh), name);
    }
  }
  TextScanner sc(bytes);
  std::string_view tok;
  if (!sc.next_token(tok) || tok != "solid") {
    return Status::error(ErrorCode::parse_error,
                         "%.*s: neither binary STL (size must be 84 + 50 n) nor ascii STL "
                         "(must start with 'solid')",
                         nl, name.data());
  }
  Triangle t{};
  int corner = 0;
  while (sc.next_token(tok)) {
    if (tok != "vertex") continue;
    Eigen::Vector3f p;
    for (int k = 0; k < 3; ++k) {
      std::string_view num;
      const auto d = sc.next_token(num) ? parse_double(num) : std::nullopt;
      if (!d || !std::isfinite(*d)) {
        return Status::error(ErrorCode::invalid_argument, "%.*s: line %zu: 'vertex' needs three finite numbers", nl,
                             name.data(), sc.token_line());
      }
      p(k) = static_cast<float>(*d);
    }
    t[static_cast<std::size_t>(corner++)] = weld.add(p);
    if (corner == 3) {
      if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) mesh.triangles.push_back(t);
      corner = 0;
    }
  }
  if (corner != 0) {
    return Status::error(ErrorCode::parse_error, "%.*s: the last facet has %d vertices; expected 3 (file truncated?)",
                         nl, name.data(), corner);
  }
  return finish(std::move(mesh), name);
}

Status write_ply(const std::string& path, const TriangleMesh& mesh) {
  if (Status s = mesh.validate(); !s) return s.prefix("%s: refusing to write an invalid mesh: ", path.c_str());
  const bool normals = mesh.normals.size() == mesh.vertices.size();
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by fabmark\n";
  out += "element vertex " + std::to_string(mesh.vertices.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  const bool colours = mesh.colours.size() == mesh.vertices.size();
  if (colours) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar uint vertex_indices\nend_header\n";
  auto put = [&out](const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); };
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    put(mesh.vertices[i].data(), 12);
    if (normals) put(mesh.normals[i].data(), 12);
    if (colours) put(mesh.colours[i].data(), 3);
  }
  for (const auto& t : mesh.triangles) {
    const unsigned char three = 3;
    put(&three, 1);
    put(t.data(), 12);
  }
  return write_file_atomic(path, out);
}

Status write_obj(const std::string& path, const TriangleMesh& mesh) {
  if (Status s = mesh.validate(); !s) return s.prefix("%s: refusing to write an invalid mesh: ", path.c_str());
  std::string out = "# written by fabmark\n";
  char buf[128];
  for (const auto& v : mesh.vertices) {
    std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", v.x(), v.y(), v.z());
    out += buf;
  }
  for (const auto& t : mesh.triangles) {
    std::snprintf(buf, sizeof buf, "f %u %u %u\n", t[0] + 1, t[1] + 1, t[2] + 1);
    out += buf;
  }
  return write_file_atomic(path, out);
}

std::string encode_stl(const TriangleMesh& mesh) {
  std::string out(80, '\0');
  const char header[] = "binary STL written by fabmark";
  std::copy(header, header + sizeof header - 1, out.begin());
  const auto count = static_cast<std::uint32_t>(mesh.triangles.size());
  out.append(reinterpret_cast<const char*>(&count), 4);  // little endian, as the file
  out.reserve(84 + static_cast<std::size_t>(count) * 50);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3f n = mesh.face_normal(i);
    out.append(reinterpret_cast<const char*>(n.data()), 12);
    for (const auto v : mesh.triangles[i]) out.append(reinterpret_cast<const char*>(mesh.vertices[v].data()), 12);
    out.append(2, '\0');  // attribute byte count
  }
  return out;
}

Status write_stl(const std::string& path, const TriangleMesh& mesh) {
  if (Status s = mesh.validate(); !s) return s.prefix("%s: refusing to write an invalid mesh: ", path.c_str());
  return write_file_atomic(path, encode_stl(mesh));
}

}  // namespace fabmark::geometry
