#include "common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <fstream>
#include <random>

#include "common/error.h"

namespace th {
namespace fs = std::filesystem;

namespace {
fs::path temporaryBeside(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  std::string name = temporaryPrefix(target) + std::to_string(::getpid()) + "_" +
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

std::string temporaryPrefix(const fs::path& target) {
  return "." + target.filename().string() + ".tmp";
}

bool processAlive(long pid) {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

int sweepStaleEntries(const fs::path& folder, const std::string& prefix,
                      const std::string& marker) {
  std::error_code ec;
  int removed = 0;
  fs::directory_iterator it(folder.empty() ? fs::path(".") : folder, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    size_t start = prefix.size();
    if (!marker.empty()) {
      const size_t m = name.find(marker, prefix.size());
      if (m == std::string::npos) continue;
      start = m + marker.size();
    }
    size_t digits = start;
    while (digits < name.size() && std::isdigit(static_cast<unsigned char>(name[digits]))) ++digits;
    if (digits == start || digits - start > 9) continue;
    const long pid = std::stol(name.substr(start, digits - start));
    if (pid == ::getpid() || processAlive(pid)) continue;
    std::error_code rec;
    if (fs::remove_all(it->path(), rec) > 0 && !rec) ++removed;
  }
  return removed;
}

void copyFileAtomically(const fs::path& source, const fs::path& target) {
  writeFileAtomically(target, readWholeFile(source));
}

std::string readWholeFile(const fs::path& path, std::uintmax_t maxBytes) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // follows symlinks
  if (st.type() == fs::file_type::not_found) throw InputError(path.string(), 0, "file not found");
  if (fs::is_directory(st)) throw InputError(path.string(), 0, "is a directory, not a file");
  if (ec || !fs::is_regular_file(st))
    throw InputError(path.string(), 0,
                     "not a regular file (a device, FIFO or socket is not read as input)");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path.string(), 0, "cannot read the file size: " + ec.message());
  if (size > maxBytes)
    throw InputError(path.string(), 0,
                     "file is larger than the " + std::to_string(maxBytes >> 20) +
                         " MiB this reader accepts (" + std::to_string(size >> 20) + " MiB)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "cannot open file for reading");
  std::string out(static_cast<size_t>(size), '\0');
  in.read(out.data(), static_cast<std::streamsize>(size));
  if (in.bad() || static_cast<std::uintmax_t>(in.gcount()) != size)
    throw InputError(path.string(), 0, "read error (the file changed while it was read?)");
  return out;
}

}  // namespace th
