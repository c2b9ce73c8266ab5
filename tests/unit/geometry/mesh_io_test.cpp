// SPDX-License-Identifier: MIT
#include "app/geometry/mesh_io.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "app/geometry/primitives.hpp"
#include "platform/atomic_file.hpp"

namespace fabmark::geometry {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("fabmark_" + std::to_string(::getpid()) + "_" + name)).string();
}

TEST(MeshIo, StanfordBunnyLoadsWithItsCounts) {
  const auto m = read_mesh(std::string(FABMARK_TEST_DATA) + "/bunny.ply");
  ASSERT_TRUE(m.is_ok()) << m.status().message();
  EXPECT_EQ(m->vertices.size(), 1839u);
  EXPECT_EQ(m->triangles.size(), 3674u);
  EXPECT_EQ(m->normals.size(), 1839u);
  // First vertex of the file, exactly as written.
  EXPECT_FLOAT_EQ(m->vertices[0].x(), 1.301895f);
  EXPECT_FLOAT_EQ(m->vertices[0].z(), 2.550061f);
  const Bounds b = m->bounds();
  EXPECT_NEAR(b.size().maxCoeff(), 9.9, 0.3);  // the data note: about 9.9 x 9.7 x 7.5
}

TEST(MeshIo, PlyAndObjRoundTripExactly) {
  const TriangleMesh cone = make_cone();
  const std::string ply = temp_path("cone.ply"), obj = temp_path("cone.obj");
  ASSERT_TRUE(write_ply(ply, cone).is_ok());
  ASSERT_TRUE(write_obj(obj, cone).is_ok());
  for (const auto& path : {ply, obj}) {
    const auto back = read_mesh(path);
    ASSERT_TRUE(back.is_ok()) << back.status().message();
    ASSERT_EQ(back->vertices.size(), cone.vertices.size());
    ASSERT_EQ(back->triangles, cone.triangles);
    for (std::size_t i = 0; i < cone.vertices.size(); ++i) EXPECT_EQ(back->vertices[i], cone.vertices[i]) << path;
    EXPECT_TRUE(back->is_watertight());
    std::filesystem::remove(path);
  }
}

std::string binary_stl(const TriangleMesh& m) {
  std::string s(80, ' ');
  const auto n = static_cast<std::uint32_t>(m.triangles.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    const Eigen::Vector3f nrm = m.face_normal(i);
    s.append(reinterpret_cast<const char*>(nrm.data()), 12);
    for (auto v : m.triangles[i]) s.append(reinterpret_cast<const char*>(m.vertices[v].data()), 12);
    s.append(2, '\0');
  }
  return s;
}

TEST(MeshIo, PlyVertexColoursAndObjTextureCoordinatesComeBack) {
  TriangleMesh cube = make_cube(10);
  for (std::size_t i = 0; i < cube.vertices.size(); ++i)
    cube.colours.push_back({static_cast<std::uint8_t>(i), 77, static_cast<std::uint8_t>(255 - i)});
  const std::string ply = temp_path("colour.ply");
  ASSERT_TRUE(write_ply(ply, cube));
  auto back = read_mesh(ply);
  std::filesystem::remove(ply);
  ASSERT_TRUE(back.is_ok()) << back.status().message();
  EXPECT_EQ(back->colours, cube.colours);
  // A colour that is not a uchar is refused, naming the vertex.
  const std::string bad =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty float red\nproperty float green\nproperty float blue\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 1 2 3\n1 0 0 1 2 3\n0 1 0 1 2 3\n3 0 1 2\n";
  const auto refused = parse_ply(bad, "bad.ply");
  ASSERT_FALSE(refused.is_ok());
  EXPECT_NE(refused.status().message().find("vertex 0: colour 'red'"), std::string_view::npos);
  // OBJ: v/vt, v/vt/vn and v//vn corners; a quad is split with its coordinates.
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2/1 3/3 4/4\n";
  const auto textured = parse_obj(obj, "quad.obj");
  ASSERT_TRUE(textured.is_ok()) << textured.status().message();
  ASSERT_EQ(textured->corner_uvs.size(), 2u);
  EXPECT_EQ(textured->corner_uvs[1][1], Eigen::Vector2f(1, 1));
  EXPECT_EQ(textured->corner_uvs[1][2], Eigen::Vector2f(0, 1));
  EXPECT_TRUE(parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n", "n.obj")->corner_uvs.empty());
  EXPECT_FALSE(parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/2 2/1 3/1\n", "vt.obj").is_ok());
}

TEST(MeshIo, ObjVertexNormalsAreKeptWhenEachVertexHasOne) {
  // A flat triangle whose written normals lean: kept, as written (unit length).
  const std::string leaning = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0.6 0.8\nvn 0 0.6 0.8\nvn 0 0 2\nf 1//1 2//2 3//3\n";
  const auto kept = parse_obj(leaning, "leaning.obj");
  ASSERT_TRUE(kept.is_ok()) << kept.status().message();
  ASSERT_EQ(kept->normals.size(), 3u);
  EXPECT_EQ(kept->normals[0], Eigen::Vector3f(0, 0.6f, 0.8f));
  EXPECT_EQ(kept->normals[2], Eigen::Vector3f(0, 0, 1));
  // A vertex with two normals (a hard edge), a corner without one, or one of zero
  // length: the normals are recomputed from the faces (here the face's, +z).
  for (const char* text : {"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0.6 0.8\nvn 0 -0.6 0.8\n"
                           "f 1//1 2//1 3//1\nf 2//2 4//2 3//2\n",
                           "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0.6 0.8\nf 1//1 2 3//1\n",
                           "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n"}) {
    const auto recomputed = parse_obj(text, "n.obj");
    ASSERT_TRUE(recomputed.is_ok()) << recomputed.status().message();
    ASSERT_EQ(recomputed->normals.size(), recomputed->vertices.size()) << text;
    EXPECT_NEAR((recomputed->normals[0] - Eigen::Vector3f(0, 0, 1)).norm(), 0, 1e-6) << text;
  }
}

TEST(MeshIo, StlBinaryAndAsciiAreWeldedIntoAWatertightMesh) {
  const TriangleMesh cube = make_cube(20);
  const auto bin = parse_stl(binary_stl(cube), "cube.stl");
  ASSERT_TRUE(bin.is_ok()) << bin.status().message();
  EXPECT_EQ(bin->vertices.size(), 8u);
  EXPECT_EQ(bin->triangles.size(), 12u);
  EXPECT_TRUE(bin->is_watertight());
  std::string ascii = "solid cube\n";
  for (const auto& t : cube.triangles) {
    ascii += "facet normal 0 0 0\nouter loop\n";
    for (auto v : t) {
      ascii += "vertex " + std::to_string(cube.vertices[v].x()) + " " + std::to_string(cube.vertices[v].y()) + " " +
               std::to_string(cube.vertices[v].z()) + "\n";
    }
    ascii += "endloop\nendfacet\n";
  }
  ascii += "endsolid cube\n";
  const auto asc = parse_stl(ascii, "cube_ascii.stl");
  ASSERT_TRUE(asc.is_ok()) << asc.status().message();
  EXPECT_EQ(asc->vertices.size(), 8u);
  EXPECT_TRUE(asc->is_watertight());
}

const char* kTinyPlyHeader =
    "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

std::string tiny_binary_ply() {
  std::string s = kTinyPlyHeader;
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  const unsigned char three = 3;
  const std::int32_t idx[3] = {0, 1, 2};
  s.append(reinterpret_cast<const char*>(&three), 1);
  s.append(reinterpret_cast<const char*>(idx), sizeof idx);
  return s;
}

TEST(MeshIo, BinaryPlyParsesAndEveryTruncationIsRejected) {
  const std::string good = tiny_binary_ply();
  ASSERT_TRUE(parse_ply(good, "tiny.ply").is_ok());
  const std::size_t header = std::strlen(kTinyPlyHeader);
  for (std::size_t cut = header; cut < good.size(); ++cut) {
    const auto r = parse_ply(std::string_view(good).substr(0, cut), "tiny.ply");
    EXPECT_FALSE(r.is_ok()) << "cut at " << cut;
    EXPECT_NE(r.status().message().find("tiny.ply"), std::string_view::npos);
  }
}

TEST(MeshIo, BadPlyInputIsRejectedWithAClearMessage) {
  struct Case {
    const char* what;
    std::string text;
    const char* expect;  // part of the message
  };
  const std::string h = "ply\nformat ascii 1.0\n";
  const std::string vtx = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string face1 = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const Case cases[] = {
      {"empty", "", "empty"},
      {"not ply", "solid x\n", "magic"},
      {"no end_header", h + vtx, "end_header"},
      {"count lies", h + vtx + face1 + "0 0 0\n1 0 0\n", "declares 3 entries"},
      {"face list ends early", h + vtx + face1 + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "ends early"},
      {"10 GB count",
       h + "element vertex 10000000000\nproperty float x\nproperty float y\nproperty float z\n" + face1 + "0 0 0\n",
       "declares 10000000000"},
      {"NaN", h + vtx + face1 + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", "finite"},
      {"index out of range", h + vtx + face1 + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "vertex 7"},
      {"negative index", h + vtx + face1 + "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", "vertex -1"},
      // Found by fuzz_mesh_reader: a list count too large for any integer.
      {"huge list count", h + vtx + face1 + "0 0 0\n1 0 0\n0 1 0\n1e300 0 1 2\n", "no valid count"},
      {"big endian", "ply\nformat binary_big_endian 1.0\nend_header\n", "big_endian"},
      {"no xyz", h + "element vertex 1\nproperty float q\n" + face1 + "1\n3 0 0 0\n", "lacks"},
      {"bad type", h + "element vertex 1\nproperty flot x\nend_header\n", "unknown property type"},
  };
  for (const auto& c : cases) {
    const auto r = parse_ply(c.text, "in.ply");
    ASSERT_FALSE(r.is_ok()) << c.what;
    EXPECT_NE(r.status().message().find(c.expect), std::string_view::npos) << c.what << ": " << r.status().message();
    EXPECT_NE(r.status().message().find("in.ply"), std::string_view::npos) << c.what;
  }
}

TEST(MeshIo, BadObjAndStlAreRejected) {
  EXPECT_FALSE(parse_obj("", "e.obj").is_ok());
  EXPECT_FALSE(parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "a.obj").is_ok());
  EXPECT_FALSE(parse_obj("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "b.obj").is_ok());
  EXPECT_TRUE(parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n", "c.obj").is_ok());
  std::string stl(84, '\0');
  const std::uint32_t lie = 1000000;
  std::memcpy(stl.data() + 80, &lie, 4);
  const auto r = parse_stl(stl, "lie.stl");
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(r.status().message().find("1000000"), std::string_view::npos);
  EXPECT_EQ(read_mesh("/no/such/file.ply").status().code(), ErrorCode::not_found);
  EXPECT_EQ(read_mesh("model.3ds").status().code(), ErrorCode::unsupported);
}

TEST(MeshIo, AsciiStlErrorNamesTheLineOfTheBadVertex) {
  const std::string stl =
      "solid t\n"
      " facet normal 0 0 1\n"
      "  outer loop\n"
      "   vertex 0 0 0\n"
      "   vertex 1 0 x\n"
      "   vertex 0 1 0\n";
  EXPECT_EQ(parse_stl(stl, "bad.stl").status().message(), "bad.stl: line 5: 'vertex' needs three finite numbers");
}

TEST(MeshIo, WriteMeshPicksTheFormatFromTheExtensionAndRefusesOthers) {
  const TriangleMesh cube = make_cube(10);
  for (const char* name : {"a.STL", "b.Obj", "c.ply"}) {
    const std::string path = temp_path(name);
    ASSERT_TRUE(check_mesh_output(path).is_ok()) << name;
    ASSERT_TRUE(write_mesh(path, cube).is_ok()) << name;
    auto back = read_mesh(path);
    ASSERT_TRUE(back.is_ok()) << back.status().c_str();
    EXPECT_EQ(back->triangles.size(), cube.triangles.size()) << name;
    std::filesystem::remove(path);
  }
  // The bytes say which writer ran: binary STL is 84 + 50 n bytes.
  const std::string stl = temp_path("d.stl");
  ASSERT_TRUE(write_mesh(stl, cube).is_ok());
  EXPECT_EQ(*read_file(stl), encode_stl(cube));
  std::filesystem::remove(stl);
  const std::string txt = temp_path("e.txt");
  EXPECT_EQ(check_mesh_output(txt).message(),
            txt + ": unknown mesh type '.txt'; fabmark writes meshes as .ply, .obj or .stl");
  EXPECT_EQ(write_mesh(txt, cube).message(),
            txt + ": unknown mesh type '.txt'; fabmark writes meshes as .ply, .obj or .stl");
  EXPECT_FALSE(std::filesystem::exists(txt));
  EXPECT_EQ(check_mesh_output("/tmp/v1.2/model").message(),
            "/tmp/v1.2/model: no file extension; fabmark writes meshes as .ply, .obj or .stl");
  const std::string fifo = temp_path("f.stl");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(check_mesh_output(fifo).message(), fifo + ": is a FIFO; fabmark replaces only regular files");
  EXPECT_EQ(write_mesh(fifo, cube).message(), fifo + ": is a FIFO; fabmark replaces only regular files");
  std::filesystem::remove(fifo);
}

}  // namespace
}  // namespace fabmark::geometry
