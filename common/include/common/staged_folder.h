#pragma once
// Transactional output folders: a command that writes a folder of files (a fitted face) writes
// them into a staging folder beside the target and swaps it in with one rename when every file
// is complete, so the target is either the old folder, untouched, or the complete new one —
// never a mix, whatever kills the process or fills the disk in between.
//
//   <parent>/.<name>.staging<pid>_<n>   the new folder while it is written
//   <parent>/.<name>.old<pid>_<n>       the old folder between the two renames of the fallback
//
// Commit swaps staging and target with renameat2(RENAME_EXCHANGE) (one atomic step; the old
// folder then lies at the staging name and is removed); where the file system has no exchange,
// target → .old, staging → target, remove .old. Leftovers of a killed run are swept by the next
// StagedFolder on the same target: stale staging folders are removed, and a stale .old folder
// is renamed back when the target is missing (the kill fell between the fallback's renames),
// else removed. "Stale" = its process id no longer runs.
#include <filesystem>
#include <string>
#include <vector>

namespace th {

class StagedFolder {
 public:
  // Sweeps leftovers beside `target`, then checks where it may write: the target must be absent,
  // an empty folder or a folder that holds `marker` (e.g. "face.json": a folder this command
  // wrote before; anything else is refused as InputError naming `option`, so `--out ~` never
  // replaces a home folder), and the staging folder must be creatable — so a read-only file
  // system, /proc or a file in the way fail at once as EnvironmentError, before any work.
  StagedFolder(const std::filesystem::path& target, const std::string& marker,
               const std::string& option);
  // The same with several markers, any one of which identifies a folder this command wrote
  // (e.g. edit's --out: its autosave before the first save, face.json after).
  StagedFolder(const std::filesystem::path& target, const std::vector<std::string>& markers,
               const std::string& option);
  ~StagedFolder();  // not committed: the staging folder is removed
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  const std::filesystem::path& path() const { return m_staging; }  // write the files here
  const std::filesystem::path& target() const { return m_target; }
  // Swaps the staging folder in (EnvironmentError on failure; the old folder is kept).
  void commit();

  // Test hook: when $TH_TEST_KILL_AT_COMMIT_STEP is n (1: before the first rename, 2: between
  // the fallback's two renames), commit() raises SIGKILL at that step (fault-injection tests);
  // $TH_TEST_NO_RENAME_EXCHANGE set makes it take the two-rename fallback.
  static void maybeKillForTest(int step);

 private:
  std::filesystem::path m_target, m_staging;
  bool m_committed = false;
};

}  // namespace th
