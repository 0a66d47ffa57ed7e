// Transactional output folders (common/staged_folder.h, issue 22 defects 2, 3, 9): the target is
// either the old folder untouched or the complete new one, whatever happens in between —
// including a SIGKILL at each step of the commit (fault injection in a forked child) — and the
// next run sweeps what a killed one left.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/staged_folder.h"
#include "test_support.h"

namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Entries of `dir` other than `keep` (leftovers).
std::vector<std::string> others(const fs::path& dir, const std::string& keep) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename() != keep) out.push_back(e.path().filename().string());
  return out;
}

void writeFace(const fs::path& folder, const std::string& tag) {
  th::writeFileAtomically(folder / "face.json", "{\"tag\": \"" + tag + "\"}");
  th::writeFileAtomically(folder / "mesh.obj", "# " + tag + "\n");
}

TEST(StagedFolder, CommitCreatesOrReplacesAWholeFolder) {
  const fs::path dir = th::test::freshTempDir("staged_basic");
  {
    th::StagedFolder s(dir / "face", "face.json", "--out");
    EXPECT_TRUE(fs::is_directory(s.path()));
    EXPECT_FALSE(fs::exists(dir / "face"));
    writeFace(s.path(), "one");
    th::writeFileAtomically(s.path() / "extra.txt", "only in the first");
    s.commit();
  }
  EXPECT_EQ(slurp(dir / "face" / "mesh.obj"), "# one\n");
  {
    th::StagedFolder s(dir / "face", "face.json", "--out");
    writeFace(s.path(), "two");
    s.commit();
  }
  EXPECT_EQ(slurp(dir / "face" / "mesh.obj"), "# two\n");
  EXPECT_FALSE(fs::exists(dir / "face" / "extra.txt")) << "old and new files mixed";
  EXPECT_TRUE(others(dir, "face").empty());
}

TEST(StagedFolder, AFailureBeforeCommitLeavesTheOldFolderAndNoLeftovers) {
  const fs::path dir = th::test::freshTempDir("staged_abort");
  {
    th::StagedFolder s(dir / "face", "face.json", "--out");
    writeFace(s.path(), "old");
    s.commit();
  }
  try {
    th::StagedFolder s(dir / "face", "face.json", "--out");
    th::writeFileAtomically(s.path() / "mesh.obj", "# new, half written");
    throw th::EnvironmentError("disk full");
  } catch (const th::EnvironmentError&) {
  }
  EXPECT_EQ(slurp(dir / "face" / "mesh.obj"), "# old\n");
  EXPECT_TRUE(others(dir, "face").empty());
}

TEST(StagedFolder, RefusesWhatItMustNotReplaceBeforeAnyWork) {
  const fs::path dir = th::test::freshTempDir("staged_refuse");
  std::ofstream(dir / "file") << "x";
  EXPECT_THROW(th::StagedFolder(dir / "file", "face.json", "--out"), th::EnvironmentError);
  fs::create_directories(dir / "home");
  std::ofstream(dir / "home" / "notes.txt") << "precious";
  try {
    th::StagedFolder s(dir / "home", "face.json", "--out");
    ADD_FAILURE() << "a folder with other content would be replaced";
  } catch (const th::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("refusing to replace it"), std::string::npos);
  }
  EXPECT_EQ(slurp(dir / "home" / "notes.txt"), "precious");
  EXPECT_THROW(th::StagedFolder("/proc/talkinghead-face", "face.json", "--out"),
               th::EnvironmentError);
  if (::geteuid() != 0) {  // root writes into read-only folders
    fs::create_directories(dir / "ro");
    fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(th::StagedFolder(dir / "ro" / "face", "face.json", "--out"), th::EnvironmentError);
    fs::permissions(dir / "ro", fs::perms::owner_all);
  }
}

// Several markers (edit's --out: its autosave before the first save, face.json after): any one
// makes the folder replaceable; a folder with neither is refused, naming both.
TEST(StagedFolder, AnyOfSeveralMarkersIdentifiesAFolderItWrote) {
  const fs::path dir = th::test::freshTempDir("staged_markers");
  const std::vector<std::string> markers{"face.json", "landmarks.autosave.json"};
  fs::create_directories(dir / "out");
  std::ofstream(dir / "out" / "landmarks.autosave.json") << "{}";
  {
    th::StagedFolder s(dir / "out", markers, "save");
    writeFace(s.path(), "first");
    s.commit();
  }
  EXPECT_EQ(slurp(dir / "out" / "face.json"), "{\"tag\": \"first\"}");
  EXPECT_FALSE(fs::exists(dir / "out" / "landmarks.autosave.json")) << "a swap replaces the whole";
  fs::create_directories(dir / "notes");
  std::ofstream(dir / "notes" / "notes.txt") << "precious";
  try {
    th::StagedFolder s(dir / "notes", markers, "save");
    ADD_FAILURE() << "a folder with neither marker would be replaced";
  } catch (const th::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no face.json or landmarks.autosave.json"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(slurp(dir / "notes" / "notes.txt"), "precious");
}

// Kill at each commit step in a forked child; afterwards the target is the old folder or the
// complete new one, and the next StagedFolder leaves nothing else behind.
TEST(StagedFolder, KillAtEveryCommitStepKeepsOldOrNewAndIsSweptNextRun) {
  for (const bool exchange : {true, false})
    for (int step = 1; step <= 2; ++step) {
      SCOPED_TRACE("exchange " + std::to_string(exchange) + " step " + std::to_string(step));
      const fs::path dir = th::test::freshTempDir("staged_kill");
      {
        th::StagedFolder s(dir / "face", "face.json", "--out");
        writeFace(s.path(), "old");
        s.commit();
      }
      const pid_t child = ::fork();
      ASSERT_GE(child, 0);
      if (child == 0) {
        if (!exchange) ::setenv("TH_TEST_NO_RENAME_EXCHANGE", "1", 1);
        ::setenv("TH_TEST_KILL_AT_COMMIT_STEP", std::to_string(step).c_str(), 1);
        try {
          th::StagedFolder s(dir / "face", "face.json", "--out");
          writeFace(s.path(), "new");
          s.commit();
        } catch (...) {
          ::_exit(3);
        }
        ::_exit(0);
      }
      int status = 0;
      ::waitpid(child, &status, 0);
      const bool killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
      // Step 2 exists only in the fallback; with the exchange the commit then completes.
      EXPECT_EQ(killed, step == 1 || !exchange);
      if (killed && step == 2) {
        EXPECT_FALSE(fs::exists(dir / "face"));  // between the renames
      }
      {
        th::StagedFolder next(dir / "face", "face.json", "--out");  // sweeps
        const std::string mesh = slurp(dir / "face" / "mesh.obj");
        EXPECT_TRUE(mesh == "# old\n" || mesh == "# new\n") << mesh;
        if (!killed) {
          EXPECT_EQ(mesh, "# new\n");
        }
        EXPECT_EQ(slurp(dir / "face" / "face.json"), "{\"tag\": \"" + mesh.substr(2, 3) + "\"}");
      }
      EXPECT_TRUE(others(dir, "face").empty()) << others(dir, "face").front();
    }
}

}  // namespace
