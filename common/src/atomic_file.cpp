#include "common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <random>
#include <sstream>

#include "common/error.h"

namespace th {
namespace fs = std::filesystem;

namespace {
fs::path temporaryBeside(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  std::string name = "." + target.filename().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                     std::to_string(counter++) + "_" + std::to_string(rd() % 100000);
  return target.parent_path() / name;
}

void syncFile(const fs::path& p) {
  int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}
}  // namespace

void writeFileAtomically(const fs::path& target, const std::function<void(std::ostream&)>& writer) {
  if (!target.parent_path().empty()) {
    std::error_code ec;
    fs::create_directories(target.parent_path(), ec);
    if (ec)
      throw EnvironmentError("cannot create directory " + target.parent_path().string() + ": " +
                             ec.message());
  }
  const fs::path tmp = temporaryBeside(target);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw EnvironmentError("cannot open " + tmp.string() + " for writing");
      writer(out);
      out.flush();
      if (!out) throw EnvironmentError("write failed for " + target.string());
    }
    syncFile(tmp);
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec)
      throw EnvironmentError("cannot rename " + tmp.string() + " to " + target.string() + ": " +
                             ec.message());
  } catch (...) {
    std::error_code ignore;
    fs::remove(tmp, ignore);
    throw;
  }
}

void writeFileAtomically(const fs::path& target, std::string_view content) {
  writeFileAtomically(target,
                      [&](std::ostream& out) { out.write(content.data(), content.size()); });
}

std::string readWholeFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path.string(), 0, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), 0, "read error");
  return ss.str();
}

}  // namespace th
