// th_preview_face: a tiny CPU rasteriser for looking at faces before (and besides) the Vulkan
// renderer: z-buffer, interpolated normals, Lambert + ambient, optional texture (PNG via stb).
//   th_preview_face MESH.obj [--texture T.png] [--out PREFIX] [--size N] [--yaw DEG]...
// Writes PREFIX_front.png, PREFIX_three_quarter.png, PREFIX_profile.png (or one image per
// --yaw given). Orthographic views around the +y axis, camera on +z.
#include <stb_image.h>
#include <stb_image_write.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/obj_io.h"

namespace {

struct Texture {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  Eigen::Vector3d sample(double u, double v) const {
    if (w == 0) return Eigen::Vector3d(0.8, 0.65, 0.55);
    const int x = std::clamp(static_cast<int>(u * w), 0, w - 1);
    const int y = std::clamp(static_cast<int>((1.0 - v) * h), 0, h - 1);
    const unsigned char* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
    return Eigen::Vector3d(p[0], p[1], p[2]) / 255.0;
  }
};

void render(const th::Mesh& mesh, const Texture& tex, double yawDeg, int size,
            const std::string& path) {
  const double yaw = yawDeg * std::numbers::pi / 180.0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  th::MatX3d V = (mesh.V * R.transpose());
  const th::MatX3d N = th::vertexNormals(V, mesh.F);
  const th::Aabb box = th::boundingBox(mesh.V);
  const Eigen::Vector3d c = box.center();
  const double extent = box.extent().maxCoeff() * 1.08;
  const int W = size, H = size;
  std::vector<double> depth(static_cast<size_t>(W) * H, -1e300);
  std::vector<unsigned char> img(static_cast<size_t>(W) * H * 3, 0);
  for (size_t i = 0; i < img.size(); i += 3) {
    img[i] = 40;
    img[i + 1] = 44;
    img[i + 2] = 52;
  }
  const Eigen::Vector3d light = Eigen::Vector3d(-0.35, 0.45, 1.0).normalized();
  auto toPixel = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d((p.x() - c.x()) / extent * W + 0.5 * W,
                           (c.y() - p.y()) / extent * H + 0.5 * H, p.z());
  };
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    Eigen::Vector3d s[3];
    for (int k = 0; k < 3; ++k) s[k] = toPixel(V.row(mesh.F(f, k)).transpose());
    const double area = (s[1].x() - s[0].x()) * (s[2].y() - s[0].y()) -
                        (s[2].x() - s[0].x()) * (s[1].y() - s[0].y());
    if (area >= 0) continue;  // back-facing (y flipped on screen)
    const int x0 =
        std::max(0, static_cast<int>(std::floor(std::min({s[0].x(), s[1].x(), s[2].x()}))));
    const int x1 =
        std::min(W - 1, static_cast<int>(std::ceil(std::max({s[0].x(), s[1].x(), s[2].x()}))));
    const int y0 =
        std::max(0, static_cast<int>(std::floor(std::min({s[0].y(), s[1].y(), s[2].y()}))));
    const int y1 =
        std::min(H - 1, static_cast<int>(std::ceil(std::max({s[0].y(), s[1].y(), s[2].y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        double b[3];
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector3d& a = s[(k + 1) % 3];
          const Eigen::Vector3d& d = s[(k + 2) % 3];
          b[k] = ((d.x() - a.x()) * (py - a.y()) - (px - a.x()) * (d.y() - a.y())) / area;
        }
        if (b[0] < 0 || b[1] < 0 || b[2] < 0) continue;
        const double z = b[0] * s[0].z() + b[1] * s[1].z() + b[2] * s[2].z();
        const size_t idx = static_cast<size_t>(y) * W + x;
        if (z <= depth[idx]) continue;
        depth[idx] = z;
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        for (int k = 0; k < 3; ++k) n += b[k] * N.row(mesh.F(f, k)).transpose();
        n.normalize();
        Eigen::Vector3d albedo(0.8, 0.65, 0.55);
        if (mesh.hasUV()) {
          double u = 0, v = 0;
          for (int k = 0; k < 3; ++k) {
            u += b[k] * mesh.UV(mesh.FUV(f, k), 0);
            v += b[k] * mesh.UV(mesh.FUV(f, k), 1);
          }
          albedo = tex.sample(u, v);
        }
        const Eigen::Vector3d viewLight = R * light;  // light fixed to the camera
        (void)viewLight;
        const double lambert = std::max(0.0, n.dot(light));
        const Eigen::Vector3d col = albedo * (0.28 + 0.8 * lambert);
        for (int k = 0; k < 3; ++k)
          img[idx * 3 + static_cast<size_t>(k)] =
              static_cast<unsigned char>(std::clamp(col[k], 0.0, 1.0) * 255.0 + 0.5);
      }
  }
  if (!stbi_write_png(path.c_str(), W, H, 3, img.data(), W * 3))
    throw th::EnvironmentError("cannot write " + path);
  std::cout << "wrote " << path << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 2) {
      std::cerr << "usage: th_preview_face MESH.obj [--texture T.png] [--out PREFIX] [--size N] "
                   "[--yaw DEG]...\n";
      return 2;
    }
    std::string meshPath = argv[1], texPath, out = "preview";
    int size = 640;
    std::vector<double> yaws;
    for (int i = 2; i + 1 < argc; i += 2) {
      const std::string k = argv[i];
      if (k == "--texture")
        texPath = argv[i + 1];
      else if (k == "--out")
        out = argv[i + 1];
      else if (k == "--size")
        size = std::stoi(argv[i + 1]);
      else if (k == "--yaw")
        yaws.push_back(std::stod(argv[i + 1]));
      else
        throw th::InputError("argv", i, "unknown option " + k);
    }
    const th::Mesh mesh = th::readObj(meshPath);
    Texture tex;
    if (!texPath.empty()) {
      int n = 0;
      unsigned char* data = stbi_load(texPath.c_str(), &tex.w, &tex.h, &n, 3);
      if (!data) throw th::InputError(texPath, 0, "cannot read the PNG texture");
      tex.rgb.assign(data, data + static_cast<size_t>(tex.w) * tex.h * 3);
      stbi_image_free(data);
    }
    if (yaws.empty()) {
      render(mesh, tex, 0, size, out + "_front.png");
      render(mesh, tex, -35, size, out + "_three_quarter.png");
      render(mesh, tex, -90, size, out + "_profile.png");
    } else {
      for (double y : yaws)
        render(mesh, tex, y, size, out + "_yaw" + std::to_string(static_cast<int>(y)) + ".png");
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
