// The one parser of each command-line value (app/cli_values.h, app/camera_option.h).
#include <gtest/gtest.h>

#include <functional>

#include "cli_values.h"
#include "common/error.h"
#ifdef TH_WITH_ENGINE
#include "camera_option.h"
#endif

namespace {

std::string fieldOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const th::InputError& e) {
    return e.file();
  }
  return "";
}

TEST(CliValues, SizesAreWxHWithinLimits) {
  EXPECT_EQ(app::parseSize("640x480"), std::make_pair(640, 480));
  EXPECT_EQ(app::parseSize("16X8192"), std::make_pair(16, 8192));
  for (const char* bad : {"640", "640x", "x480", "640x480x", "640x480px", "15x480", "640x8193",
                          "-640x480", "640*480", ""})
    EXPECT_EQ(fieldOf([&] { app::parseSize(bad); }), "--size") << bad;
  EXPECT_EQ(fieldOf([] { app::parseSize("1x1", "--window"); }), "--window");
}

TEST(CliValues, FrameRangesAreClippedToTheStream) {
  EXPECT_EQ(app::parseFrameRange("", 10), std::make_pair(0, 9));
  EXPECT_EQ(app::parseFrameRange("3:", 10), std::make_pair(3, 9));
  EXPECT_EQ(app::parseFrameRange(":4", 10), std::make_pair(0, 4));
  EXPECT_EQ(app::parseFrameRange("2:400", 10), std::make_pair(2, 9));
  for (const char* bad : {"3", "a:4", "-1:4", "5:2", "10:12"})
    EXPECT_EQ(fieldOf([&] { app::parseFrameRange(bad, 10); }), "--frames") << bad;
  EXPECT_EQ(fieldOf([] { app::parseFrameRange("", 0); }), "--frames");
}

#ifdef TH_WITH_ENGINE
TEST(CliValues, CamerasByName) {
  EXPECT_EQ(app::parseCameraOption("orbit"), engine::CameraPreset::Orbit);
  EXPECT_EQ(app::parseCameraOption("three-quarter"), engine::CameraPreset::ThreeQuarter);
  EXPECT_EQ(fieldOf([] { app::parseCameraOption("top"); }), "--camera");
}
#endif

}  // namespace
