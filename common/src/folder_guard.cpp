#include "common/folder_guard.h"

namespace th {

std::filesystem::path guardedFolder(const std::filesystem::path& folder) {
  std::error_code ec;
  const std::filesystem::path p =
      std::filesystem::weakly_canonical(std::filesystem::absolute(folder, ec), ec);
  return ec ? std::filesystem::path() : p;
}

bool liesInside(const std::filesystem::path& path, const std::filesystem::path& canonicalFolder) {
  if (canonicalFolder.empty()) return false;
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::weakly_canonical(path, ec);
  if (ec) return false;
  auto b = canonicalFolder.begin();
  auto q = p.begin();
  for (; b != canonicalFolder.end(); ++b, ++q)
    if (q == p.end() || *q != *b) return false;
  return q != p.end();
}

}  // namespace th
