// The talkinghead executable as a user runs it: output, exit codes and messages.
#include <gtest/gtest.h>

#include <array>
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
