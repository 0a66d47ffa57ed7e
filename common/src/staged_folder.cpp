#include "common/staged_folder.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>

#include "common/atomic_file.h"
#include "common/error.h"

namespace th {
namespace fs = std::filesystem;

namespace {
std::string stagingPrefix(const fs::path& target) {
  return "." + target.filename().string() + ".staging";
}
std::string oldPrefix(const fs::path& target) {
  return "." + target.filename().string() + ".old";
}
fs::path besideTarget(const fs::path& target, const std::string& prefix) {
  static std::atomic<unsigned> counter{0};
  return target.parent_path() /
         (prefix + std::to_string(::getpid()) + "_" + std::to_string(counter++));
}

// Restores or removes the .old folders of dead processes (see the header).
void sweepOld(const fs::path& target) {
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const std::string prefix = oldPrefix(target);
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const long pid = std::atol(name.c_str() + prefix.size());
    if (pid <= 0 || pid == ::getpid() || processAlive(pid)) continue;
    std::error_code rec;
    if (!fs::exists(fs::symlink_status(target, rec)))
      fs::rename(it->path(), target, rec);  // the kill fell between the renames: restore
    else
      fs::remove_all(it->path(), rec);
  }
}
}  // namespace

void StagedFolder::maybeKillForTest(int step) {
  if (const char* v = std::getenv("TH_TEST_KILL_AT_COMMIT_STEP"); v && std::atoi(v) == step)
    std::raise(SIGKILL);
}

StagedFolder::StagedFolder(const fs::path& target, const std::string& marker,
                           const std::string& option)
    : StagedFolder(target, std::vector<std::string>{marker}, option) {}

StagedFolder::StagedFolder(const fs::path& target, const std::vector<std::string>& markers,
                           const std::string& option)
    : m_target(target) {
  while (!m_target.empty() && m_target.filename().empty() && m_target != m_target.root_path())
    m_target = m_target.parent_path();  // "out/face/" names "out/face"
  if (m_target.filename().empty() || m_target.filename() == "." || m_target.filename() == "..")
    throw InputError(option, 0, "'" + m_target.string() + "' does not name a folder to write");
  const fs::path parent = m_target.parent_path().empty() ? fs::path(".") : m_target.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec)
    throw EnvironmentError("cannot create the folder " + parent.string() + " for " + option + ": " +
                           ec.message());
  sweepOld(m_target);
  sweepStaleEntries(parent, stagingPrefix(m_target));
  const fs::file_status st = fs::symlink_status(m_target, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st))
      throw EnvironmentError(option + " " + m_target.string() +
                             " exists and is not a folder (refusing to replace it)");
    bool ours = fs::is_empty(m_target, ec);
    std::string names;
    for (const std::string& marker : markers) {
      ours = ours || fs::exists(m_target / marker, ec);
      names += (names.empty() ? "" : " or ") + marker;
    }
    if (!ours)
      throw InputError(option, 0,
                       "'" + m_target.string() + "' is a folder with other content (no " + names +
                           "): refusing to replace it; name a new or empty folder");
  }
  m_staging = besideTarget(m_target, stagingPrefix(m_target));
  if (!fs::create_directory(m_staging, ec) || ec)
    throw EnvironmentError("cannot write " + option + " " + m_target.string() + ": creating " +
                           m_staging.string() +
                           " failed: " + (ec ? ec.message() : std::string("it already exists")));
}

StagedFolder::~StagedFolder() {
  if (m_committed) return;
  std::error_code ec;
  fs::remove_all(m_staging, ec);
}

void StagedFolder::commit() {
  maybeKillForTest(1);
  std::error_code ec;
  const bool exists = fs::exists(fs::symlink_status(m_target, ec));
  if (!exists) {
    fs::rename(m_staging, m_target, ec);
    if (ec)
      throw EnvironmentError("cannot move " + m_staging.string() + " to " + m_target.string() +
                             ": " + ec.message());
    m_committed = true;
    return;
  }
#ifdef RENAME_EXCHANGE
  if (std::getenv("TH_TEST_NO_RENAME_EXCHANGE") == nullptr &&
      ::renameat2(AT_FDCWD, m_staging.c_str(), AT_FDCWD, m_target.c_str(), RENAME_EXCHANGE) == 0) {
    m_committed = true;
    fs::remove_all(m_staging, ec);  // now the old folder
    return;
  }
  if (std::getenv("TH_TEST_NO_RENAME_EXCHANGE") == nullptr && errno != EINVAL && errno != ENOSYS &&
      errno != ENOTSUP)
    throw EnvironmentError("cannot swap " + m_staging.string() + " with " + m_target.string() +
                           ": " + std::strerror(errno));
#endif
  const fs::path old = besideTarget(m_target, oldPrefix(m_target));
  fs::rename(m_target, old, ec);
  if (ec)
    throw EnvironmentError("cannot move the old " + m_target.string() + " aside: " + ec.message());
  maybeKillForTest(2);
  fs::rename(m_staging, m_target, ec);
  if (ec) {
    std::error_code back;
    fs::rename(old, m_target, back);
    throw EnvironmentError("cannot move " + m_staging.string() + " to " + m_target.string() + ": " +
                           ec.message());
  }
  m_committed = true;
  fs::remove_all(old, ec);
}

}  // namespace th
