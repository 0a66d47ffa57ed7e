#include "common/staged_folder.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/error.h"

namespace th {
namespace fs = std::filesystem;

namespace {
std::string prefix() {
  return ".tmp-" + std::to_string(::getpid()) + "-";
}

fs::path parentOf(const fs::path& p) {
  return p.parent_path().empty() ? fs::path(".") : p.parent_path();
}

// The PID in a `.tmp-PID-…` name, or -1.
long stagingPid(const std::string& name) {
  if (name.rfind(".tmp-", 0) != 0) return -1;
  const size_t dash = name.find('-', 5);
  if (dash == std::string::npos || dash == 5 || dash - 5 > 9) return -1;
  long pid = 0;
  for (size_t i = 5; i < dash; ++i) {
    if (name[i] < '0' || name[i] > '9') return -1;
    pid = pid * 10 + (name[i] - '0');
  }
  return pid;
}
}  // namespace

StagedFolder::StagedFolder(fs::path target) : m_target(std::move(target)) {
  while (!m_target.empty() && !m_target.has_filename()) m_target = m_target.parent_path();
  if (m_target.empty()) throw EnvironmentError("no output folder given");
  std::error_code ec;
  if (fs::exists(m_target, ec) && !fs::is_directory(m_target, ec))
    throw EnvironmentError("cannot write the folder " + m_target.string() +
                           ": a file of that name exists");
  const fs::path parent = parentOf(m_target);
  fs::create_directories(parent, ec);
  sweepStaleStaging(parent);
  m_staging = parent / (prefix() + m_target.filename().string());
  fs::remove_all(m_staging, ec);
  if (!fs::create_directory(m_staging, ec) || ec)
    throw EnvironmentError("cannot create the folder " + m_staging.string() + " for " +
                           m_target.string() + ": " +
                           (ec ? ec.message() : std::string("it exists")));
}

StagedFolder::~StagedFolder() {
  if (m_committed) return;
  std::error_code ec;
  fs::remove_all(m_staging, ec);
}

void StagedFolder::commit() {
  if (m_committed) throw std::logic_error("StagedFolder::commit called twice");
  std::error_code ec;
  if (!fs::exists(m_target, ec)) {
    fs::rename(m_staging, m_target, ec);
    if (ec)
      throw EnvironmentError("cannot move " + m_staging.string() + " to " + m_target.string() +
                             ": " + ec.message());
    m_committed = true;
    return;
  }
  // Swap atomically: afterwards m_staging holds the old folder.
  if (::renameat2(AT_FDCWD, m_staging.c_str(), AT_FDCWD, m_target.c_str(), RENAME_EXCHANGE) == 0) {
    m_committed = true;
    fs::remove_all(m_staging, ec);
    return;
  }
  // No exchange here (e.g. some overlay or network file systems): set the old folder aside,
  // move the new one in, drop the old. A kill between the two renames leaves `.old`, which
  // sweepStaleStaging() renames back.
  const fs::path old = parentOf(m_target) / (prefix() + m_target.filename().string() + ".old");
  fs::remove_all(old, ec);
  fs::rename(m_target, old, ec);
  if (ec) throw EnvironmentError("cannot replace " + m_target.string() + ": " + ec.message());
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

int sweepStaleStaging(const fs::path& dir) {
  int handled = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const long pid = stagingPid(name);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running
    std::error_code rec;
    const std::string tail = name.substr(name.find('-', 5) + 1);
    if (tail.size() > 4 && tail.compare(tail.size() - 4, 4, ".old") == 0) {
      const fs::path original = dir / tail.substr(0, tail.size() - 4);
      if (!fs::exists(original, rec)) {
        fs::rename(it->path(), original, rec);
        handled += !rec;
        continue;
      }
    }
    fs::remove_all(it->path(), rec);
    handled += !rec;
  }
  return handled;
}

}  // namespace th
