// calibrate/landmarks.h on top of the one JSON reader: the 56 required, and partial sets.
#include <gtest/gtest.h>

#include "calibrate/landmarks.h"
#include "common/error.h"
#include "grid_mesh.h"

namespace {

int slotOf(std::string_view name) {
  const auto names = calibrate::requiredLandmarkNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

const std::string kTwo =
    R"({"landmarks": [{"name": "9.3", "position": [1.5, 2.5, 0]}, {"name": "2.1", "vertex": 7}]})";

TEST(Landmarks, PartialSetFillsItsSlots) {
  const th::Mesh mesh = th::test::gridMesh(8, 8);
  const auto slots = calibrate::parsePartialLandmarks(kTwo, "two.json", mesh);
  ASSERT_EQ(slots.size(), static_cast<size_t>(calibrate::kLandmarkCount));
  int filled = 0;
  for (const auto& s : slots) filled += s.has_value();
  EXPECT_EQ(filled, 2);
  const auto& nose = slots[static_cast<size_t>(slotOf("9.3"))];
  ASSERT_TRUE(nose);
  EXPECT_EQ(nose->vertex, -1);
  EXPECT_EQ(nose->position, Eigen::Vector3d(1.5, 2.5, 0));
  const auto& chin = slots[static_cast<size_t>(slotOf("2.1"))];
  ASSERT_TRUE(chin);
  EXPECT_EQ(chin->position, mesh.V.row(7).transpose());
}

TEST(Landmarks, TheFullReaderWantsAll56) {
  const th::Mesh mesh = th::test::gridMesh(8, 8);
  try {
    calibrate::parseLandmarks(kTwo, "two.json", mesh);
    FAIL() << "a partial set was accepted";
  } catch (const th::InputError& e) {
    EXPECT_NE(e.message().find("missing required landmarks: 2.10"), std::string::npos) << e.what();
  }
}

TEST(Landmarks, PartialSetsAreCheckedAgainstTheMesh) {
  const th::Mesh mesh = th::test::gridMesh(8, 8);
  EXPECT_THROW(calibrate::parsePartialLandmarks(
                   R"({"landmarks": [{"name": "9.3", "position": [1, 1, 3]}]})", "off.json", mesh),
               th::InputError);  // 3 above a plane of diagonal 11.3
  EXPECT_THROW(calibrate::parsePartialLandmarks(
                   R"({"landmarks": [{"name": "9.3", "vertex": 3}, {"name": "2.1", "vertex": 3}]})",
                   "shared.json", mesh),
               th::InputError);  // two points on one vertex
  EXPECT_THROW(calibrate::parsePartialLandmarks(R"({"landmarks": [{"name": "99.9", "vertex": 3}]})",
                                                "name.json", mesh),
               th::InputError);
}

}  // namespace
