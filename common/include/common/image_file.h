#pragma once
// 8-bit RGBA images read from PNG or JPEG and written as PNG (stb_image, Debian's libstb), for
// the textures of input heads and fitted faces. GPU-free; the engine has its own PNG path for
// rendered frames.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace th {

struct Rgba8Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // width·height·4, rows top to bottom
};

// The largest side a texture may have (a 16384² RGBA image is 1 GiB decoded).
constexpr int kMaxImageSide = 16384;

// Decodes PNG or JPEG bytes (by content, not by name). The size is read from the header first:
// 0×0 or a side beyond kMaxImageSide is an InputError naming `name` before anything is decoded;
// so is data that is neither format or does not decode.
Rgba8Image decodeImage(std::string_view bytes, const std::string& name);
// readWholeFile (regular file, size cap) + decodeImage.
Rgba8Image readImageFile(const std::filesystem::path& path);
// Writes a PNG atomically; th::EnvironmentError when it cannot be written.
void writePngFile(const std::filesystem::path& path, const Rgba8Image& image);

}  // namespace th
