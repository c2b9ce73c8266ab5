// SPDX-License-Identifier: MIT
// Reads back what the 3MF writer made, independently of it: a zip's entries
// (stored only; every local header checked against the central directory, every
// CRC-32 recomputed) and the 3MF model's objects, vertices, triangles, base
// materials and texture coordinates, by scanning the XML's elements.
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "app/geometry/mesh.hpp"
#include "app/image/png_writer.hpp"

namespace fabmark::fabrication::testing {

inline std::uint32_t le(std::string_view b, std::size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(i)]);
  return v;
}

// Entry name -> contents; `error` says what is wrong when the map is empty.
inline std::map<std::string, std::string> read_zip(std::string_view zip, std::string& error) {
  std::map<std::string, std::string> out;
  if (zip.size() < 22 || le(zip, zip.size() - 22, 4) != 0x06054b50) {
    error = "no end of central directory record (with no comment) at the end";
    return {};
  }
  const std::size_t eocd = zip.size() - 22;
  const std::uint32_t entries = le(zip, eocd + 10, 2), dir_size = le(zip, eocd + 12, 4), dir = le(zip, eocd + 16, 4);
  if (static_cast<std::size_t>(dir) + dir_size != eocd) {
    error = "the central directory does not end where the end record starts";
    return {};
  }
  std::size_t at = dir;
  for (std::uint32_t e = 0; e < entries; ++e) {
    if (at + 46 > eocd || le(zip, at, 4) != 0x02014b50) {
      error = "central directory entry " + std::to_string(e) + " has no signature";
      return {};
    }
    const std::uint32_t method = le(zip, at + 10, 2), crc = le(zip, at + 16, 4), csize = le(zip, at + 20, 4),
                        usize = le(zip, at + 24, 4), name_len = le(zip, at + 28, 2), extra = le(zip, at + 30, 2),
                        comment = le(zip, at + 32, 2), offset = le(zip, at + 42, 4);
    const std::string name(zip.substr(at + 46, name_len));
    at += 46 + name_len + extra + comment;
    if (method != 0 || csize != usize) {
      error = name + ": not a stored entry";
      return {};
    }
    if (offset + 30 > dir || le(zip, offset, 4) != 0x04034b50 || le(zip, offset + 14, 4) != crc ||
        le(zip, offset + 18, 4) != csize || le(zip, offset + 26, 2) != name_len ||
        zip.substr(offset + 30, name_len) != name) {
      error = name + ": the local header disagrees with the central directory";
      return {};
    }
    const std::size_t data = offset + 30 + name_len + le(zip, offset + 28, 2);
    if (data + csize > dir) {
      error = name + ": its data runs into the central directory";
      return {};
    }
    std::string bytes(zip.substr(data, csize));
    if (image::crc32(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()) != crc) {
      error = name + ": CRC-32 mismatch";
      return {};
    }
    out[name] = std::move(bytes);
  }
  return out;
}

// The value of attribute `name` in the element text `tag` ("" if absent).
inline std::string attribute(std::string_view tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const auto at = tag.find(key);
  if (at == std::string_view::npos) return {};
  const auto start = at + key.size();
  return std::string(tag.substr(start, tag.find('"', start) - start));
}

// Every element `<element ...>` in `xml`, in order (the text between < and >).
inline std::vector<std::string_view> elements(std::string_view xml, const std::string& element) {
  std::vector<std::string_view> out;
  const std::string open = "<" + element + " ";
  for (std::size_t at = xml.find(open); at != std::string_view::npos; at = xml.find(open, at + 1))
    out.push_back(xml.substr(at, xml.find('>', at) - at));
  return out;
}

struct ModelObject {
  std::string name, pid, pindex;
  geometry::TriangleMesh mesh;  // corner_uvs filled when the triangles name tex2coords
};

// The objects of a 3MF model part; tex2coords (of one texture2dgroup) resolve p1..p3.
inline std::vector<ModelObject> model_objects(std::string_view xml) {
  std::vector<Eigen::Vector2f> tex;
  for (const auto t : elements(xml, "m:tex2coord"))
    tex.emplace_back(std::stof(attribute(t, "u")), std::stof(attribute(t, "v")));
  std::vector<ModelObject> out;
  for (std::size_t at = xml.find("<object "); at != std::string_view::npos; at = xml.find("<object ", at + 1)) {
    const auto end = xml.find("</object>", at);
    const std::string_view body = xml.substr(at, end - at);
    ModelObject o;
    const auto head = body.substr(0, body.find('>'));
    o.name = attribute(head, "name");
    o.pid = attribute(head, "pid");
    o.pindex = attribute(head, "pindex");
    for (const auto v : elements(body, "vertex"))
      o.mesh.vertices.emplace_back(std::stof(attribute(v, "x")), std::stof(attribute(v, "y")),
                                   std::stof(attribute(v, "z")));
    for (const auto t : elements(body, "triangle")) {
      o.mesh.triangles.push_back({static_cast<std::uint32_t>(std::stoul(attribute(t, "v1"))),
                                  static_cast<std::uint32_t>(std::stoul(attribute(t, "v2"))),
                                  static_cast<std::uint32_t>(std::stoul(attribute(t, "v3")))});
      if (!attribute(t, "p1").empty()) {
        o.mesh.corner_uvs.push_back({tex.at(std::stoul(attribute(t, "p1"))), tex.at(std::stoul(attribute(t, "p2"))),
                                     tex.at(std::stoul(attribute(t, "p3")))});
      }
    }
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace fabmark::fabrication::testing
