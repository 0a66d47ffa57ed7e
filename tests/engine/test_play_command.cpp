// `talkinghead play` window smoke test under Xvfb (the test starts xvfb-run itself): open,
// play frames, resize (swapchain recreation), close cleanly with zero validation messages.
// Without a display, play fails with a clear message. The built-in face and the project's demo
// stream: no ../shared needed.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include "engine_test_support.h"

namespace {

using th::test::CommandResult;
using th::test::runCommand;

TEST(PlayCommand, WindowPlaysResizesAndClosesUnderXvfb) {
  const auto fap = th::test::sourceDir() / "content/faps/demo.fap";
  if (runCommand("command -v xvfb-run").status != 0) {
    if (th::test::vulkanRequired()) FAIL() << "xvfb-run is not installed (Debian: xvfb)";
    GTEST_SKIP() << "xvfb-run not installed";
  }
  const CommandResult r = runCommand(
      "timeout 120 xvfb-run -a -s '-screen 0 1024x768x24' " + std::string(TH_TALKINGHEAD_EXE) +
      " play --fap '" + fap.string() +
      "' --size 320x240 --exit-after-frames 30 --test-resize 400x300 --overlay --validation");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("presented 30 frames"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 swapchain recreations"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" 0 validation messages"), std::string::npos) << r.output;
}

TEST(PlayCommand, WithoutDisplayFailsClearly) {
  const auto fap = th::test::sourceDir() / "content/faps/demo.fap";
  const CommandResult r =
      runCommand("env -u DISPLAY -u WAYLAND_DISPLAY timeout 60 " + std::string(TH_TALKINGHEAD_EXE) +
                 " play --fap '" + fap.string() + "'");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("no display"), std::string::npos) << r.output;
}

}  // namespace
