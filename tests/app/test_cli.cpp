// The talkinghead executable as a user runs it: output, exit codes and messages.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "common/json_file.h"
#include "test_support.h"

namespace {

using CliResult = th::test::CommandResult;

CliResult runCli(const std::string& args) {
  return th::test::runCommand(std::string(TH_TALKINGHEAD_EXE) + " " + args);
}

TEST(Cli, HelpListsSubcommands) {
  CliResult r = runCli("--help");
  EXPECT_EQ(r.status, 0);
  for (const char* cmd : {"fap", "animate", "face"})
    EXPECT_NE(r.output.find(cmd), std::string::npos) << cmd;
  EXPECT_EQ(runCli("animate --help").status, 0);
  EXPECT_EQ(runCli("fap info --help").status, 0);
}

TEST(Cli, FapInfoJsonOnTheDemoStream) {
  CliResult r =
      runCli("fap info --json " + (th::test::sourceDir() / "content/faps/demo.fap").string());
  ASSERT_EQ(r.status, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["frames"], 150);
  EXPECT_EQ(j["fps"], 25.0);
  EXPECT_DOUBLE_EQ(j["duration_s"].get<double>(), 6.0);
  EXPECT_EQ(j["high_level_form"], "multi-value");
}

TEST(Cli, FapInfoReportsEverySharedStream) {
  TH_REQUIRE_SHARED(dir, "faps");
  struct Expect {
    const char* file;
    int frames, faps, first;
    double fps;
  };
  const Expect cases[] = {{"xface_joy.fap", 108, 42, 0, 25},
                          {"xface_anger.fap", 108, 48, 0, 25},
                          {"xface_hate.fap", 107, 50, 0, 25},
                          {"vreng_jag.fap", 169, 66, 0, 5},
                          {"vreng_eyes.fap", 52, 8, 1, 2},
                          {"vreng_joy.fap", 20, 18, 0, 10},
                          {"greta_AU_Interpolation_2.fap", 1, 28, 0, 25},
                          {"greta_1-Welcome_1.fap", 1, 1, 0, 25}};
  for (const Expect& e : cases) {
    CliResult r = runCli("fap info --json " + (dir / e.file).string());
    ASSERT_EQ(r.status, 0) << e.file << ": " << r.output;
    auto j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["frames"], e.frames) << e.file;
    EXPECT_EQ(j["fap_count"], e.faps) << e.file;
    EXPECT_EQ(j["first_frame_number"], e.first) << e.file;
    EXPECT_EQ(j["fps"], e.fps) << e.file;
    EXPECT_NEAR(j["duration_s"].get<double>(), e.frames / e.fps, 1e-9) << e.file;
  }
}

TEST(Cli, BadInputExitsTwoWithFileAndLine) {
  auto dir = th::test::freshTempDir("cli_bad");
  std::ofstream(dir / "trunc.fap") << "2.1 x 25 3\n0 0 1\n";
  CliResult r = runCli("fap info " + (dir / "trunc.fap").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("trunc.fap:2"), std::string::npos) << r.output;
  r = runCli("fap info " + (dir / "missing.fap").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("missing.fap"), std::string::npos);
  r = runCli("face info --model " + dir.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("face.json"), std::string::npos);
  std::ofstream(dir / "face.json") << "{\"mesh\": \"a.obj\"}";
  r = runCli("face info --model " + dir.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("fdp"), std::string::npos) << r.output;
}

TEST(Cli, FaceInfoOnTheSeedFace) {
  TH_REQUIRE_SHARED(sm, "standardizeme/generic_model.obj");
  CliResult r = runCli("face info --json --model " +
                       (th::test::sourceDir() / "content/standardizeme").string());
  ASSERT_EQ(r.status, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["mesh"]["vertices"], 5570);
  EXPECT_EQ(j["fdp_items"], 33);
  // The header's MNS0 (1.1) is reported, the measured one is used.
  EXPECT_DOUBLE_EQ(j["fapu_fdp_header"]["MNS0"].get<double>(), 1.1);
  EXPECT_GT(j["fapu_measured"]["MNS0"].get<double>(), 1.3);
}

}  // namespace

namespace {
// A UV sphere as OBJ text (radius r): not a head.
std::string sphereObj(double r) {
  std::string s;
  const int rings = 24, segments = 48;
  const double pi = 3.141592653589793;
  s += "v 0 " + std::to_string(r) + " 0\n";
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double t = pi * i / rings, p = 2 * pi * j / segments;
      s += "v " + std::to_string(r * std::sin(t) * std::cos(p)) + " " +
           std::to_string(r * std::cos(t)) + " " + std::to_string(r * std::sin(t) * std::sin(p)) +
           "\n";
    }
  s += "v 0 " + std::to_string(-r) + " 0\n";
  const auto at = [&](int i, int j) { return 2 + (i - 1) * segments + (j % segments); };
  const int last = 2 + (rings - 1) * segments;
  for (int j = 0; j < segments; ++j)
    s += "f 1 " + std::to_string(at(1, j + 1)) + " " + std::to_string(at(1, j)) + "\n";
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      s += "f " + std::to_string(at(i, j)) + " " + std::to_string(at(i, j + 1)) + " " +
           std::to_string(at(i + 1, j)) + "\n";
      s += "f " + std::to_string(at(i, j + 1)) + " " + std::to_string(at(i + 1, j + 1)) + " " +
           std::to_string(at(i + 1, j)) + "\n";
    }
  for (int j = 0; j < segments; ++j)
    s += "f " + std::to_string(last) + " " + std::to_string(at(rings - 1, j)) + " " +
         std::to_string(at(rings - 1, j + 1)) + "\n";
  return s;
}
}  // namespace

TEST(Cli, LandmarksRefusesWhatIsNotAHeadAndBadFilesByName) {
  const auto dir = th::test::freshTempDir("cli_landmarks_bad");
  std::ofstream(dir / "ball.obj") << sphereObj(10);
  CliResult r = runCli("landmarks --input " + (dir / "ball.obj").string() + " --out " +
                       (dir / "ball.json").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no face found"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ball.obj"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "ball.json"));
  // Missing and malformed files are named; nothing is written.
  r = runCli("landmarks --input " + (dir / "missing.obj").string() + " --out " +
             (dir / "m.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("missing.obj"), std::string::npos) << r.output;
  std::ofstream(dir / "junk.obj") << "v 1 2\nf 1 2 x\n";
  r = runCli("landmarks --input " + (dir / "junk.obj").string() + " --out " +
             (dir / "j.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("junk.obj"), std::string::npos) << r.output;
  std::ofstream(dir / "empty.obj") << "";
  r = runCli("landmarks --input " + (dir / "empty.obj").string() + " --out " +
             (dir / "e.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("empty.obj"), std::string::npos) << r.output;
  for (const char* f : {"m.json", "j.json", "e.json"})
    EXPECT_FALSE(std::filesystem::exists(dir / f)) << f;
}

TEST(Cli, LandmarksProposesAFileTheFitReadsAndFitAutoRecordsIt) {
  const auto dir = th::test::freshTempDir("cli_landmarks_auto");
  // The built-in generic's own mesh as the head: a head the proposal must find.
  const std::filesystem::path head =
      th::test::binaryDir() / "content" / "default-face" / "generic_head.obj";
  if (!std::filesystem::exists(head)) GTEST_SKIP() << "no built-in face at " << head;
  CliResult r =
      runCli("landmarks --input " + head.string() + " --out " + (dir / "L.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = th::readJsonFile(dir / "L.json");
  EXPECT_EQ(j["method"], "auto");
  ASSERT_EQ(j["landmarks"].size(), 64u);
  int ruled = 0;
  for (size_t i = 0; i < 56; ++i) {
    const auto& p = j["landmarks"][i];
    EXPECT_EQ(p["method"], "auto");
    EXPECT_GE(p["confidence"].get<double>(), 0);
    EXPECT_LE(p["confidence"].get<double>(), 1);
    if (p.contains("rule")) {
      EXPECT_TRUE(p["rule"].is_string());
      ++ruled;
    }
  }
  // The generic has eyeballs, ears and a nose: some points are found on its geometry.
  EXPECT_GE(ruled, 3);
  EXPECT_EQ(j["landmarks"][56]["name"], "12.1");
  r = runCli("fit --input " + head.string() + " --landmarks auto --out " + (dir / "fit").string() +
             " --resolution 16 --no-texture-transfer --no-measure --quiet --cache-dir " +
             (dir / "cache").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "fit" / "proposed_landmarks.json"));
  const nlohmann::json rep = th::readJsonFile(dir / "fit" / "report.json");
  ASSERT_TRUE(rep.contains("landmarks_proposal"));
  EXPECT_EQ(rep["landmarks_proposal"]["method"], "auto");
}
