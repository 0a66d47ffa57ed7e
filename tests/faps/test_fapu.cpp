#include <gtest/gtest.h>

#include "common/error.h"
#include "common/mesh.h"
#include "faps/fapu.h"

namespace {

faps::FeaturePoints syntheticPoints() {
  return {{"3.1", {3, 4.5, 8}},    {"3.3", {3, 3.5, 8}},   {"3.2", {-3, 4.6, 8}},
          {"3.4", {-3, 3.4, 8}},   {"3.5", {3.1, 4, 8.2}}, {"3.6", {-3.1, 4, 8.2}},
          {"9.15", {0, -0.5, 10}}, {"2.2", {0, -2.5, 10}}, {"8.3", {2.5, -2.6, 9}},
          {"8.4", {-2.4, -2.6, 9}}};
}

TEST(Fapu, MeasuredAsTheStandardDefines) {
  faps::FapuReport report;
  faps::Fapu f = faps::measureFapu(syntheticPoints(), "points.json", &report);
  EXPECT_DOUBLE_EQ(f.IRISD0, 0.5 * (1.0 + 1.2));
  EXPECT_DOUBLE_EQ(f.ES0, 6.2);
  EXPECT_DOUBLE_EQ(f.ENS0, 4.5);
  EXPECT_DOUBLE_EQ(f.MNS0, 2.0);
  EXPECT_DOUBLE_EQ(f.MW0, 4.9);
  EXPECT_DOUBLE_EQ(f.unitValue(faps::FapUnit::MW), 4.9 / 1024);
  EXPECT_DOUBLE_EQ(f.unitValue(faps::FapUnit::AU), 1e-5);
  EXPECT_EQ(report.notes.size(), 5u);
}

TEST(Fapu, MissingOrDegeneratePointsAreNamed) {
  // The file and the point (or distance) as th::InputError's field ("" when nothing is thrown).
  const auto errorField = [](const faps::FeaturePoints& p) -> std::string {
    try {
      faps::measureFapu(p, "points.json");
    } catch (const th::InputError& e) {
      EXPECT_EQ(e.file(), "points.json");
      return e.field();
    }
    return "";
  };
  auto p = syntheticPoints();
  p.erase("9.15");
  EXPECT_EQ(errorField(p), "9.15");
  p = syntheticPoints();
  p["8.4"] = p["8.3"];
  EXPECT_EQ(errorField(p), "MW0");
  EXPECT_EQ(errorField(syntheticPoints()), "");
}

TEST(Fapu, SubnasaleEstimateFindsTheConcavity) {
  // A mid-sagittal profile: nose tip at y=0,z=10; concave dip at y=-1,z=8.5; lip at y=-2,z=9.5.
  th::MatX3d V(5, 3);
  V << 0, 0, 10, 0, -0.5, 9.0, 0, -1, 8.5, 0, -1.5, 9.0, 0, -2, 9.5;
  faps::FeaturePoints p = {{"9.3", {0, 0, 10}}, {"8.1", {0, -2, 9.5}}};
  Eigen::Vector3d sn;
  ASSERT_TRUE(faps::estimateSubnasale(V, p, &sn));
  EXPECT_DOUBLE_EQ(sn.y(), -1);
}

}  // namespace
