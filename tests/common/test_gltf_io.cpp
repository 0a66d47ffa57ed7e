// glTF input (common/gltf_io.h): geometry, node transforms, traversal order, GLB, side-car
// buffers, and errors that name the file and the glTF field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/gltf_io.h"
#include "common/image_file.h"
#include "common/mesh_colour.h"
#include "common/obj_io.h"
#include "glb_writer.h"
#include "test_support.h"

namespace {
using nlohmann::json;

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t n = (std::uint8_t(bytes[i]) << 16) | (std::uint8_t(bytes[i + 1]) << 8) |
                            std::uint8_t(bytes[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += k[(n >> s) & 63];
  }
  if (i + 1 == bytes.size()) {
    const std::uint32_t n = std::uint8_t(bytes[i]) << 16;
    out += k[(n >> 18) & 63], out += k[(n >> 12) & 63], out += "==";
  } else if (i + 2 == bytes.size()) {
    const std::uint32_t n = (std::uint8_t(bytes[i]) << 16) | (std::uint8_t(bytes[i + 1]) << 8);
    out += k[(n >> 18) & 63], out += k[(n >> 12) & 63], out += k[(n >> 6) & 63], out += '=';
  }
  return out;
}

template <class T>
void append(std::string& s, const std::vector<T>& v) {
  s.append(reinterpret_cast<const char*>(v.data()), sizeof(T) * v.size());
  while (s.size() % 4) s += '\0';  // keep every view 4-byte aligned
}

// A glTF document under construction: one buffer, a view and an accessor per array.
struct Doc {
  json j = {{"asset", {{"version", "2.0"}}},
            {"accessors", json::array()},
            {"bufferViews", json::array()},
            {"meshes", json::array()}};
  std::string bin;

  template <class T>
  int add(const std::vector<T>& v, int componentType, const char* type, size_t count) {
    const size_t offset = bin.size();
    append(bin, v);
    j["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", sizeof(T) * v.size()}});
    j["accessors"].push_back({{"bufferView", j["bufferViews"].size() - 1},
                              {"componentType", componentType},
                              {"count", count},
                              {"type", type}});
    return static_cast<int>(j["accessors"].size()) - 1;
  }
  int positions(const std::vector<float>& p) { return add(p, 5126, "VEC3", p.size() / 3); }
  int uvs(const std::vector<float>& t) { return add(t, 5126, "VEC2", t.size() / 2); }
  int indices(const std::vector<std::uint16_t>& i) { return add(i, 5123, "SCALAR", i.size()); }
  // The document with its buffer inline as a data: URI.
  std::string gltf() const {
    json out = j;
    out["buffers"] = {{{"byteLength", bin.size()},
                       {"uri", "data:application/octet-stream;base64," + base64(bin)}}};
    return out.dump();
  }
  // The same as a GLB (glTF 2.0 §4.4).
  std::string glb() const {
    json out = j;
    out["buffers"] = {{{"byteLength", bin.size()}}};
    return th::test::glbContainer(out, bin);
  }
};

// A unit quad: 4 vertices, 2 counter-clockwise triangles seen from +z, with UVs.
Doc quad() {
  Doc d;
  const int p = d.positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
  const int t = d.uvs({0, 1, 1, 1, 1, 0, 0, 0});  // glTF v runs top-down
  const int i = d.indices({0, 1, 2, 0, 2, 3});
  d.j["meshes"].push_back(
      {{"primitives", {{{"attributes", {{"POSITION", p}, {"TEXCOORD_0", t}}}, {"indices", i}}}}});
  return d;
}

th::InputError parseError(const std::string& bytes) {
  try {
    th::parseGltf(bytes, "bad.gltf");
  } catch (const th::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for this file";
  return th::InputError("", 0, "");
}

TEST(Gltf, ReadsPositionsUvsAndFacesOfAQuad) {
  th::GltfReadStats stats;
  const th::Mesh m = th::parseGltf(quad().gltf(), "quad.gltf", {}, &stats);
  ASSERT_EQ(m.vertexCount(), 4);
  ASSERT_EQ(m.faceCount(), 2);
  EXPECT_EQ(m.V.row(2), Eigen::RowVector3d(1, 1, 0));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
  ASSERT_TRUE(m.hasUV());
  EXPECT_EQ(m.UV.row(0), Eigen::RowVector2d(0, 0));  // v flipped to OBJ's bottom-up
  EXPECT_EQ(m.UV.row(2), Eigen::RowVector2d(1, 1));
  EXPECT_EQ(m.FUV, m.F);
  EXPECT_EQ(stats.primitivesRead, 1);
  EXPECT_FALSE(stats.uvsDropped);
}

// Issue 16: the base colour texture comes back as its encoded bytes (a data: URI image in a
// .gltf, a buffer-view image in a .glb), decodes through readMeshWithColour, and primitives
// that disagree about it are an input error naming the material.
TEST(Gltf, BaseColourTextureBytesAreReadAndDecoded) {
  namespace fs = std::filesystem;
  const fs::path dir = th::test::freshTempDir("gltf_base_colour");
  th::Rgba8Image img{2, 2, {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 9, 9, 9, 255}};
  th::writePngFile(dir / "skin.png", img);
  std::ifstream in(dir / "skin.png", std::ios::binary);
  const std::string png((std::istreambuf_iterator<char>(in)), {});
  Doc d = quad();
  d.j["meshes"][0]["primitives"][0]["material"] = 0;
  d.j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  d.j["textures"] = {{{"source", 0}}};
  d.j["images"] = {{{"uri", "data:image/png;base64," + base64(png)}}};
  std::string bytes;
  const th::Mesh m = th::parseGltf(d.gltf(), "quad.gltf", {}, nullptr, &bytes);
  EXPECT_EQ(m.faceCount(), 2);
  EXPECT_TRUE(bytes == png);
  std::ofstream(dir / "quad.gltf") << d.gltf();
  th::MeshColour colour;
  th::readMeshWithColour(dir / "quad.gltf", &colour);
  EXPECT_EQ(colour.texture.width, 2);
  EXPECT_TRUE(colour.texture.pixels == img.pixels);
  EXPECT_EQ(colour.origin, "baseColorTexture of quad.gltf");
  // The same image in a GLB's binary chunk, through a buffer view.
  Doc g = quad();
  const size_t offset = g.bin.size();
  g.bin += png;
  while (g.bin.size() % 4) g.bin += '\0';
  g.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", png.size()}});
  g.j["meshes"][0]["primitives"][0]["material"] = 0;
  g.j["materials"] = d.j["materials"];
  g.j["textures"] = d.j["textures"];
  g.j["images"] = {{{"bufferView", g.j["bufferViews"].size() - 1}, {"mimeType", "image/png"}}};
  bytes.clear();
  th::parseGltf(g.glb(), "quad.glb", {}, nullptr, &bytes);
  EXPECT_TRUE(bytes == png);
  // Without a material: no image; with a second, untextured primitive: refused.
  EXPECT_NO_THROW(th::parseGltf(quad().gltf(), "plain.gltf", {}, nullptr, &bytes));
  EXPECT_TRUE(bytes.empty());
  Doc two = d;
  two.j["meshes"][0]["primitives"].push_back(two.j["meshes"][0]["primitives"][0]);
  two.j["meshes"][0]["primitives"][1].erase("material");
  two.j["nodes"] = {{{"mesh", 0}}};
  try {
    th::parseGltf(two.gltf(), "two.gltf", {}, nullptr, &bytes);
    ADD_FAILURE() << "a texture for only some primitives was accepted";
  } catch (const th::InputError& e) {
    EXPECT_EQ(e.field(), "meshes[0].primitives[1].material");
    EXPECT_NE(std::string(e.what()).find("a texture for only some faces"), std::string::npos);
  }
}

TEST(Gltf, GlbAndGltfGiveTheSameMesh) {
  const Doc d = quad();
  const th::Mesh a = th::parseGltf(d.gltf(), "quad.gltf");
  const th::Mesh b = th::parseGltf(d.glb(), "quad.glb");
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.F, b.F);
  EXPECT_EQ(a.UV, b.UV);
}

TEST(Gltf, NodesPlaceTheirMeshesInTraversalOrder) {
  Doc d = quad();
  // A second mesh: one non-indexed triangle, plus a POINTS primitive that is skipped.
  const int p = d.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  d.j["meshes"].push_back(
      {{"primitives",
        {{{"attributes", {{"POSITION", p}}}}, {{"attributes", {{"POSITION", p}}}, {"mode", 0}}}}});
  // Root node 0: translate (10, 0, 0), mesh 0; its child node 1: scale 2, mesh 1.
  d.j["nodes"] = {{{"translation", {10, 0, 0}}, {"mesh", 0}, {"children", {1}}},
                  {{"scale", {2, 2, 2}}, {"mesh", 1}}};
  d.j["scenes"] = {{{"nodes", {0}}}};
  th::GltfReadStats stats;
  const th::Mesh m = th::parseGltf(d.gltf(), "nodes.gltf", {}, &stats);
  ASSERT_EQ(m.vertexCount(), 7);
  ASSERT_EQ(m.faceCount(), 3);
  EXPECT_EQ(m.V.row(1), Eigen::RowVector3d(11, 0, 0));
  EXPECT_EQ(m.V.row(5), Eigen::RowVector3d(12, 0, 0));  // parent · child: 10 + 2·1
  EXPECT_EQ(m.F.row(2), Eigen::RowVector3i(4, 5, 6));
  EXPECT_EQ(stats.primitivesRead, 2);
  EXPECT_EQ(stats.primitivesSkipped, 1);
  EXPECT_TRUE(stats.uvsDropped);  // the triangle has no TEXCOORD_0
  EXPECT_FALSE(m.hasUV());
}

TEST(Gltf, StripsAndMirroringKeepTrianglesCounterClockwise) {
  Doc d;
  const int p = d.positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
  d.j["meshes"].push_back({{"primitives", {{{"attributes", {{"POSITION", p}}}, {"mode", 5}}}}});
  const th::Mesh strip = th::parseGltf(d.gltf(), "strip.gltf");
  ASSERT_EQ(strip.faceCount(), 2);
  const th::MatX3d n = th::vertexNormals(strip.V, strip.F);
  for (int v = 0; v < 4; ++v) EXPECT_NEAR(n(v, 2), 1.0, 1e-12);  // both face +z
  // Mirrored in x: the positions flip, and the faces are rewound to still face +z.
  d.j["nodes"] = {{{"scale", {-1, 1, 1}}, {"mesh", 0}}};
  const th::Mesh mirrored = th::parseGltf(d.gltf(), "mirrored.gltf");
  EXPECT_EQ(mirrored.V.row(1), Eigen::RowVector3d(-1, 0, 0));
  const th::MatX3d nm = th::vertexNormals(mirrored.V, mirrored.F);
  for (int v = 0; v < 4; ++v) EXPECT_NEAR(nm(v, 2), 1.0, 1e-12);
}

TEST(Gltf, BadFilesNameTheField) {
  struct Case {
    const char* what;
    std::string bytes;
    const char* field;    // expected in e.field()
    const char* message;  // expected in e.message()
  };
  std::vector<Case> cases;
  {
    Doc d = quad();
    d.j["accessors"][0]["count"] = 400;  // past its view
    cases.push_back({"accessor past its view", d.gltf(), "accessors[0]", "past the end"});
  }
  {
    Doc d = quad();
    d.j["bufferViews"][0]["byteLength"] = 1 << 20;  // past its buffer
    cases.push_back({"view past its buffer", d.gltf(), "bufferViews[0]", "past the end"});
  }
  {
    Doc d;
    const int p = d.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
    const int i = d.indices({0, 1, 7});
    d.j["meshes"].push_back(
        {{"primitives", {{{"attributes", {{"POSITION", p}}}, {"indices", i}}}}});
    cases.push_back(
        {"index out of range", d.gltf(), "meshes[0].primitives[0].indices", "out of range"});
  }
  {
    Doc d = quad();
    d.j["meshes"][0]["primitives"][0]["attributes"].erase("POSITION");
    cases.push_back({"no POSITION", d.gltf(), "meshes[0].primitives[0].attributes", "POSITION"});
  }
  {
    Doc d;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const int p = d.positions({0, 0, 0, nan, 0, 0, 0, 1, 0});
    d.j["meshes"].push_back({{"primitives", {{{"attributes", {{"POSITION", p}}}}}}});
    cases.push_back({"NaN position", d.gltf(), "attributes.POSITION", "not finite"});
  }
  {
    Doc d = quad();
    d.j["nodes"] = {{{"mesh", 0}, {"children", {1}}}, {{"children", {0}}}};
    d.j["scenes"] = {{{"nodes", {0}}}};
    cases.push_back({"node cycle", d.gltf(), "nodes[1].children[0]", "reached twice"});
  }
  {
    Doc d = quad();
    d.j["accessors"][0]["sparse"] = {{"count", 1},
                                     {"indices", {{"bufferView", 2}, {"componentType", 5123}}},
                                     {"values", {{"bufferView", 0}}}};
    cases.push_back({"sparse accessor", d.gltf(), "accessors[0].sparse", "sparse"});
  }
  {
    Doc d = quad();
    d.j["meshes"][0]["primitives"][0]["mode"] = 1;  // lines only
    cases.push_back({"no triangles", d.gltf(), "meshes", "no triangles"});
  }
  cases.push_back({"not glTF", "{ this is not json", "", "not a valid glTF"});
  cases.push_back({"truncated GLB", quad().glb().substr(0, 40), "", "not a valid glTF"});
  {
    Doc d = quad();
    json j = d.j;
    j["buffers"] = {{{"byteLength", d.bin.size()}, {"uri", "quad.bin"}}};
    cases.push_back({"side-car buffer without a folder", j.dump(), "", "not a valid glTF"});
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const th::InputError e = parseError(c.bytes);
    EXPECT_EQ(e.file(), "bad.gltf");
    EXPECT_NE(e.field().find(c.field), std::string::npos) << e.what();
    EXPECT_NE(e.message().find(c.message), std::string::npos) << e.what();
  }
}

TEST(Gltf, ReadMeshPicksTheReaderByExtensionAndReadsSideCarBuffers) {
  const auto dir = th::test::freshTempDir("gltf_side_car");
  const Doc d = quad();
  json j = d.j;
  j["buffers"] = {{{"byteLength", d.bin.size()}, {"uri", "quad.bin"}}};
  std::ofstream(dir / "quad.gltf") << j.dump();
  std::ofstream(dir / "quad.bin", std::ios::binary) << d.bin;
  std::ofstream(dir / "quad.GLB", std::ios::binary) << d.glb();
  const th::Mesh a = th::readMesh(dir / "quad.gltf");
  const th::Mesh b = th::readMesh(dir / "quad.GLB");
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.F, b.F);
  th::writeObj(dir / "quad.obj", a);
  const th::Mesh c = th::readMesh(dir / "quad.obj");
  EXPECT_EQ(c.F, a.F);
  EXPECT_TRUE(c.V.isApprox(a.V));
  std::ofstream(dir / "quad.stl") << "solid";
  EXPECT_THROW(th::readMesh(dir / "quad.stl"), th::InputError);
}

// Issue 22, defect 1: 20 000 nested '[' in "extras" overflowed tinygltf's recursive JSON parser
// (SIGSEGV); the nesting is bounded before tinygltf sees the JSON, .gltf and .glb alike.
TEST(GltfHostile, DeepJsonNestingIsAnInputErrorNotACrash) {
  const Doc d = quad();
  std::string deep = d.gltf();
  deep.pop_back();  // the closing brace
  deep += ",\"extras\":" + std::string(20000, '[') + std::string(20000, ']') + "}";
  const th::InputError e = parseError(deep);
  EXPECT_NE(std::string(e.what()).find("nested 20001 levels deep"), std::string::npos) << e.what();
  json j = d.j;
  j["buffers"] = {{{"byteLength", d.bin.size()}}};
  j["extras"] = json::array();
  json* inner = &j["extras"];
  for (int k = 0; k < 5000; ++k) {
    inner->push_back(json::array());
    inner = &inner->back();
  }
  try {
    th::parseGltf(th::test::glbContainer(j, d.bin), "deep.glb");
    ADD_FAILURE() << "a 5000-deep GLB was read";
  } catch (const th::InputError& err) {
    EXPECT_NE(std::string(err.what()).find("levels deep"), std::string::npos) << err.what();
  }
  // A moderately nested "extras" (what exporters write) still reads.
  std::string fine = d.gltf();
  fine.pop_back();
  fine += ",\"extras\":" + std::string(20, '[') + std::string(20, ']') + "}";
  EXPECT_EQ(th::parseGltf(fine, "fine.gltf").F.rows(), 2);
}

// Defect 6: a buffer URI may only resolve inside the glTF's own folder; the refusal reads
// nothing of the file (no size in the message).
TEST(GltfHostile, BufferUrisOutsideTheGltfFolderAreNotRead) {
  const auto dir = th::test::freshTempDir("gltf_traversal");
  const Doc d = quad();
  std::filesystem::create_directories(dir / "inner");
  std::ofstream(dir / "secret.bin", std::ios::binary) << d.bin;  // a real buffer, one level up
  json j = d.j;
  j["buffers"] = {{{"byteLength", d.bin.size()}, {"uri", "../secret.bin"}}};
  std::ofstream(dir / "inner" / "up.gltf") << j.dump();
  try {
    th::readGltf(dir / "inner" / "up.gltf");
    ADD_FAILURE() << "a buffer outside the glTF's folder was read";
  } catch (const th::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("outside the glTF's folder"), std::string::npos)
        << e.what();
  }
  j["buffers"] = {{{"byteLength", 1}, {"uri", "../../../../../../../etc/passwd"}}};
  std::ofstream(dir / "inner" / "passwd.gltf") << j.dump();
  try {
    th::readGltf(dir / "inner" / "passwd.gltf");
    ADD_FAILURE() << "/etc/passwd was read as a buffer";
  } catch (const th::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("outside the glTF's folder"), std::string::npos) << what;
    EXPECT_EQ(what.find("size"), std::string::npos) << "leaks the file's size: " << what;
  }
  // A symlink inside the folder that points out of it is outside too.
  std::filesystem::create_symlink(dir / "secret.bin", dir / "inner" / "link.bin");
  j["buffers"] = {{{"byteLength", d.bin.size()}, {"uri", "link.bin"}}};
  std::ofstream(dir / "inner" / "link.gltf") << j.dump();
  EXPECT_THROW(th::readGltf(dir / "inner" / "link.gltf"), th::InputError);
  // The same buffer beside the glTF reads.
  std::ofstream(dir / "inner" / "own.bin", std::ios::binary) << d.bin;
  j["buffers"] = {{{"byteLength", d.bin.size()}, {"uri", "own.bin"}}};
  std::ofstream(dir / "inner" / "own.gltf") << j.dump();
  EXPECT_EQ(th::readGltf(dir / "inner" / "own.gltf").F.rows(), 2);
}

// Defect 19: a node scale of 1e300 keeps every number finite but puts the vertices at 1e300,
// where distances overflow (measure printed inf); refused like OBJ's out-of-range coordinates.
TEST(GltfHostile, NodeScaleBeyondTheCoordinateRangeIsAnInputError) {
  Doc d = quad();
  d.j["nodes"] = {{{"mesh", 0}, {"scale", {1e300, 1e300, 1e300}}}};
  d.j["scenes"] = {{{"nodes", {0}}}};
  const th::InputError e = parseError(d.gltf());
  EXPECT_NE(std::string(e.what()).find("beyond ±1e12"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("attributes.POSITION"), std::string::npos) << e.what();
  d.j["nodes"] = {{{"mesh", 0}, {"scale", {1000, 1000, 1000}}}};
  EXPECT_DOUBLE_EQ(th::parseGltf(d.gltf(), "ok.gltf").V.maxCoeff(), 1000.0);
}

}  // namespace
