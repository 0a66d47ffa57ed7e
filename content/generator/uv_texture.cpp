#include "uv_texture.h"

#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "common/atomic_file.h"
#include "feature_points.h"
#include "head_sculpt.h"

namespace content {
namespace {

using Vec2 = Eigen::Vector2d;

// Swatch centres in the bottom strip (u, v).
const Vec2 kLeftEyeDisc(0.12, 0.125), kRightEyeDisc(0.37, 0.125);
const double kEyeDiscRadius = 0.11;
// Ears get planar charts (seen along x): the cylinder would overlap them with the scalp.
const Vec2 kLeftEarOrigin(0.5, 0.02), kRightEarOrigin(0.64, 0.02);
const double kEarScale = 0.028;  // chart units per cm; ears span z ∈ [−4, 1], y ∈ [−3, 5]
const Vec2 kTeethSwatch(0.84, 0.05), kTongueSwatch(0.84, 0.14), kMouthSwatch(0.84, 0.23),
    kSocketSwatch(0.94, 0.19), kNostrilSwatch(0.94, 0.06);
const double kSwatchHalf = 0.035;
Vec2 earUv(const Vec3& p) {
  return (p.x() > 0 ? kLeftEarOrigin : kRightEarOrigin) +
         kEarScale * Vec2(p.z() + 4.0, p.y() + 3.0);
}
bool isEarFace(const Vec3& centroid) {
  return std::abs(centroid.x()) > 5.8 && earDistance(centroid) < 0.03 &&
         headWithoutEarsDistance(centroid) > 0.05;
}

const double kYLow = -12.8, kYHigh = 13.0, kAxisZ = -0.5;

double cylU(const Vec3& p) {
  return 0.5 + std::atan2(p.x(), p.z() - kAxisZ) / (2 * std::numbers::pi);
}
double cylV(const Vec3& p) {
  return 0.25 + 0.75 * (p.y() - kYLow) / (kYHigh - kYLow);
}
// The chart's u range [0, 1.04] (seam faces reach past 1) squeezed into the texture.
double squeezeU(double u) {
  return 0.005 + u * 0.99 / 1.04;
}

Eigen::Vector3d eyeColour(double r) {  // r: distance from the pupil / eyeball radius, in the disc
  const HeadShape& s = headShape();
  const double iris = s.irisRadius / s.eyeRadius, pupil = iris / 3.0;
  if (r < pupil) return {0.03, 0.03, 0.03};
  if (r < iris) {
    const double t = (r - pupil) / (iris - pupil);
    return Eigen::Vector3d(0.30, 0.22, 0.14) * (1.0 - 0.35 * t) +
           Eigen::Vector3d(0.05, 0.04, 0.03) * (t > 0.85);
  }
  return {0.92, 0.90, 0.86};
}

struct Baker {
  Texture& tex;
  std::vector<char> filled;
  void put(int x, int y, const Eigen::Vector3d& c) {
    const size_t i = static_cast<size_t>(y) * tex.size + x;
    for (int k = 0; k < 3; ++k)
      tex.rgb[i * 3 + static_cast<size_t>(k)] =
          static_cast<unsigned char>(std::clamp(c[k], 0.0, 1.0) * 255.0 + 0.5);
    filled[i] = 1;
  }
  // Rasterises a UV triangle, calling colour(barycentrics) per covered texel (with a half-texel
  // conservative margin so seams do not show background).
  template <class Fn>
  void triangle(const Vec2 uv[3], Fn colour) {
    const int n = tex.size;
    Vec2 s[3];
    for (int k = 0; k < 3; ++k) s[k] = Vec2(uv[k].x() * n, (1.0 - uv[k].y()) * n);
    const double area = (s[1].x() - s[0].x()) * (s[2].y() - s[0].y()) -
                        (s[2].x() - s[0].x()) * (s[1].y() - s[0].y());
    if (std::abs(area) < 1e-12) return;
    const int x0 =
        std::max(0, static_cast<int>(std::floor(std::min({s[0].x(), s[1].x(), s[2].x()})) - 1));
    const int x1 =
        std::min(n - 1, static_cast<int>(std::ceil(std::max({s[0].x(), s[1].x(), s[2].x()})) + 1));
    const int y0 =
        std::max(0, static_cast<int>(std::floor(std::min({s[0].y(), s[1].y(), s[2].y()})) - 1));
    const int y1 =
        std::min(n - 1, static_cast<int>(std::ceil(std::max({s[0].y(), s[1].y(), s[2].y()})) + 1));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        double b[3];
        for (int k = 0; k < 3; ++k) {
          const Vec2& a = s[(k + 1) % 3];
          const Vec2& c = s[(k + 2) % 3];
          b[k] = ((c.x() - a.x()) * (py - a.y()) - (px - a.x()) * (c.y() - a.y())) / area;
        }
        const double margin = -0.7 / std::sqrt(std::abs(area));
        if (b[0] < margin || b[1] < margin || b[2] < margin) continue;
        put(x, y, colour(b));
      }
  }
  void dilate(int passes) {
    const int n = tex.size;
    for (int pass = 0; pass < passes; ++pass) {
      std::vector<char> next = filled;
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const size_t i = static_cast<size_t>(y) * n + x;
          if (filled[i]) continue;
          int sum[3] = {0, 0, 0}, cnt = 0;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int xx = x + dx, yy = y + dy;
              if (xx < 0 || yy < 0 || xx >= n || yy >= n) continue;
              const size_t j = static_cast<size_t>(yy) * n + xx;
              if (!filled[j]) continue;
              for (int k = 0; k < 3; ++k) sum[k] += tex.rgb[j * 3 + static_cast<size_t>(k)];
              ++cnt;
            }
          if (!cnt) continue;
          for (int k = 0; k < 3; ++k)
            tex.rgb[i * 3 + static_cast<size_t>(k)] = static_cast<unsigned char>(sum[k] / cnt);
          next[i] = 1;
        }
      filled = next;
    }
  }
};

}  // namespace

Texture assignUvAndBake(th::Mesh& mesh, const std::vector<int>& partOfVertex, int size) {
  Texture tex;
  tex.size = size;
  tex.rgb.assign(static_cast<size_t>(size) * size * 3, 0);
  Baker baker{tex, std::vector<char>(static_cast<size_t>(size) * size, 0)};
  const HeadShape& shape = headShape();
  std::vector<Vec2> uvs;
  mesh.FUV.resize(mesh.F.rows(), 3);
  auto addUv = [&](const Vec2& uv) {
    uvs.push_back(uv);
    return static_cast<int>(uvs.size() - 1);
  };
  // One shared UV per swatch.
  const int teethUv = addUv(kTeethSwatch), tongueUv = addUv(kTongueSwatch),
            mouthUv = addUv(kMouthSwatch), socketUv = addUv(kSocketSwatch),
            nostrilUv = addUv(kNostrilSwatch);
  auto swatch = [&](const Vec2& c, const Eigen::Vector3d& colour) {
    const Vec2 q[3] = {c + Vec2(-kSwatchHalf, -kSwatchHalf), c + Vec2(kSwatchHalf, -kSwatchHalf),
                       c + Vec2(kSwatchHalf, kSwatchHalf)};
    const Vec2 r[3] = {c + Vec2(-kSwatchHalf, -kSwatchHalf), c + Vec2(kSwatchHalf, kSwatchHalf),
                       c + Vec2(-kSwatchHalf, kSwatchHalf)};
    baker.triangle(q, [&](const double*) { return colour; });
    baker.triangle(r, [&](const double*) { return colour; });
  };
  swatch(kTeethSwatch, {0.90, 0.88, 0.80});
  swatch(kTongueSwatch, {0.72, 0.36, 0.38});
  swatch(kMouthSwatch, {0.28, 0.08, 0.09});
  swatch(kSocketSwatch, {0.35, 0.18, 0.16});
  swatch(kNostrilSwatch, {0.25, 0.10, 0.09});
  // Per-vertex skin and eye UVs (seam faces get duplicates below).
  std::vector<int> vertexUv(static_cast<size_t>(mesh.vertexCount()), -1);
  for (int i = 0; i < mesh.vertexCount(); ++i) {
    const Vec3 p = mesh.V.row(i).transpose();
    const int part = partOfVertex[static_cast<size_t>(i)];
    if (part == kSkin) {
      vertexUv[static_cast<size_t>(i)] = addUv(Vec2(squeezeU(cylU(p)), cylV(p)));
    } else if (part == kLeftEye || part == kRightEye) {
      const Vec3 c(part == kLeftEye ? shape.eyeCentre.x() : -shape.eyeCentre.x(),
                   shape.eyeCentre.y(), shape.eyeCentre.z());
      const Vec2 d((p.x() - c.x()) / shape.eyeRadius, (p.y() - c.y()) / shape.eyeRadius);
      vertexUv[static_cast<size_t>(i)] =
          addUv((part == kLeftEye ? kLeftEyeDisc : kRightEyeDisc) + kEyeDiscRadius * d);
    }
  }
  std::vector<std::pair<int, Vec3>> skinFaces;  // outer-skin faces, baked after the UVs exist
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int a = mesh.F(f, 0);
    const int part = partOfVertex[static_cast<size_t>(a)];
    if (part == kSkin) {
      const Vec3 centroid =
          (mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)) + mesh.V.row(mesh.F(f, 2)))
              .transpose() /
          3.0;
      const SkinRegion region = skinRegion(centroid);
      if (region == SkinRegion::MouthInterior) {
        mesh.FUV.row(f).setConstant(mouthUv);
        continue;
      }
      if (region == SkinRegion::SocketInterior) {
        mesh.FUV.row(f).setConstant(socketUv);
        continue;
      }
      if (region == SkinRegion::NostrilInterior) {
        mesh.FUV.row(f).setConstant(nostrilUv);
        continue;
      }
      if (isEarFace(centroid)) {
        for (int k = 0; k < 3; ++k)
          mesh.FUV(f, k) = addUv(earUv(mesh.V.row(mesh.F(f, k)).transpose()));
        skinFaces.push_back({static_cast<int>(f), centroid});
        continue;
      }
      double u[3];
      for (int k = 0; k < 3; ++k) u[k] = cylU(mesh.V.row(mesh.F(f, k)).transpose());
      const bool seam = std::max({u[0], u[1], u[2]}) - std::min({u[0], u[1], u[2]}) > 0.5;
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.F(f, k);
        if (seam && u[k] < 0.5) {
          const Vec3 p = mesh.V.row(v).transpose();
          mesh.FUV(f, k) = addUv(Vec2(squeezeU(u[k] + 1.0), cylV(p)));
        } else {
          mesh.FUV(f, k) = vertexUv[static_cast<size_t>(v)];
        }
      }
      skinFaces.push_back({static_cast<int>(f), centroid});
    } else if (part == kLeftEye || part == kRightEye) {
      for (int k = 0; k < 3; ++k) mesh.FUV(f, k) = vertexUv[static_cast<size_t>(mesh.F(f, k))];
    } else if (part == kTongue) {
      mesh.FUV.row(f).setConstant(tongueUv);
    } else if (part == kSpineMarker) {
      mesh.FUV.row(f).setConstant(mouthUv);
    } else {
      mesh.FUV.row(f).setConstant(teethUv);
    }
  }
  mesh.UV.resize(static_cast<Eigen::Index>(uvs.size()), 2);
  for (size_t i = 0; i < uvs.size(); ++i)
    mesh.UV.row(static_cast<Eigen::Index>(i)) = uvs[i].transpose();
  for (const auto& [f, centroid] : skinFaces) {
    Vec2 uv[3];
    Vec3 p[3];
    for (int k = 0; k < 3; ++k) {
      uv[k] = mesh.UV.row(mesh.FUV(f, k)).transpose();
      p[k] = mesh.V.row(mesh.F(f, k)).transpose();
    }
    baker.triangle(
        uv, [&](const double* b) { return skinColour(b[0] * p[0] + b[1] * p[1] + b[2] * p[2]); });
  }
  // Eye discs: painted analytically.
  for (const Vec2& c : {kLeftEyeDisc, kRightEyeDisc}) {
    const int n = size;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const Vec2 uv((x + 0.5) / n, 1.0 - (y + 0.5) / n);
        const double r = (uv - c).norm() / kEyeDiscRadius;
        if (r <= 1.02) baker.put(x, y, eyeColour(r));
      }
  }
  baker.dilate(6);
  return tex;
}

void writePng(const std::string& path, const Texture& texture) {
  std::string bytes;
  auto sink = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                               static_cast<size_t>(size));
  };
  if (!stbi_write_png_to_func(sink, &bytes, texture.size, texture.size, 3, texture.rgb.data(),
                              texture.size * 3))
    throw std::runtime_error("PNG encoding failed for " + path);
  th::writeFileAtomically(path, bytes);
}

}  // namespace content
