// app::FrameWriter: frames pushed are all written, whole and in the right files; a write error
// surfaces from finish() (or the next push) instead of being lost; the destructor drains.
#include <gtest/gtest.h>

#include <fstream>

#include "engine/image.h"
#include "frame_writer.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;

engine::RgbaImage patternImage(int w, int h, uint8_t seed) {
  engine::RgbaImage img;
  img.width = w;
  img.height = h;
  img.pixels.resize(static_cast<size_t>(w) * h * 4);
  for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = static_cast<uint8_t>(i * 7 + seed);
  return img;
}

TEST(FrameWriter, WritesEveryPushedFrameWhole) {
  const fs::path dir = th::test::freshTempDir("frame_writer_ok");
  {
    app::FrameWriter writer(2);
    for (int i = 0; i < 12; ++i)
      writer.push(dir / ("f" + std::to_string(i) + ".png"),
                  patternImage(33, 17, static_cast<uint8_t>(i)));
    writer.finish();
  }
  for (int i = 0; i < 12; ++i) {
    const engine::RgbaImage back = engine::readPng(dir / ("f" + std::to_string(i) + ".png"));
    EXPECT_EQ(back.pixels, patternImage(33, 17, static_cast<uint8_t>(i)).pixels) << i;
  }
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 12);  // no temporary left
}

TEST(FrameWriter, DestructorDrainsTheQueue) {
  const fs::path dir = th::test::freshTempDir("frame_writer_drain");
  {
    app::FrameWriter writer(4);
    for (int i = 0; i < 4; ++i)
      writer.push(dir / ("f" + std::to_string(i) + ".png"), patternImage(8, 8, 1));
  }
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(fs::exists(dir / ("f" + std::to_string(i) + ".png"))) << i;
}

TEST(FrameWriter, WriteErrorIsRethrown) {
  const fs::path dir = th::test::freshTempDir("frame_writer_err");
  std::ofstream(dir / "file") << "x";  // a file where a directory is needed
  app::FrameWriter writer(2);
  writer.push(dir / "file" / "f0.png", patternImage(8, 8, 1));
  EXPECT_THROW({ writer.finish(); }, std::exception);
}

}  // namespace
