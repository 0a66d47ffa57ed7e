#include "calibrate/texture_bake.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "calibrate/parallel.h"
#include "calibrate/triangle_bvh.h"
#include "common/error.h"

namespace calibrate {
namespace {

using Rgb = Eigen::Vector3d;  // linear in the file's 8-bit values, 0..255

// Bilinear sample at (u, v), v up, texel centres at (i + 0.5) / width, wrapping as the
// engine's and glTF's default REPEAT sampler does (a UV of 1.02 reads 0.02).
Rgb sampleBilinear(const Rgba8Image& img, double u, double v) {
  const double x = (u - std::floor(u)) * img.width - 0.5;
  const double y = (1.0 - (v - std::floor(v))) * img.height - 0.5;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int xi, int yi) {
    xi = ((xi % img.width) + img.width) % img.width;
    yi = ((yi % img.height) + img.height) % img.height;
    const std::uint8_t* p = &img.pixels[(static_cast<size_t>(yi) * img.width + xi) * 4];
    return Rgb(p[0], p[1], p[2]);
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

enum : std::uint8_t { kEmpty = 0, kCovered = 1, kUncovered = 2, kOtherPart = 3 };

// Texel-space distance (8-connected chamfer, 1 and √2) from every texel to the nearest texel in
// `sources`, capped at `cap`. Two passes (Borgefors 1986).
std::vector<float> chamfer(const std::vector<std::uint8_t>& isSource, int n, float cap) {
  std::vector<float> d(isSource.size(), cap);
  for (size_t i = 0; i < isSource.size(); ++i)
    if (isSource[i]) d[i] = 0;
  const float s2 = std::sqrt(2.0f);
  auto relax = [&](int x, int y, int dx, int dy, float w) {
    const int nx = x + dx, ny = y + dy;
    if (nx < 0 || ny < 0 || nx >= n || ny >= n) return;
    float& here = d[static_cast<size_t>(y) * n + x];
    here = std::min(here, d[static_cast<size_t>(ny) * n + nx] + w);
  };
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      relax(x, y, -1, 0, 1);
      relax(x, y, 0, -1, 1);
      relax(x, y, -1, -1, s2);
      relax(x, y, 1, -1, s2);
    }
  for (int y = n - 1; y >= 0; --y)
    for (int x = n - 1; x >= 0; --x) {
      relax(x, y, 1, 0, 1);
      relax(x, y, 0, 1, 1);
      relax(x, y, 1, 1, s2);
      relax(x, y, -1, 1, s2);
    }
  return d;
}

}  // namespace

void checkColourSource(const ColourSource& s, const std::string& file) {
  if (!s.mesh || (s.texture == nullptr) == (s.vertexColours == nullptr))
    throw th::InputError(file, 0, "needs either a texture with UVs or per-vertex colours");
  const th::Mesh& m = *s.mesh;
  if (s.texture) {
    const Rgba8Image& t = *s.texture;
    if (t.width <= 0 || t.height <= 0)
      throw th::InputError(file, 0, "the texture is empty (0×0)", "texture");
    if (t.width > 16384 || t.height > 16384)
      throw th::InputError(file, 0,
                           "the texture is " + std::to_string(t.width) + "×" +
                               std::to_string(t.height) + ", larger than 16384²",
                           "texture");
    if (t.pixels.size() != static_cast<size_t>(t.width) * t.height * 4)
      throw th::InputError(file, 0, "the texture's pixel count does not match its size", "texture");
    if (!m.hasUV())
      throw th::InputError(file, 0,
                           "a texture but texture coordinates on only " +
                               std::to_string(m.FUV.rows()) + " of " + std::to_string(m.F.rows()) +
                               " faces",
                           "vt");
    // Outside [0, 1] wraps (REPEAT, glTF's default and the engine's sampler); what cannot be
    // wrapped meaningfully — NaN, infinity, or beyond ±1e4 where a double loses the texel — is
    // refused.
    for (Eigen::Index i = 0; i < m.UV.rows(); ++i)
      for (int c = 0; c < 2; ++c) {
        const double x = m.UV(i, c);
        if (!(std::abs(x) <= 1e4))
          throw th::InputError(file, 0,
                               "texture coordinate " + std::to_string(i + 1) + " is " +
                                   std::to_string(x) + " (not a finite number within ±1e4)",
                               "vt");
      }
    for (Eigen::Index f = 0; f < m.FUV.rows(); ++f)
      for (int c = 0; c < 3; ++c)
        if (m.FUV(f, c) < 0 || m.FUV(f, c) >= m.UV.rows())
          throw th::InputError(file, 0, "face " + std::to_string(f + 1) + " names a missing vt",
                               "f");
  } else {
    const th::MatX3d& c = *s.vertexColours;
    if (c.rows() != m.V.rows())
      throw th::InputError(file, 0,
                           std::to_string(c.rows()) + " vertex colours for " +
                               std::to_string(m.V.rows()) + " vertices",
                           "v");
    for (Eigen::Index i = 0; i < c.rows(); ++i)
      for (int k = 0; k < 3; ++k)
        if (!(c(i, k) >= 0 && c(i, k) <= 1))
          throw th::InputError(
              file, 0, "vertex " + std::to_string(i + 1) + "'s colour is outside [0, 1]", "v");
  }
}

BakeResult bakeTexture(const th::Mesh& target, const std::vector<bool>& takesColour,
                       const ColourSource& source, const Rgba8Image& fallback,
                       const BakeOptions& o) {
  const int n = o.size;
  const size_t texels = static_cast<size_t>(n) * n;
  std::vector<int> texelFace(texels, -1);
  std::vector<Eigen::Vector3f> texelBary(texels, Eigen::Vector3f::Zero());
  std::vector<std::uint8_t> state(texels, kEmpty);

  // Rasterise every target face in UV space at texel centres (half-open edges by a tiny
  // inward tolerance, so shared UV edges are covered once and seams have no cracks).
  for (Eigen::Index f = 0; f < target.F.rows(); ++f) {
    std::array<Eigen::Vector2d, 3> p;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector2d uv = target.UV.row(target.FUV(f, c)).transpose();
      p[static_cast<size_t>(c)] = {uv.x() * n, (1.0 - uv.y()) * n};
    }
    const double area =
        (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
    if (!(std::abs(area) > 1e-12)) continue;
    const double lo_x = std::min({p[0].x(), p[1].x(), p[2].x()});
    const double hi_x = std::max({p[0].x(), p[1].x(), p[2].x()});
    const double lo_y = std::min({p[0].y(), p[1].y(), p[2].y()});
    const double hi_y = std::max({p[0].y(), p[1].y(), p[2].y()});
    const int x0 = std::max(0, static_cast<int>(std::floor(lo_x - 0.5)));
    const int x1 = std::min(n - 1, static_cast<int>(std::ceil(hi_x - 0.5)));
    const int y0 = std::max(0, static_cast<int>(std::floor(lo_y - 0.5)));
    const int y1 = std::min(n - 1, static_cast<int>(std::ceil(hi_y - 0.5)));
    const bool colour = takesColour[static_cast<size_t>(f)];
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        auto edge = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
          return ((b - a).x() * (q - a).y() - (b - a).y() * (q - a).x()) / area;
        };
        const double w0 = edge(p[1], p[2]), w1 = edge(p[2], p[0]), w2 = edge(p[0], p[1]);
        if (w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9) continue;
        const size_t i = static_cast<size_t>(y) * n + x;
        texelFace[i] = static_cast<int>(f);
        texelBary[i] =
            Eigen::Vector3f(static_cast<float>(w0), static_cast<float>(w1), static_cast<float>(w2));
        state[i] = colour ? kCovered : kOtherPart;
      }
  }

  // Colour every covered texel from the closest input point (rows in parallel).
  const th::Mesh& src = *source.mesh;
  const TriangleBvh bvh(src.V, src.F);
  std::vector<Rgb> colour(texels, Rgb::Zero());
  std::vector<Rgb> base(texels, Rgb::Zero());
  parallelFor(n, [&](long long row) {
    int hint = -1;
    for (int x = 0; x < n; ++x) {
      const size_t i = static_cast<size_t>(row) * n + x;
      base[i] = sampleBilinear(fallback, (x + 0.5) / n, 1.0 - (row + 0.5) / n);
      if (state[i] != kCovered) continue;
      const int f = texelFace[i];
      const Eigen::Vector3d w = texelBary[i].cast<double>();
      Eigen::Vector3d pt = Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c) pt += w[c] * target.V.row(target.F(f, c)).transpose();
      const SurfacePoint sp = bvh.closest(pt, hint);
      hint = sp.face;
      if (!(sp.distance <= o.maxDistance)) {
        state[i] = kUncovered;
        continue;
      }
      if (source.texture) {
        Eigen::Vector2d uv = Eigen::Vector2d::Zero();
        for (int c = 0; c < 3; ++c)
          uv += sp.barycentric[c] * src.UV.row(src.FUV(sp.face, c)).transpose();
        colour[i] = sampleBilinear(*source.texture, uv.x(), uv.y());
      } else {
        Rgb c = Rgb::Zero();
        for (int k = 0; k < 3; ++k)
          c += sp.barycentric[k] * source.vertexColours->row(src.F(sp.face, k)).transpose() * 255.0;
        colour[i] = c;
      }
    }
  });

  BakeResult result;
  for (std::uint8_t s : state) {
    result.texelsInAtlas += s == kCovered || s == kUncovered;
    result.texelsCovered += s == kCovered;
  }

  // Blend into the fallback near texels the input could not colour (same island).
  std::vector<std::uint8_t> notCovered(texels);
  for (size_t i = 0; i < texels; ++i)
    notCovered[i] = state[i] == kUncovered || state[i] == kOtherPart;
  const std::vector<float> toUncovered =
      chamfer(notCovered, n, static_cast<float>(std::max(o.blendTexels, 1.0)));
  std::vector<Rgb> out(texels);
  for (size_t i = 0; i < texels; ++i) {
    if (state[i] == kCovered) {
      const double a = std::min(1.0, toUncovered[i] / std::max(o.blendTexels, 1.0));
      out[i] = a * colour[i] + (1 - a) * base[i];
    } else {
      out[i] = base[i];
    }
  }

  // Dilate: empty texels next to an island take the mean of their filled neighbours, ring by
  // ring, so bilinear filtering and mip-maps at the seams read the island's colour.
  std::vector<std::uint8_t> filled(texels);
  for (size_t i = 0; i < texels; ++i) filled[i] = state[i] != kEmpty;
  for (int ring = 0; ring < o.dilateTexels; ++ring) {
    std::vector<size_t> grown;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const size_t i = static_cast<size_t>(y) * n + x;
        if (filled[i]) continue;
        Rgb sum = Rgb::Zero();
        int count = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= n || ny >= n) continue;
            const size_t j = static_cast<size_t>(ny) * n + nx;
            if (filled[j]) {
              sum += out[j];
              ++count;
            }
          }
        if (count > 0) {
          out[i] = sum / count;
          grown.push_back(i);
        }
      }
    if (grown.empty()) break;
    for (size_t i : grown) filled[i] = 1;
  }

  result.image.width = result.image.height = n;
  result.image.pixels.resize(texels * 4);
  for (size_t i = 0; i < texels; ++i) {
    for (int c = 0; c < 3; ++c)
      result.image.pixels[i * 4 + static_cast<size_t>(c)] =
          static_cast<std::uint8_t>(std::lround(std::clamp(out[i][c], 0.0, 255.0)));
    result.image.pixels[i * 4 + 3] = 255;
  }
  return result;
}

ImageFidelity compareMasked(const Rgba8Image& a, const Rgba8Image& b,
                            const std::vector<std::uint8_t>& mask) {
  ImageFidelity r;
  if (a.width != b.width || a.height != b.height) return r;
  const int w = a.width, h = a.height;
  double se = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    ++r.texels;
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.pixels[i * 4 + c]) - double(b.pixels[i * 4 + c]);
      se += d * d;
    }
  }
  if (r.texels == 0) return r;
  const double mse = se / (3.0 * r.texels);
  r.psnr = mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : std::numeric_limits<double>::infinity();
  auto luma = [](const Rgba8Image& img, size_t i) {
    return 0.299 * img.pixels[i * 4] + 0.587 * img.pixels[i * 4 + 1] +
           0.114 * img.pixels[i * 4 + 2];
  };
  const double c1 = std::pow(0.01 * 255, 2), c2 = std::pow(0.03 * 255, 2);
  double sum = 0;
  int windows = 0;
  for (int y = 0; y + 8 <= h; y += 4)
    for (int x = 0; x + 8 <= w; x += 4) {
      bool all = true;
      double ma = 0, mb = 0;
      for (int dy = 0; dy < 8 && all; ++dy)
        for (int dx = 0; dx < 8; ++dx) {
          const size_t i = static_cast<size_t>(y + dy) * w + (x + dx);
          if (!mask[i]) {
            all = false;
            break;
          }
          ma += luma(a, i);
          mb += luma(b, i);
        }
      if (!all) continue;
      ma /= 64;
      mb /= 64;
      double va = 0, vb = 0, cov = 0;
      for (int dy = 0; dy < 8; ++dy)
        for (int dx = 0; dx < 8; ++dx) {
          const size_t i = static_cast<size_t>(y + dy) * w + (x + dx);
          const double da = luma(a, i) - ma, db = luma(b, i) - mb;
          va += da * da;
          vb += db * db;
          cov += da * db;
        }
      va /= 63;
      vb /= 63;
      cov /= 63;
      sum += ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
      ++windows;
    }
  r.ssim = windows > 0 ? sum / windows : 0;
  return r;
}

}  // namespace calibrate
