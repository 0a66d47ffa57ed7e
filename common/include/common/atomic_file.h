#pragma once
// Atomic output: write to a temporary file beside the target, fsync, then rename over it.
// A failure (exception, crash, full disk) leaves either the old file or no file, never a
// truncated one.
#include <cstdint>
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

// The default input budget of readWholeFile: far above any head, stream or manifest the
// project reads (a 2M-vertex OBJ is ~200 MB), far below what a device like /dev/zero would
// have it allocate.
constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{1} << 30;

// Reads a whole file into a string. Only a regular file (after following symlinks, so a link
// to /dev/zero or a FIFO is refused) of at most maxBytes is read; both are checked before
// anything is allocated. Throws InputError naming the file otherwise or if it cannot be read.
std::string readWholeFile(const std::filesystem::path& path,
                          std::uintmax_t maxBytes = kMaxInputFileBytes);

// The temporary name writeFileAtomically uses beside `target` starts with this prefix followed
// by the writer's process id: ".NAME.tmp<pid>_...".
std::string temporaryPrefix(const std::filesystem::path& target);

// True when the process `pid` still runs (kill(pid, 0)); leftovers of a live process are kept.
bool processAlive(long pid);

// Removes the entries of `folder` (files or folders) whose name starts with `prefix` and has,
// after it, `marker` followed by the id of a process that no longer runs
// ("PREFIX…MARKER<pid>…"; an empty marker: the id right after the prefix): what a killed writer
// left behind. Failures are ignored (it is housekeeping). Returns how many it removed.
int sweepStaleEntries(const std::filesystem::path& folder, const std::string& prefix,
                      const std::string& marker = {});

// Copies a file (read as input: regular, size-capped) to `target` atomically.
void copyFileAtomically(const std::filesystem::path& source, const std::filesystem::path& target);

}  // namespace th
