#include <gtest/gtest.h>

#include "common/atomic_file.h"
#include "faps/demo_stream.h"
#include "test_support.h"

namespace {

TEST(DemoStream, IsDeterministicAndMatchesTheCommittedContent) {
  const faps::FapStream s = faps::demoStream();
  EXPECT_EQ(s.frames.size(), 150u);
  EXPECT_EQ(s.declaredFrameCount, 150);
  const std::string text = faps::formatFap(s);
  EXPECT_EQ(text, faps::formatFap(faps::demoStream()));
  // content/faps/demo.fap is `talkinghead fap demo` output; regenerate it if this fails.
  EXPECT_EQ(text, th::readWholeFile(th::test::sourceDir() / "content/faps/demo.fap"));
  const faps::FapStream again = faps::parseFap(text, "demo.fap");
  EXPECT_EQ(again.frames.size(), s.frames.size());
  // It exercises visemes, eyelids, eyeballs, brows, lips and the head.
  const auto used = s.fapsUsed();
  for (int fap : {1, 6, 19, 23, 31, 48, 49, 50, 59}) EXPECT_TRUE(used[fap - 1]) << fap;
}

}  // namespace
