#pragma once
// Atomic output: write to a temporary file beside the target, fsync, then rename over it.
// A failure (exception, crash, full disk) leaves either the old file or no file, never a
// truncated one.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace th {

// Calls writer(stream) on a temporary file in target's directory, then renames it to target.
// Throws EnvironmentError on I/O failure; rethrows whatever writer throws (temp file removed).
void writeFileAtomically(const std::filesystem::path& target,
                         const std::function<void(std::ostream&)>& writer);

// Convenience for ready-made content.
void writeFileAtomically(const std::filesystem::path& target, std::string_view content);

// Reads a whole file into a string. Throws InputError naming the file if it cannot be read.
std::string readWholeFile(const std::filesystem::path& path);

}  // namespace th
