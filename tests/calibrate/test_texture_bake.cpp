// Texture transfer (calibrate/texture_bake.h): colour follows the surface whatever the two UV
// layouts are, texels the input cannot colour keep the fallback, seams are dilated, and a bad
// colour source is an input error naming the field.
#include <gtest/gtest.h>

#include <cmath>

#include "calibrate/texture_bake.h"
#include "common/error.h"
#include "grid_mesh.h"

namespace {

using calibrate::Rgba8Image;

// A smooth, non-symmetric pattern (so a flipped or shifted layout would not match).
Eigen::Vector3d pattern(double u, double v) {
  return {128 + 100 * std::sin(5 * u + 1), 128 + 100 * std::cos(3 * v + 2 * u), 60 + 150 * u * v};
}

Rgba8Image patternImage(int n) {
  Rgba8Image img{n, n, std::vector<std::uint8_t>(static_cast<size_t>(n) * n * 4, 255)};
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const Eigen::Vector3d c = pattern((x + 0.5) / n, 1 - (y + 0.5) / n);
      for (int k = 0; k < 3; ++k)
        img.pixels[(static_cast<size_t>(y) * n + x) * 4 + k] =
            static_cast<std::uint8_t>(std::lround(c[k]));
    }
  return img;
}

Rgba8Image flat(int n, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  Rgba8Image img{n, n, std::vector<std::uint8_t>(static_cast<size_t>(n) * n * 4, 255)};
  for (size_t i = 0; i < img.pixels.size(); i += 4) {
    img.pixels[i] = r;
    img.pixels[i + 1] = g;
    img.pixels[i + 2] = b;
  }
  return img;
}

// UVs from the grid's xy (size 1), optionally mapped by `map`.
template <class Map>
void setUv(th::Mesh& m, Map map) {
  m.UV.resize(m.V.rows(), 2);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Eigen::Vector2d uv = map(m.V(i, 0), m.V(i, 1));
    m.UV.row(i) = uv.transpose();
  }
  m.FUV = m.F;
}

Eigen::Vector3d texel(const Rgba8Image& img, int x, int y) {
  const std::uint8_t* p = &img.pixels[(static_cast<size_t>(y) * img.width + x) * 4];
  return {double(p[0]), double(p[1]), double(p[2])};
}

TEST(TextureBake, ColourFollowsTheSurfaceAcrossDifferentUvLayouts) {
  th::Mesh source = th::test::gridMesh(20, 1.0, 0.002);  // the "scan": slightly off the fit
  setUv(source, [](double x, double y) { return Eigen::Vector2d(x, y); });
  const Rgba8Image texture = patternImage(128);
  th::Mesh target = th::test::gridMesh(13, 1.0);  // another triangulation, mirrored layout
  // The target's atlas uses a quarter-size island, mirrored in u: a texel's colour must come
  // from the same surface point, not the same UV.
  setUv(target,
        [](double x, double y) { return Eigen::Vector2d(0.1 + 0.5 * (1 - x), 0.2 + 0.5 * y); });
  const Rgba8Image fallback = flat(32, 0, 255, 0);
  calibrate::BakeOptions o;
  o.size = 128;
  o.maxDistance = 0.01;
  const calibrate::BakeResult r = calibrate::bakeTexture(
      target, std::vector<bool>(target.F.rows(), true), {&source, &texture, nullptr}, fallback, o);
  EXPECT_EQ(r.texelsCovered, r.texelsInAtlas);
  EXPECT_NEAR(r.texelsInAtlas, 0.25 * 128 * 128, 0.03 * 128 * 128);
  double worst = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) {
      const double u = (x + 0.5) / 128, v = 1 - (y + 0.5) / 128;
      const double sx = 1 - (u - 0.1) / 0.5, sy = (v - 0.2) / 0.5;  // the surface point
      if (sx < 0.02 || sx > 0.98 || sy < 0.02 || sy > 0.98) continue;
      worst = std::max(worst, (texel(r.image, x, y) - pattern(sx, sy)).cwiseAbs().maxCoeff());
    }
  EXPECT_LT(worst, 6.0) << "a texel far from its surface point's colour";
  // The source's UVs one tile over read the same texels (REPEAT, as glTF and the engine).
  th::Mesh shifted = source;
  shifted.UV.col(0).array() += 1.0;
  shifted.UV.col(1).array() -= 2.0;
  const calibrate::BakeResult w = calibrate::bakeTexture(
      target, std::vector<bool>(target.F.rows(), true), {&shifted, &texture, nullptr}, fallback, o);
  int differing = 0;
  for (size_t i = 0; i < w.image.pixels.size(); ++i)
    differing += std::abs(int(w.image.pixels[i]) - int(r.image.pixels[i])) > 1;
  EXPECT_EQ(differing, 0) << "wrapped UVs read other texels";
  // Outside the island: dilated island colour near it, the fallback far away.
  EXPECT_GT(texel(r.image, 2, 2).y(), 250);
  EXPECT_LT(texel(r.image, 2, 2).x(), 5);
  const Eigen::Vector3d justOutside = texel(r.image, static_cast<int>(0.6 * 128) + 2, 64);
  EXPECT_LT(justOutside.y(), 240) << "the seam was not dilated";
}

TEST(TextureBake, WhatTheInputDoesNotCoverKeepsTheFallbackBlendedAtTheBorder) {
  th::Mesh source = th::test::gridMesh(10, 1.0);
  setUv(source, [](double x, double y) { return Eigen::Vector2d(x, y); });
  // Only the left half of the target has input underneath: drop the source's right half.
  std::vector<int> keep;
  for (Eigen::Index f = 0; f < source.F.rows(); ++f) {
    double cx = 0;
    for (int c = 0; c < 3; ++c) cx += source.V(source.F(f, c), 0) / 3;
    if (cx < 0.5) keep.push_back(static_cast<int>(f));
  }
  th::MatX3i F(keep.size(), 3);
  for (size_t k = 0; k < keep.size(); ++k)
    F.row(static_cast<Eigen::Index>(k)) = source.F.row(keep[k]);
  source.F = F;
  source.FUV = F;
  const Rgba8Image red = flat(16, 255, 0, 0);
  th::Mesh target = th::test::gridMesh(10, 1.0);
  setUv(target, [](double x, double y) { return Eigen::Vector2d(x, y); });
  std::vector<bool> takes(target.F.rows(), true);
  takes[0] = false;  // a part that never takes colour (an eyeball's island)
  calibrate::BakeOptions o;
  o.size = 64;
  o.maxDistance = 0.02;
  o.blendTexels = 6;
  const calibrate::BakeResult r =
      calibrate::bakeTexture(target, takes, {&source, &red, nullptr}, flat(16, 0, 0, 255), o);
  EXPECT_NEAR(r.coveredFraction(), 0.5, 0.06);
  EXPECT_GT(texel(r.image, 10, 32).x(), 250) << "well inside the covered half: the input";
  EXPECT_GT(texel(r.image, 60, 32).z(), 250) << "the uncovered half: the fallback";
  const Eigen::Vector3d border = texel(r.image, 30, 32);  // ~2 texels from the border
  EXPECT_GT(border.x(), 20);
  EXPECT_GT(border.z(), 20) << "no blend at the coverage border";
  EXPECT_GT(texel(r.image, 4, 62).z(), 250) << "the part that takes no colour keeps the fallback";
}

TEST(TextureBake, VertexColoursAreInterpolatedAtTheClosestPoint) {
  th::Mesh source = th::test::gridMesh(16, 1.0, -0.001);
  th::MatX3d colours(source.V.rows(), 3);
  for (Eigen::Index i = 0; i < source.V.rows(); ++i)
    colours.row(i) << source.V(i, 0), source.V(i, 1), 0.5;
  th::Mesh target = th::test::gridMesh(7, 1.0);
  setUv(target, [](double x, double y) { return Eigen::Vector2d(x, y); });
  calibrate::BakeOptions o;
  o.size = 64;
  o.maxDistance = 0.01;
  const calibrate::BakeResult r =
      calibrate::bakeTexture(target, std::vector<bool>(target.F.rows(), true),
                             {&source, nullptr, &colours}, flat(4, 0, 0, 0), o);
  const Eigen::Vector3d c = texel(r.image, 16, 48);  // u ≈ 0.258, v ≈ 0.242
  EXPECT_NEAR(c.x(), 255 * (16.5 / 64), 2.0);
  EXPECT_NEAR(c.y(), 255 * (1 - 48.5 / 64), 2.0);
  EXPECT_NEAR(c.z(), 127.5, 1.0);
}

TEST(TextureBake, BadColourSourcesNameTheField) {
  th::Mesh m = th::test::gridMesh(2, 1.0);
  setUv(m, [](double x, double y) { return Eigen::Vector2d(x, y); });
  const Rgba8Image img = flat(4, 1, 2, 3);
  auto why = [&](const calibrate::ColourSource& s) {
    try {
      calibrate::checkColourSource(s, "head.obj");
    } catch (const th::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(why({&m, &img, nullptr}), "");
  th::Mesh nan = m;
  nan.UV(3, 1) = std::nan("");
  EXPECT_NE(why({&nan, &img, nullptr}).find("texture coordinate 4"), std::string::npos);
  th::Mesh tiled = m;
  tiled.UV(0, 0) = 1.5;  // wraps, as the REPEAT sampler does
  EXPECT_EQ(why({&tiled, &img, nullptr}), "");
  tiled.UV(0, 0) = 1e9;
  EXPECT_NE(why({&tiled, &img, nullptr}).find("within ±1e4"), std::string::npos);
  th::Mesh some = m;
  some.FUV.conservativeResize(3, 3);
  EXPECT_NE(why({&some, &img, nullptr}).find("on only 3 of 8 faces"), std::string::npos);
  const Rgba8Image empty{0, 0, {}};
  EXPECT_NE(why({&m, &empty, nullptr}).find("empty (0×0)"), std::string::npos);
  const Rgba8Image huge{20000, 4, {}};
  EXPECT_NE(why({&m, &huge, nullptr}).find("larger than 16384²"), std::string::npos);
  th::MatX3d colours = th::MatX3d::Constant(m.V.rows() - 1, 3, 0.5);
  EXPECT_NE(why({&m, nullptr, &colours}).find("8 vertex colours for 9 vertices"),
            std::string::npos);
  colours = th::MatX3d::Constant(m.V.rows(), 3, 0.5);
  colours(2, 1) = 1.2;
  EXPECT_NE(why({&m, nullptr, &colours}).find("vertex 3's colour"), std::string::npos);
  EXPECT_NE(why({&m, nullptr, nullptr}).find("either a texture"), std::string::npos);
}

TEST(TextureBake, FidelityOfEqualImagesIsPerfectAndDropsWithNoise) {
  const Rgba8Image a = patternImage(64);
  std::vector<std::uint8_t> mask(64 * 64, 1);
  const calibrate::ImageFidelity same = calibrate::compareMasked(a, a, mask);
  EXPECT_TRUE(std::isinf(same.psnr));
  EXPECT_NEAR(same.ssim, 1.0, 1e-12);
  Rgba8Image b = a;
  for (size_t i = 0; i < b.pixels.size(); i += 4)
    b.pixels[i] =
        static_cast<std::uint8_t>(std::clamp<int>(b.pixels[i] + ((i / 4) % 7) * 6 - 18, 0, 255));
  const calibrate::ImageFidelity noisy = calibrate::compareMasked(a, b, mask);
  EXPECT_LT(noisy.psnr, 35);
  EXPECT_GT(noisy.psnr, 20);
  EXPECT_LT(noisy.ssim, 0.99);
  EXPECT_EQ(noisy.texels, 64 * 64);
}

}  // namespace
