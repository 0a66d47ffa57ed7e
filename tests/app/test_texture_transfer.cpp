// `fit` of a coloured head bakes the head's own colour into the fitted face's texture (issue 16):
// a head the project makes itself (the default face warped into another person, carrying the
// default face's UVs and skin texture through an MTL, or the same colours as `v x y z r g b`)
// gets its colour back in texture space; bad colour inputs are clear errors with no folder.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "calibrate/texture_bake.h"
#include "calibrate/triangle_bvh.h"
#include "common/image_file.h"
#include "common/obj_io.h"
#include "face/face.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using th::test::CommandResult;
using th::test::shellQuoted;

const std::string kExe = TH_TALKINGHEAD_EXE;

CommandResult run(const std::string& args) {
  return th::test::runCommand("timeout 600 " + kExe + " " + args);
}

// The warped person (head.obj, head.landmarks.json), made once.
const fs::path& person() {
  static const fs::path dir = [] {
    const fs::path d = th::test::processTempDir("texture_person");
    const CommandResult r = run("warp --model " + shellQuoted(face::defaultFacePath()) + " --out " +
                                shellQuoted(d / "person"));
    EXPECT_EQ(r.status, 0) << r.output;
    return d / "person";
  }();
  return dir;
}

std::string fitArgs(const fs::path& head, const fs::path& out, const std::string& extra = {}) {
  return "fit --input " + shellQuoted(head) + " --landmarks " +
         shellQuoted(person() / "head.landmarks.json") + " --out " + shellQuoted(out) +
         " --no-measure --quiet --texture-size 512 --cache-dir " +
         shellQuoted(th::test::binaryDir() / "test_tmp" / "texture_cache") + " " + extra;
}

// The warped head with the default face's UVs and texture: head.obj + head.mtl + skin.png.
fs::path texturedHead(const fs::path& dir, const face::Face& gen) {
  fs::create_directories(dir);
  th::Mesh head = th::readObj(person() / "head.obj");
  head.UV = gen.mesh.UV;
  head.FUV = gen.mesh.FUV;
  head.materialLibrary = "head.mtl";
  head.materialName = "skin";
  th::writeObj(dir / "head.obj", head);
  std::ofstream(dir / "head.mtl") << "newmtl skin\nKd 1 1 1\nmap_Kd -s 1 1 1 skin.png\n";
  fs::copy_file(*gen.manifest.texture, dir / "skin.png", fs::copy_options::overwrite_existing);
  return dir / "head.obj";
}

TEST(TextureTransfer, AProjectMadeTexturedHeadGetsItsOwnColourBack) {
  if (!fs::exists(face::defaultFacePath() / "face.json")) GTEST_SKIP() << "no built-in face";
  const face::Face gen = face::loadFace(face::defaultFacePath());
  ASSERT_TRUE(gen.manifest.texture);
  const fs::path tmp = th::test::freshTempDir("texture_project_head");
  // A recoloured copy of the skin texture, so a fit that kept the generic's would not pass.
  th::Rgba8Image skin = th::readImageFile(*gen.manifest.texture);
  for (size_t i = 0; i < skin.pixels.size(); i += 4) std::swap(skin.pixels[i], skin.pixels[i + 2]);
  const fs::path head = texturedHead(tmp / "in", gen);
  th::writePngFile(tmp / "in" / "skin.png", skin);
  const CommandResult r = run(fitArgs(head, tmp / "out"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("texture: map_Kd skin.png baked at 512²"), std::string::npos) << r.output;
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(tmp / "out" / "report.json"));
  EXPECT_EQ(report["texture"]["source"], "map_Kd skin.png");
  EXPECT_GT(report["texture"]["covered_fraction"].get<double>(), 0.8);
  const th::Rgba8Image baked = th::readImageFile(tmp / "out" / "texture.png");
  ASSERT_EQ(baked.width, 512);
  // The input's own texture at the bake's size: the same UV layout, so texel for texel.
  th::Mesh flatQuad;
  flatQuad.V.resize(4, 3);
  flatQuad.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  flatQuad.F.resize(2, 3);
  flatQuad.F << 0, 1, 2, 0, 2, 3;
  flatQuad.UV = flatQuad.V.leftCols(2);
  flatQuad.FUV = flatQuad.F;
  calibrate::BakeOptions o;
  o.size = 512;
  o.maxDistance = 1;
  const th::Rgba8Image expected =
      calibrate::bakeTexture(flatQuad, {true, true}, {&flatQuad, &skin, nullptr}, skin, o).image;
  // Compare over the skin's texels (where the generic's largest component lies in UV space):
  // a bake of white vertex colours onto the skin, black elsewhere, with no blend or dilation.
  const std::vector<int> label = th::connectedComponents(gen.mesh.vertexCount(), gen.mesh.F);
  std::vector<bool> isSkin(static_cast<size_t>(gen.mesh.F.rows()));
  for (Eigen::Index f = 0; f < gen.mesh.F.rows(); ++f)
    isSkin[static_cast<size_t>(f)] = label[static_cast<size_t>(gen.mesh.F(f, 0))] == 0;
  const th::MatX3d white = th::MatX3d::Ones(gen.mesh.V.rows(), 3);
  calibrate::BakeOptions m = o;
  m.dilateTexels = 0;
  m.blendTexels = 1;
  m.maxDistance = 1e30;
  const th::Rgba8Image atlas =
      calibrate::bakeTexture(gen.mesh, isSkin, {&gen.mesh, nullptr, &white},
                             th::Rgba8Image{1, 1, {0, 0, 0, 255}}, m)
          .image;
  std::vector<std::uint8_t> mask(512 * 512, 0);
  for (size_t i = 0; i < mask.size(); ++i) mask[i] = atlas.pixels[i * 4] > 250;
  const calibrate::ImageFidelity q = calibrate::compareMasked(baked, expected, mask);
  std::cout << "project-made textured head: baked vs its own texture PSNR " << q.psnr
            << " dB, SSIM " << q.ssim << "\n";
  EXPECT_GE(q.psnr, 28);
}

// A PNG whose header says width × height, with no image data (stb reads the header only).
std::string pngHeader(std::uint32_t width, std::uint32_t height) {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  auto be = [&](std::uint32_t v) {
    for (int k = 3; k >= 0; --k) png += static_cast<char>((v >> (8 * k)) & 0xff);
  };
  be(13);
  png += "IHDR";
  be(width);
  be(height);
  png += std::string("\x08\x06\x00\x00\x00", 5);
  be(0);  // CRC (stb does not check it)
  return png;
}

// Replaces the first line of `file` that starts with `prefix` by edit(line).
void rewriteFirstLine(const fs::path& file, const std::string& prefix,
                      const std::function<std::string(const std::string&)>& edit) {
  std::ifstream in(file);
  std::stringstream out;
  std::string line;
  bool done = false;
  while (std::getline(in, line)) {
    if (!done && line.rfind(prefix, 0) == 0) {
      line = edit(line);
      done = true;
    }
    out << line << "\n";
  }
  in.close();
  std::ofstream(file) << out.str();
}

// Issue 16's bad inputs: each is an input error (exit 2) naming the file and what is wrong,
// before the fit, and no output folder appears.
TEST(TextureTransfer, BadColourInputsAreClearErrorsAndWriteNothing) {
  if (!fs::exists(face::defaultFacePath() / "face.json")) GTEST_SKIP() << "no built-in face";
  const face::Face gen = face::loadFace(face::defaultFacePath());
  const fs::path tmp = th::test::freshTempDir("texture_bad");
  struct Case {
    std::string name, says;
    std::function<void(const fs::path& dir)> spoil;
  };
  const std::vector<Case> cases = {
      {"missing image", "skin.png: file not found",
       [](const fs::path& d) { fs::remove(d / "skin.png"); }},
      {"not an image", "skin.png: not a PNG or JPEG image",
       [](const fs::path& d) { std::ofstream(d / "skin.png") << "this is not a picture"; }},
      {"0x0", "skin.png",
       [](const fs::path& d) {
         std::ofstream(d / "skin.png", std::ios::binary) << pngHeader(0, 0);
       }},
      {"too large", "skin.png: the image is 20000×100, larger than 16384²",
       [](const fs::path& d) {
         std::ofstream(d / "skin.png", std::ios::binary) << pngHeader(20000, 100);
       }},
      {"map outside the folder", "head.mtl:3: '../../outside.png' lies outside the OBJ's folder",
       [](const fs::path& d) {
         std::ofstream(d / "head.mtl") << "newmtl skin\nKd 1 1 1\nmap_Kd ../../outside.png\n";
       }},
      {"a map behind a link that leaves the folder",
       "head.mtl:3: 'skin.png' lies outside the OBJ's folder",
       [](const fs::path& d) {
         fs::rename(d / "skin.png", d.parent_path() / "outside.png");
         fs::create_symlink(d.parent_path() / "outside.png", d / "skin.png");
       }},
      {"a texture for only some faces", "texture coordinates on only",
       [](const fs::path& d) {
         rewriteFirstLine(d / "head.obj", "f ", [](const std::string& line) {
           std::istringstream corners(line.substr(2));
           std::string c, out = "f";
           while (corners >> c) out += " " + c.substr(0, c.find('/'));  // drop its vt
           return out;
         });
       }},
      {"a UV beyond wrapping", "texture coordinate 1 is",
       [](const fs::path& d) {
         rewriteFirstLine(d / "head.obj", "vt ", [](const std::string&) { return "vt 1e9 0.5"; });
       }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path dir = tmp / ("in_" + std::to_string(&c - cases.data()));
    const fs::path head = texturedHead(dir, gen);
    c.spoil(dir);
    const CommandResult r = run(fitArgs(head, dir / "out"));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("binding"), std::string::npos) << "the fit ran first:\n" << r.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
  // Vertex colours outside [0, 1] (a 0..255 exporter): named, refused.
  th::Mesh head = th::readObj(person() / "head.obj");
  std::ostringstream obj;
  for (Eigen::Index i = 0; i < head.V.rows(); ++i)
    obj << "v " << head.V(i, 0) << " " << head.V(i, 1) << " " << head.V(i, 2) << " 200 120 90\n";
  for (Eigen::Index f = 0; f < head.F.rows(); ++f)
    obj << "f " << head.F(f, 0) + 1 << " " << head.F(f, 1) + 1 << " " << head.F(f, 2) + 1 << "\n";
  std::ofstream(tmp / "coloured.obj") << obj.str();
  const CommandResult r = run(fitArgs(tmp / "coloured.obj", tmp / "coloured_out"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("vertex 1's colour is outside [0, 1]"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "coloured_out"));
}

// Per-vertex colours (`v x y z r g b`) are baked like a texture: a head coloured by height
// gives a texture whose skin is dark at the chin and light at the crown.
TEST(TextureTransfer, VertexColoursAreBakedAndTheGenericsTextureKeptOnRequest) {
  if (!fs::exists(face::defaultFacePath() / "face.json")) GTEST_SKIP() << "no built-in face";
  const fs::path tmp = th::test::freshTempDir("texture_vertex_colours");
  th::Mesh head = th::readObj(person() / "head.obj");
  const th::Aabb box = th::boundingBox(head.V);
  std::ostringstream obj;
  obj.precision(9);
  for (Eigen::Index i = 0; i < head.V.rows(); ++i) {
    const double t = (head.V(i, 1) - box.min.y()) / box.extent().y();
    obj << "v " << head.V(i, 0) << " " << head.V(i, 1) << " " << head.V(i, 2) << " " << t << " "
        << t << " " << t << "\n";
  }
  for (Eigen::Index f = 0; f < head.F.rows(); ++f)
    obj << "f " << head.F(f, 0) + 1 << " " << head.F(f, 1) + 1 << " " << head.F(f, 2) + 1 << "\n";
  std::ofstream(tmp / "graded.obj") << obj.str();
  CommandResult r = run(fitArgs(tmp / "graded.obj", tmp / "out"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("texture: vertex colours of graded.obj"), std::string::npos) << r.output;
  // The fitted face's vertices: the texel under each skin vertex is its height, as a grey.
  const face::Face fitted = face::loadFace(tmp / "out");
  const th::Rgba8Image tex = th::readImageFile(tmp / "out" / "texture.png");
  const std::vector<int> label = th::connectedComponents(fitted.mesh.vertexCount(), fitted.mesh.F);
  const calibrate::TriangleBvh bvh(head.V, head.F);
  int checked = 0, close = 0;
  for (Eigen::Index f = 0; f < fitted.mesh.F.rows(); f += 7) {
    if (label[static_cast<size_t>(fitted.mesh.F(f, 0))] != 0) continue;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();
    for (int c = 0; c < 3; ++c) {
      p += fitted.mesh.V.row(fitted.mesh.F(f, c)).transpose() / 3;
      uv += fitted.mesh.UV.row(fitted.mesh.FUV(f, c)).transpose() / 3;
    }
    const double t = (p.y() - box.min.y()) / box.extent().y();
    if (t < 0.3 || t > 0.95) continue;  // the neck and crown, where the fit strays furthest
    // Only the skin on the head (the mouth bag and nostrils lie inside and keep the generic's)
    // and faces with an area in the atlas (the generic maps some inner faces to one point).
    if (bvh.closest(p).distance > 0.005 * box.extent().y()) continue;
    const Eigen::Vector2d e1 =
        fitted.mesh.UV.row(fitted.mesh.FUV(f, 1)) - fitted.mesh.UV.row(fitted.mesh.FUV(f, 0));
    const Eigen::Vector2d e2 =
        fitted.mesh.UV.row(fitted.mesh.FUV(f, 2)) - fitted.mesh.UV.row(fitted.mesh.FUV(f, 0));
    if (std::abs(e1.x() * e2.y() - e1.y() * e2.x()) < 1e-7) continue;
    const int x = std::clamp(static_cast<int>(uv.x() * tex.width), 0, tex.width - 1);
    const int y = std::clamp(static_cast<int>((1 - uv.y()) * tex.height), 0, tex.height - 1);
    const double grey = tex.pixels[(static_cast<size_t>(y) * tex.width + x) * 4] / 255.0;
    close += std::abs(grey - t) < 0.05;
    ++checked;
  }
  EXPECT_GT(checked, 500);
  EXPECT_GT(close, checked * 97 / 100) << close << " of " << checked << " skin texels match";
  // --no-texture-transfer keeps the generic's texture, byte for byte.
  r = run(fitArgs(tmp / "graded.obj", tmp / "plain", "--no-texture-transfer"));
  ASSERT_EQ(r.status, 0) << r.output;
  const face::Face generic = face::loadFace(face::defaultFacePath());
  std::ifstream a(*generic.manifest.texture, std::ios::binary),
      b(tmp / "plain" / "texture.png", std::ios::binary);
  EXPECT_TRUE(std::string(std::istreambuf_iterator<char>(a), {}) ==
              std::string(std::istreambuf_iterator<char>(b), {}));
}

}  // namespace
