// `talkinghead render` end to end: on the built-in default face (no --model) with the project's
// own demo stream, and on a shared head fitted by `fit` with a shared stream (skipped without
// ../shared): frame count, MP4 duration and audio; the bad-input paths (WAV length, ffmpeg
// absent, no Vulkan ICD, bad size, a device lost mid-stream) exit cleanly with a message, and
// leave no partial frame and no MP4.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "engine/image.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;

using th::test::CommandResult;
using th::test::runCommand;

std::string exe() {
  return TH_TALKINGHEAD_EXE;
}

void writeSilentWav(const fs::path& path, double seconds, int rate = 16000) {
  const uint32_t frames = static_cast<uint32_t>(seconds * rate), bytes = frames * 2;
  std::ofstream out(path, std::ios::binary);
  auto u32 = [&](uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
  auto u16 = [&](uint16_t v) { out.write(reinterpret_cast<const char*>(&v), 2); };
  out.write("RIFF", 4);
  u32(36 + bytes);
  out.write("WAVEfmt ", 8);
  u32(16);
  u16(1);
  u16(1);
  u32(static_cast<uint32_t>(rate));
  u32(static_cast<uint32_t>(rate) * 2);
  u16(2);
  u16(16);
  out.write("data", 4);
  u32(bytes);
  for (uint32_t i = 0; i < frames; ++i)
    u16(static_cast<uint16_t>(static_cast<int16_t>(1000 * std::sin(i * 0.05))));
}

int countPngs(const fs::path& dir) {
  int n = 0;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".png";
  return n;
}

double probeDuration(const fs::path& file, const char* stream) {
  const CommandResult r =
      runCommand(std::string("ffprobe -v error -select_streams ") + stream +
                 " -show_entries stream=duration -of default=nw=1:nk=1 '" + file.string() + "'");
  return r.status == 0 && !r.output.empty() ? std::atof(r.output.c_str()) : -1.0;
}

// The project's own stream: 150 frames at 25 fps (content/faps/demo.fap).
fs::path demoFap() {
  return th::test::sourceDir() / "content/faps/demo.fap";
}

TEST(RenderCommand, FramesAndMp4WithAudioMatchTheStreamOnTheDefaultFace) {
  if (runCommand("command -v ffprobe").status != 0)
    GTEST_SKIP() << "ffprobe (ffmpeg) not installed";
  const fs::path dir = th::test::freshTempDir("render_cmd_out");
  writeSilentWav(dir / "a.wav", 6.0);
  const CommandResult r =
      runCommand(exe() + " render --fap '" + demoFap().string() +
                 "' --size 96x80 --camera orbit --out '" + (dir / "frames").string() + "' --wav '" +
                 (dir / "a.wav").string() + "' --mp4 '" + (dir / "demo.mp4").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("default-face"), std::string::npos)
      << "the built-in face is used: " << r.output;
  EXPECT_EQ(countPngs(dir / "frames"), 150);
  EXPECT_NEAR(probeDuration(dir / "demo.mp4", "v:0"), 6.0, 0.05);
  EXPECT_NEAR(probeDuration(dir / "demo.mp4", "a:0"), 6.0, 0.1);
  // Only the finished MP4 is left (no temporary file).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);  // a.wav, demo.mp4
}

TEST(RenderCommand, FrameRangeRendersOnlyThoseFrames) {
  const fs::path dir = th::test::freshTempDir("render_cmd_range");
  const CommandResult r = runCommand(exe() + " render --fap '" + demoFap().string() +
                                     "' --size 64x64 --frames 10:14 --out '" + dir.string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(countPngs(dir), 5);
  EXPECT_TRUE(fs::exists(dir / "frame_00010.png"));
  EXPECT_TRUE(fs::exists(dir / "frame_00014.png"));
}

// The bar's second half: a shared head fitted by `fit` (default face as generic), then a shared
// stream rendered on the fitted face.
TEST(RenderCommand, FittedSharedHeadRendersASharedStream) {
  TH_REQUIRE_SHARED(head, "heads/standardizeme_example.obj");
  TH_REQUIRE_SHARED(landmarks, "heads/standardizeme_example.landmarks.json");
  TH_REQUIRE_SHARED(fap, "faps/xface_joy.fap");  // 108 frames at 25 fps
  if (runCommand("command -v ffprobe").status != 0)
    GTEST_SKIP() << "ffprobe (ffmpeg) not installed";
  const fs::path dir = th::test::freshTempDir("render_cmd_fitted");
  CommandResult r = runCommand(exe() + " fit --input '" + head.string() + "' --landmarks '" +
                               landmarks.string() + "' --out '" + (dir / "face").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  r = runCommand(exe() + " render --model '" + (dir / "face").string() + "' --fap '" +
                 fap.string() + "' --size 64x64 --camera three-quarter --out '" +
                 (dir / "frames").string() + "' --mp4 '" + (dir / "joy.mp4").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(countPngs(dir / "frames"), 108);
  EXPECT_NEAR(probeDuration(dir / "joy.mp4", "v:0"), 108 / 25.0, 0.05);
}

TEST(RenderCommand, BadInputExitsCleanlyWithoutOutput) {
  const fs::path dir = th::test::freshTempDir("render_cmd_bad");
  const std::string base = " render --fap '" + demoFap().string() + "' --size 64x64 --out '" +
                           (dir / "frames").string() + "'";
  writeSilentWav(dir / "short.wav", 0.5);
  CommandResult r = runCommand(exe() + base + " --wav '" + (dir / "short.wav").string() + "'");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("audio lasts 0.500 s"), std::string::npos) << r.output;

  r = runCommand("PATH=/nonexistent " + exe() + base + " --mp4 '" + (dir / "x.mp4").string() + "'");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("ffmpeg"), std::string::npos) << r.output;

  r = runCommand(
      "VK_DRIVER_FILES=/nonexistent/icd.json VK_ICD_FILENAMES=/nonexistent/icd.json timeout 60 " +
      exe() + base);
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("Vulkan"), std::string::npos) << r.output;

  r = runCommand(exe() + " render --fap '" + demoFap().string() + "' --size 10x10000 --out '" +
                 (dir / "frames").string() + "'");
  EXPECT_EQ(r.status, 2) << r.output;

  r = runCommand(exe() + " render --model '" + (dir / "no_such_face").string() + "' --fap '" +
                 demoFap().string() + "' --out '" + (dir / "frames").string() + "'");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no_such_face"), std::string::npos) << r.output;

  EXPECT_EQ(countPngs(dir / "frames"), 0);
  EXPECT_FALSE(fs::exists(dir / "x.mp4"));
}

// A device lost mid-stream (injected: a real loss cannot be provoked on demand) ends the render
// with a clear message and exit code 3; the frames are staged, so none reaches --out, no
// staging folder or temporary is left, and no MP4 is written.
TEST(RenderCommand, DeviceLostMidStreamStopsCleanly) {
  if (runCommand("command -v ffmpeg").status != 0) GTEST_SKIP() << "ffmpeg not installed";
  const fs::path dir = th::test::freshTempDir("render_cmd_lost");
  const CommandResult r =
      runCommand("TH_VK_INJECT_DEVICE_LOST=40 timeout 120 " + exe() + " render --fap '" +
                 demoFap().string() + "' --size 64x64 --out '" + (dir / "frames").string() +
                 "' --mp4 '" + (dir / "demo.mp4").string() + "'");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("device lost"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no MP4 written"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "frames"));
  EXPECT_FALSE(fs::exists(dir / "demo.mp4"));
  for (const auto& e : fs::directory_iterator(dir)) ADD_FAILURE() << "left-over " << e.path();
}

std::string readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// --mp4 alone writes no PNG at all; a second, shorter render into the same --out replaces the
// folder whole (no stale frames of the first); the same frames give the same PNG bytes.
TEST(RenderCommand, Mp4AloneAndPngFoldersReplacedWholeAndDeterministic) {
  if (runCommand("command -v ffprobe").status != 0)
    GTEST_SKIP() << "ffprobe (ffmpeg) not installed";
  const fs::path dir = th::test::freshTempDir("render_cmd_pipe");
  CommandResult r =
      runCommand(exe() + " render --fap '" + demoFap().string() +
                 "' --size 80x64 --frames 0:49 --mp4 '" + (dir / "only.mp4").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NEAR(probeDuration(dir / "only.mp4", "v:0"), 2.0, 0.05);
  std::vector<std::string> entries;
  for (const auto& e : fs::directory_iterator(dir)) entries.push_back(e.path().filename());
  EXPECT_EQ(entries, std::vector<std::string>{"only.mp4"});  // no frame folder, no temporary

  const std::string frames = (dir / "frames").string();
  r = runCommand(exe() + " render --fap '" + demoFap().string() +
                 "' --size 64x64 --frames 0:9 --out '" + frames + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string first = readBytes(dir / "frames" / "frame_00003.png");
  r = runCommand(exe() + " render --fap '" + demoFap().string() +
                 "' --size 64x64 --frames 3:5 --out '" + frames + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(countPngs(dir / "frames"), 3);  // frames 3..5, none of the first run's ten
  EXPECT_FALSE(fs::exists(dir / "frames" / "frame_00000.png"));
  EXPECT_EQ(readBytes(dir / "frames" / "frame_00003.png"), first);

  r = runCommand(exe() + " render --fap '" + demoFap().string() + "' --size 64x64");
  EXPECT_EQ(r.status, 2) << r.output;  // nothing to write
  EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
  r = runCommand(exe() + " render --fap '" + demoFap().string() + "' --size 64x64 --out '" +
                 (dir / "only.mp4").string() + "'");
  EXPECT_EQ(r.status, 3) << r.output;  // a file stands where the folder would go
  EXPECT_GT(fs::file_size(dir / "only.mp4"), 0u);
}

// SIGINT (and SIGTERM) stop a long `render --mp4` in order: exit 128 + signal, ffmpeg gone, no
// temporary, no staging folder, no ffmpeg log; SIGKILL takes ffmpeg with it (PDEATHSIG) and the
// next run sweeps what the killed one left.
TEST(RenderCommand, InterruptsLeaveNothingBehind) {
  if (runCommand("command -v ffmpeg").status != 0) GTEST_SKIP() << "ffmpeg not installed";
  const fs::path dir = th::test::freshTempDir("render_cmd_interrupt");
  const fs::path tmp = dir / "tmp";
  fs::create_directories(tmp);
  CommandResult r =
      runCommand(exe() + " fap demo --seconds 600 --out '" + (dir / "long.fap").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string render = "TMPDIR='" + tmp.string() + "' " + exe() + " render --fap '" +
                             (dir / "long.fap").string() + "' --size 128x128 --out '" +
                             (dir / "out" / "frames").string() + "' --mp4 '" +
                             (dir / "out" / "long.mp4").string() + "'";
  for (const char* sig : {"INT", "TERM"}) {
    // Started in the background, signalled once frames flow (the progress line), then reaped.
    r = runCommand("(" + render + " 2>'" + (dir / "log").string() +
                   "' & p=$!; for i in $(seq 200); do grep -q \"frames (\" '" +
                   (dir / "log").string() +
                   "' 2>/dev/null && break; sleep 0.1; done; sleep 0.5; kill -" + sig +
                   " $p; wait $p; echo status=$?)");
    const int expected = std::string(sig) == "INT" ? 130 : 143;
    EXPECT_NE(r.output.find("status=" + std::to_string(expected)), std::string::npos)
        << sig << ": " << r.output << readBytes(dir / "log");
    EXPECT_FALSE(th::test::processMentions(dir / "out"))
        << "a process still writes into the output folder after SIG" << sig;
    for (const auto& e : fs::directory_iterator(dir / "out"))
      ADD_FAILURE() << "SIG" << sig << " left " << e.path();
    for (const auto& e : fs::directory_iterator(tmp))
      ADD_FAILURE() << "SIG" << sig << " left " << e.path();
  }
  r = runCommand("(" + render + " 2>'" + (dir / "log").string() +
                 "' & p=$!; for i in $(seq 200); do grep -q \"frames (\" '" +
                 (dir / "log").string() +
                 "' 2>/dev/null && break; sleep 0.1; done; sleep 0.5; kill -KILL $p; wait $p; "
                 "sleep 1; echo status=$?)");
  EXPECT_FALSE(th::test::processMentions(dir / "out")) << "ffmpeg outlived a SIGKILLed render";
  int leftovers = 0;
  for (const auto& e : fs::directory_iterator(dir / "out"))
    leftovers += e.path().filename().string().rfind(".tmp-", 0) == 0;
  EXPECT_GT(leftovers, 0) << "the kill left nothing to sweep: the test did not test the sweep";
  r = runCommand(exe() + " render --fap '" + demoFap().string() +
                 "' --size 64x64 --frames 0:2 --out '" + (dir / "out" / "frames").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const auto& e : fs::directory_iterator(dir / "out"))
    EXPECT_EQ(e.path().filename(), "frames") << "not swept: " << e.path();
}

}  // namespace
