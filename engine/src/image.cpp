#include "engine/image.h"

#include <stb_image_write.h>

#include <algorithm>
#include <cstdlib>
#include <string>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/image_file.h"

namespace engine {

std::string encodePng(const RgbaImage& image, bool fast) {
  if (image.width <= 0 || image.height <= 0) throw th::EnvironmentError("encodePng: empty image");
  // libstb reads these settings from globals; 0 = no filter (fast), -1 = default search.
  stbi_write_force_png_filter = fast ? 0 : -1;
  stbi_write_png_compression_level = fast ? 1 : 8;
  std::string png;
  png.reserve(image.pixels.size() / 2);
  auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                               static_cast<size_t>(size));
  };
  if (!stbi_write_png_to_func(append, &png, image.width, image.height, 4, image.pixels.data(),
                              image.width * 4))
    throw th::EnvironmentError("PNG encoding failed");
  return png;
}

void writePng(const std::filesystem::path& path, const RgbaImage& image, bool fast) {
  th::writeFileAtomically(path, encodePng(image, fast));
}

RgbaImage readPng(const std::filesystem::path& path) {
  // One image reader (common/image_file.h): regular files only, size and side caps checked
  // before decoding, errors naming the file.
  th::Rgba8Image decoded = th::readImageFile(path);
  RgbaImage img;
  img.width = decoded.width;
  img.height = decoded.height;
  img.pixels = std::move(decoded.pixels);
  return img;
}

void downscaleToFit(RgbaImage& image, int maxSide) {
  while (image.width > maxSide || image.height > maxSide) {
    const int w = std::max(1, image.width / 2), h = std::max(1, image.height / 2);
    std::vector<uint8_t> out(static_cast<size_t>(w) * h * 4);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 4; ++c) {
          int sum = 0;
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
              const int sx = std::min(2 * x + dx, image.width - 1),
                        sy = std::min(2 * y + dy, image.height - 1);
              sum += image.pixels[(static_cast<size_t>(sy) * image.width + sx) * 4 + c];
            }
          out[(static_cast<size_t>(y) * w + x) * 4 + c] = static_cast<uint8_t>((sum + 2) / 4);
        }
    image.width = w;
    image.height = h;
    image.pixels = std::move(out);
  }
}

ImageDiff compareImages(const RgbaImage& a, const RgbaImage& b, int threshold) {
  ImageDiff d;
  if (a.width != b.width || a.height != b.height || a.pixels.size() != b.pixels.size()) {
    d.sizeMismatch = true;
    d.maxChannelDiff = 255;
    d.fractionAbove = 1.0;
    return d;
  }
  d.diff.width = a.width;
  d.diff.height = a.height;
  d.diff.pixels.assign(a.pixels.size(), 255);
  size_t above = 0;
  const size_t count = static_cast<size_t>(a.width) * a.height;
  for (size_t p = 0; p < count; ++p) {
    int worst = 0;
    for (int c = 0; c < 4; ++c) {
      const int delta = std::abs(int(a.pixels[4 * p + c]) - int(b.pixels[4 * p + c]));
      worst = std::max(worst, delta);
      if (c < 3) d.diff.pixels[4 * p + c] = static_cast<uint8_t>(std::min(255, delta * 4));
    }
    d.maxChannelDiff = std::max(d.maxChannelDiff, worst);
    if (worst > threshold) ++above;
  }
  d.fractionAbove = count ? static_cast<double>(above) / static_cast<double>(count) : 0.0;
  return d;
}

}  // namespace engine
