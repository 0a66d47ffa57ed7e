#pragma once
// Transactional folder output: everything is written into a staging folder beside the target
// (`.tmp-PID-NAME`), and commit() swaps it into place (renameat2 RENAME_EXCHANGE where the
// filesystem has it, else two renames), so the target is either the old folder, untouched, or
// the complete new one. Destroying an uncommitted StagedFolder removes the staging folder.
// sweepStaleStaging() restores or removes what a killed process left (its PID no longer runs).
#include <filesystem>
#include <string>

namespace th {

class StagedFolder {
 public:
  // Creates the staging folder beside `target` (and target's parent). Throws EnvironmentError
  // when it cannot be created (read-only file system, no permission, target is a file).
  explicit StagedFolder(std::filesystem::path target);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  const std::filesystem::path& path() const { return m_staging; }  // write here
  const std::filesystem::path& target() const { return m_target; }
  // Moves the staging folder into place (replacing an existing target whole). Throws
  // EnvironmentError on failure, leaving the old target as it was.
  void commit();

 private:
  std::filesystem::path m_target, m_staging;
  bool m_committed = false;
};

// In `dir`: `.tmp-PID-NAME` folders/files of PIDs that no longer run are removed, and a
// `.tmp-PID-NAME.old` (an old target set aside by a commit killed between its two renames) is
// renamed back to NAME when NAME is missing. Returns the number of entries handled; never throws.
int sweepStaleStaging(const std::filesystem::path& dir);

}  // namespace th
