// libFuzzer target: the binding cache reader on payloads that pass its header and checksum
// checks (the fuzzer's bytes are wrapped in a valid header and checksum, so they reach the
// payload's own checks). It never throws; a binding it returns is consistent: weights for its
// own cage, faces in range, every value finite.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "calibrate/binding_cache.h"

namespace {
template <class T>
void append(std::string& s, const T& v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("fuzz_binding_cache_" + std::to_string(getpid()) + ".bin");
  constexpr std::uint64_t kKey = 42;
  std::string file = "THHCACHE";
  append(file, calibrate::kBindingCacheVersion);
  append(file, kKey);
  append(file, static_cast<std::uint64_t>(size));
  file.append(reinterpret_cast<const char*>(data), size);
  append(file, calibrate::hashBytes(data, size));
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(file.data(), static_cast<std::streamsize>(file.size()));
  }
  std::string why;
  const auto b = calibrate::readBindingCache(path, kKey, &why);
  if (!b) {
    if (why.empty()) std::abort();  // a rejection always says why
    return 0;
  }
  if (b->H.cols() != b->cage.V.rows() || !b->H.allFinite() || !b->cage.V.allFinite()) std::abort();
  if (b->cage.F.size() > 0 &&
      (b->cage.F.minCoeff() < 0 || b->cage.F.maxCoeff() >= b->cage.V.rows()))
    std::abort();
  return 0;
}
