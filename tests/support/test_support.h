#pragma once
// Helpers shared by the test suites: where the shared reference data lives, temp folders.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace th::test {

inline std::filesystem::path sharedDir() {
  if (const char* env = std::getenv("TH_SHARED_DIR")) return env;
  return TH_SHARED_DIR;
}
inline std::filesystem::path sourceDir() {
  return TH_SOURCE_DIR;
}
inline std::filesystem::path binaryDir() {
  return TH_BINARY_DIR;
}

// Path under ../shared/data, or empty when the shared data is absent.
inline std::filesystem::path sharedData(const std::string& relative) {
  std::filesystem::path p = sharedDir() / "data" / relative;
  return std::filesystem::exists(p) ? p : std::filesystem::path();
}

// A fresh, empty folder under the build tree for one test.
inline std::filesystem::path freshTempDir(const std::string& name) {
  std::filesystem::path p = binaryDir() / "test_tmp" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

// A fresh folder for fixtures that several tests of one executable share. ctest runs each test
// in its own process, two at a time: a shared name would let one process wipe the fixture
// another is using, so the folder is this process's own (and removed when the process exits).
inline std::filesystem::path processTempDir(const std::string& name) {
  struct Sweeper {
    std::vector<std::filesystem::path> paths;
    ~Sweeper() {
      std::error_code ec;
      for (const auto& p : paths) std::filesystem::remove_all(p, ec);
    }
  };
  static Sweeper sweeper;
  sweeper.paths.push_back(freshTempDir(name + "_" + std::to_string(::getpid())));
  return sweeper.paths.back();
}

struct CommandResult {
  int status = -1;     // exit status, -1 when the command did not exit normally
  std::string output;  // stdout and stderr together
};

// Runs a shell command, capturing its output (for tests of the talkinghead executable).
inline CommandResult runCommand(const std::string& command) {
  CommandResult r;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int s = ::pclose(p);
  r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return r;
}

// The path in single quotes for a shell command line (a ' inside is closed, escaped, reopened).
inline std::string shellQuoted(const std::filesystem::path& p) {
  std::string q = "'";
  for (char c : p.string()) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// True while a process whose command line mentions `path` runs (pgrep -f, with the first
// character bracketed so that the shell running pgrep does not match itself).
inline bool processMentions(const std::filesystem::path& path) {
  const std::string s = path.string();
  if (s.empty()) return false;
  return runCommand("pgrep -f " + shellQuoted("[" + s.substr(0, 1) + "]" + s.substr(1))).status ==
         0;
}

#ifdef TH_TALKINGHEAD_EXE
// The talkinghead executable under test.
inline std::string talkinghead() {
  return TH_TALKINGHEAD_EXE;
}
#endif

}  // namespace th::test

// Skips the current test, visibly, when a shared file is missing.
#define TH_REQUIRE_SHARED(var, relative)                              \
  const std::filesystem::path var = ::th::test::sharedData(relative); \
  if (var.empty())                                                    \
  GTEST_SKIP() << "shared reference data not found: "                 \
               << (::th::test::sharedDir() / "data" / (relative))     \
               << " (tests that need ../shared are skipped without it)"
