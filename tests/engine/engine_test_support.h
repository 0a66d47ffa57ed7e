#pragma once
// Engine test helpers: a renderer with validation on (skipped visibly when the machine has
// no Vulkan device, failed instead when TH_REQUIRE_VULKAN=1 as in CI), and golden images.
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "common/error.h"
#include "engine/image.h"
#include "engine/renderer.h"
#include "test_support.h"

namespace th::test {

inline bool vulkanRequired() {
  const char* env = std::getenv("TH_REQUIRE_VULKAN");
  return env && std::string(env) == "1";
}

// Creates a renderer with validation on; on failure returns null and sets `why`.
inline std::unique_ptr<engine::Renderer> makeRenderer(std::string& why, int width = 256,
                                                      int height = 256, int samples = 4) {
  engine::RendererOptions o;
  o.width = width;
  o.height = height;
  o.samples = samples;
  o.validation = true;
  try {
    return std::make_unique<engine::Renderer>(o);
  } catch (const th::EnvironmentError& e) {
    why = e.what();
    return nullptr;
  }
}

// In a test body: `var` becomes the renderer, or the test is skipped (failed in CI).
#define TH_MAKE_RENDERER(var, ...)                                                        \
  std::string var##Why;                                                                   \
  auto var = ::th::test::makeRenderer(var##Why __VA_OPT__(, ) __VA_ARGS__);               \
  if (!var && ::th::test::vulkanRequired()) FAIL() << "no Vulkan renderer: " << var##Why; \
  if (!var) GTEST_SKIP() << "no Vulkan device here: " << var##Why

// Compares with tests/engine/golden/<name>.png: at most `maxFraction` of the pixels may differ
// by more than `threshold` in any channel. TH_UPDATE_GOLDENS=1 (scripts/update-goldens.sh)
// rewrites the golden instead. On failure the actual and diff images are written to
// <build>/test_tmp/golden/.
inline void expectMatchesGolden(const engine::RgbaImage& actual, const std::string& name,
                                int threshold = 12, double maxFraction = 0.005) {
  const std::filesystem::path golden = sourceDir() / "tests/engine/golden" / (name + ".png");
  if (const char* up = std::getenv("TH_UPDATE_GOLDENS"); up && std::string(up) == "1") {
    engine::writePng(golden, actual, false);
    std::cout << "updated golden " << golden << "\n";
    return;
  }
  ASSERT_TRUE(std::filesystem::exists(golden))
      << "missing golden " << golden << " (create it with scripts/update-goldens.sh and review it)";
  const engine::RgbaImage expected = engine::readPng(golden);
  const engine::ImageDiff d = engine::compareImages(actual, expected, threshold);
  const bool ok = !d.sizeMismatch && d.fractionAbove <= maxFraction;
  if (!ok) {
    const std::filesystem::path dir = binaryDir() / "test_tmp/golden";
    std::filesystem::create_directories(dir);
    engine::writePng(dir / (name + ".actual.png"), actual);
    if (!d.sizeMismatch) engine::writePng(dir / (name + ".diff.png"), d.diff);
    ADD_FAILURE() << "image differs from golden " << golden << ": max channel diff "
                  << d.maxChannelDiff << ", " << 100.0 * d.fractionAbove << "% of pixels above "
                  << threshold << " (allowed " << 100.0 * maxFraction << "%)"
                  << (d.sizeMismatch ? " — size mismatch" : "") << "; actual and diff images in "
                  << dir;
  }
}

}  // namespace th::test
