// The exit-code rule (README "Errors and outputs"), per subcommand: a bad input file exits 2
// with one "error: " line naming it; an environment failure (an output under /proc, which no
// one can create; no display for the window) exits 3. `fap info`, `face info` and `measure` only
// read and print, so they have no environment case of their own.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support.h"

namespace {
namespace fs = std::filesystem;

struct Case {
  std::string args;
  int status;
  std::string says;  // part of the one error line
};

std::string q(const fs::path& p) {
  return th::test::shellQuoted(p);
}

TEST(ExitCodes, EverySubcommandMapsBadInputToTwoAndTheEnvironmentToThree) {
  const fs::path face = TH_DEFAULT_FACE_DIR;
  if (!fs::exists(face / "face.json")) GTEST_SKIP() << "no default face built (" << face << ")";
  const fs::path dir = th::test::freshTempDir("exit_codes");
  const fs::path demo = th::test::sourceDir() / "content/faps/demo.fap";
  std::ofstream(dir / "bad.fap") << "2.1 x 25 1\n0 0 1\n";
  std::ofstream(dir / "bad.obj") << "v 1 2\n";
  std::ofstream(dir / "bad.csv") << "garbage,,,\n";
  std::ofstream(dir / "bad.phonemes.json") << R"({"phonemes": 5})";
  std::ofstream(dir / "bad.jsonl") << "{\"job\": \n";
  std::ofstream(dir / "bad.landmarks.json") << R"({"landmarks": [{"name": "2.1", "vertex": -4}]})";
  std::ofstream(dir / "script.json") << "[]";
  std::ofstream(dir / "p.json") << R"([{"phoneme": "a", "start": 0, "end": 0.2}])";
  fs::create_directories(dir / "badface");
  std::ofstream(dir / "badface" / "face.json") << R"({"mesh": "a.obj"})";
  std::ofstream(dir / "env.jsonl")
      << R"({"kind": "animate", "args": {"model": )" << face << R"(, "fap": )" << demo
      << R"(, "out": "/proc/talkinghead/b", "frames": "0:1"}})"
      << "\n";
  const std::string model = " --model " + q(face);
  const std::string headOfFace = q(face / "generic_head.obj");
  const std::string procDir = "/proc/talkinghead", proc = procDir + "/";  // never creatable
  std::vector<Case> cases = {
      {"fap info " + q(dir / "bad.fap"), 2, "bad.fap:2"},
      {"fap demo --out " + proc + "d.fap", 3, procDir},
      {"fap from-arkit " + q(dir / "bad.csv") + " --out " + q(dir / "s.fap"), 2, "bad.csv:1"},
      {"fap to-arkit " + q(dir / "bad.fap") + " --out " + q(dir / "c.csv"), 2, "bad.fap:2"},
      {"fap to-arkit " + q(demo) + " --out " + proc + "c.csv", 3, procDir},
      {"face info --model " + q(dir / "badface"), 2, "face.json"},
      {"fdp build --mesh " + q(dir / "bad.obj") + " --landmarks x --out " + q(dir / "o.fdp"), 2,
       "bad.obj:1"},
      {"fdp build --mesh " + headOfFace + " --landmarks " +
           q(face / "generic_head.landmarks.json") + " --out " + proc + "o.fdp",
       3, procDir},
      {"warp --model " + q(dir / "badface") + " --out " + q(dir / "w"), 2, "face.json"},
      {"warp" + model + " --out " + proc + "w", 3, procDir},
      {"fit --input " + q(dir / "bad.obj") + " --landmarks x --out " + q(dir / "f"), 2,
       "bad.obj:1"},
      {"fit --input " + q(dir / "bad.obj") + " --landmarks x --out " + proc + "f", 3, procDir},
      {"measure " + q(dir / "bad.obj") + " " + q(dir / "bad.obj"), 2, "bad.obj:1"},
      {"animate" + model + " --fap " + q(dir / "bad.fap") + " --out " + q(dir / "a"), 2,
       "bad.fap:2"},
      {"animate" + model + " --fap " + q(demo) + " --out " + proc + "a --frames 0:1", 3, procDir},
      {"export" + model + " --fap " + q(dir / "bad.fap") + " --out " + q(dir / "e.glb"), 2,
       "bad.fap:2"},
      {"export" + model + " --out " + proc + "e.glb", 3, procDir},
      {"say --phonemes " + q(dir / "bad.phonemes.json") + " --wav x.wav --out " + q(dir / "s"), 2,
       "bad.phonemes.json"},
      {"say --phonemes " + q(dir / "p.json") + " --wav x.wav --out " + proc + "s", 3, procDir},
      {"batch " + q(dir / "bad.jsonl"), 2, "bad.jsonl:1"},
      {"batch " + q(dir / "env.jsonl"), 3, procDir},  // the job's class passed on
  };
#ifdef TH_WITH_ENGINE
  const std::vector<Case> gpu = {
      {"render" + model + " --fap " + q(dir / "bad.fap") + " --out " + q(dir / "r"), 2,
       "bad.fap:2"},
      {"render" + model + " --fap " + q(demo) + " --out " + proc + "r --frames 0:1", 3, procDir},
      {"play" + model + " --fap " + q(dir / "bad.fap"), 2, "bad.fap:2"},
      {"play" + model + " --fap " + q(demo), 3, "no display"},
      {"edit --input " + headOfFace + " --landmarks " + q(dir / "bad.landmarks.json") + " --out " +
           q(dir / "ed") + " --headless --script " + q(dir / "script.json"),
       2, "bad.landmarks.json"},
  };
  cases.insert(cases.end(), gpu.begin(), gpu.end());
#endif
  for (const Case& c : cases) {
    const th::test::CommandResult r = th::test::runCommand(
        "env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(TH_TALKINGHEAD_EXE) + " " + c.args);
    EXPECT_EQ(r.status, c.status) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
  }
}

}  // namespace
