#include "common/image_file.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <limits>

#include "common/atomic_file.h"
#include "common/error.h"

namespace th {

Rgba8Image decodeImage(std::string_view bytes, const std::string& name) {
  if (bytes.empty() || bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
    throw InputError(name, 0, bytes.empty() ? "an empty image file" : "an image file over 2 GiB");
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  const int length = static_cast<int>(bytes.size());
  int w = 0, h = 0, channels = 0;
  if (!stbi_info_from_memory(data, length, &w, &h, &channels))
    throw InputError(name, 0,
                     std::string("not a PNG or JPEG image (") + stbi_failure_reason() + ")");
  if (w <= 0 || h <= 0) throw InputError(name, 0, "the image is empty (0×0)");
  if (w > kMaxImageSide || h > kMaxImageSide)
    throw InputError(name, 0,
                     "the image is " + std::to_string(w) + "×" + std::to_string(h) +
                         ", larger than " + std::to_string(kMaxImageSide) + "²");
  stbi_uc* decoded = stbi_load_from_memory(data, length, &w, &h, &channels, 4);
  if (!decoded)
    throw InputError(name, 0,
                     std::string("the image does not decode (") + stbi_failure_reason() + ")");
  Rgba8Image out;
  out.width = w;
  out.height = h;
  out.pixels.assign(decoded, decoded + static_cast<size_t>(w) * h * 4);
  stbi_image_free(decoded);
  return out;
}

Rgba8Image readImageFile(const std::filesystem::path& path) {
  return decodeImage(readWholeFile(path), path.string());
}

void writePngFile(const std::filesystem::path& path, const Rgba8Image& image) {
  std::string bytes;
  auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                               static_cast<size_t>(size));
  };
  if (!stbi_write_png_to_func(append, &bytes, image.width, image.height, 4, image.pixels.data(),
                              image.width * 4))
    throw EnvironmentError("cannot encode " + path.string() + " as PNG");
  writeFileAtomically(path, bytes);
}

}  // namespace th
