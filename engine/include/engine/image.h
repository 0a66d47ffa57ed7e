#pragma once
// RGBA8 images: PNG I/O (stb) and tolerant comparison for golden tests.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace engine {

struct RgbaImage {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;  // width·height·4, rows top to bottom
};

// Writes atomically (temp file + rename); throws th::EnvironmentError on failure.
// `fast` skips PNG filtering (larger files, several times faster to encode).
void writePng(const std::filesystem::path& path, const RgbaImage& image, bool fast = true);
// The PNG file's bytes. `fast`: no filter search and zlib level 1 (several times faster, about
// a third larger). Deterministic: the bytes depend only on the pixels and `fast`. Not to be
// called with different `fast` values from concurrent threads (stb keeps them in globals).
std::string encodePng(const RgbaImage& image, bool fast = true);
// PNG or JPEG through th::readImageFile (regular file, size caps before decoding); throws
// th::InputError naming the file when it cannot be read or decoded.
RgbaImage readPng(const std::filesystem::path& path);

// Halves the image (2×2 box filter) until both sides are ≤ maxSide. Keeps RGBA.
void downscaleToFit(RgbaImage& image, int maxSide);

struct ImageDiff {
  int maxChannelDiff = 0;    // over all pixels and channels
  double fractionAbove = 0;  // pixels whose max channel diff exceeds the threshold
  bool sizeMismatch = false;
  RgbaImage diff;  // |a−b| per channel ×4, opaque (for a human to look at)
};
ImageDiff compareImages(const RgbaImage& a, const RgbaImage& b, int threshold);

}  // namespace engine
