#pragma once
// Whether a file an input names lies inside the input's own folder: glTF buffer and image URIs,
// OBJ material libraries and their maps. Paths are compared after resolving symbolic links and
// `..` (weakly_canonical), so neither `../../etc/passwd` nor a link beside the input that points
// elsewhere reaches outside it.
#include <filesystem>

namespace th {

// `folder` as the guard compares against (canonical, absolute); empty when it cannot be resolved.
std::filesystem::path guardedFolder(const std::filesystem::path& folder);

// True when `path` resolves strictly inside `canonicalFolder` (from guardedFolder).
bool liesInside(const std::filesystem::path& path, const std::filesystem::path& canonicalFolder);

}  // namespace th
