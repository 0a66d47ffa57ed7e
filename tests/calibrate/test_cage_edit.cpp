// The validity checks of a hand-edited cage (calibrate/cage_edit.h) on a synthetic closed cage.
#include <gtest/gtest.h>

#include "calibrate/cage_edit.h"
#include "synthetic_cage.h"

namespace {

calibrate::Cage wobbly() {
  const th::test::SyntheticCage s = th::test::wobblyCage(1);
  calibrate::Cage c;
  c.V = s.V;
  c.F = s.F;
  c.centroid = Eigen::Vector3d::Zero();
  return c;
}

// Points well inside the cage (its radius is at least 0.75).
th::MatX3d innerPoints() {
  th::MatX3d P(3, 3);
  P << 0, 0, 0, 0.3, 0, 0, 0, -0.3, 0.2;
  return P;
}

TEST(CageEdit, CountsPointsOutside) {
  const calibrate::Cage c = wobbly();
  th::MatX3d P(3, 3);
  P << 0, 0, 0, 5, 0, 0, 0, -4, 1;
  EXPECT_EQ(calibrate::pointsOutsideCage(c.V, c.F, P), 2);
  EXPECT_EQ(calibrate::pointsOutsideCage(c.V, c.F, innerPoints()), 0);
}

TEST(CageEdit, LandmarksFoldACageWithFoldsLeftOrTurnedInsideOut) {
  calibrate::Cage c = wobbly();
  EXPECT_FALSE(calibrate::landmarksFoldCage(c));
  c.foldsRemaining = 1;  // the build could not repair one fold
  EXPECT_TRUE(calibrate::landmarksFoldCage(c));
  c.foldsRemaining = 0;
  c.V = -c.V;  // point reflection: every triangle turns inward, the volume negative
  EXPECT_TRUE(calibrate::landmarksFoldCage(c));
}

TEST(CageEdit, AcceptsASmallDrag) {
  const calibrate::Cage c = wobbly();
  th::MatX3d edited = c.V;
  edited.row(0) *= 1.1;  // a vertex pulled outward
  EXPECT_EQ(calibrate::cageEditProblem(c, edited, innerPoints(), 0), "");
}

TEST(CageEdit, RefusesACageTurnedInsideOut) {
  const calibrate::Cage c = wobbly();
  const th::MatX3d mirrored = -c.V;  // point reflection: every triangle's winding flips
  EXPECT_EQ(calibrate::cageEditProblem(c, mirrored, innerPoints(), 0),
            "the drag turns the cage inside out");
}

TEST(CageEdit, RefusesAFold) {
  const calibrate::Cage c = wobbly();
  th::MatX3d edited = c.V;
  edited.row(0) = -0.5 * c.V.row(0);  // through the centre to the other side: its triangles face it
  const std::string why = calibrate::cageEditProblem(c, edited, th::MatX3d(0, 3), 0);
  EXPECT_NE(why.find("the drag folds the cage ("), std::string::npos) << why;
}

TEST(CageEdit, RefusesPushingTheGenericOut) {
  const calibrate::Cage c = wobbly();
  th::MatX3d deformed = innerPoints();
  deformed.row(1) << 3, 0, 0;  // the edit moved a generic vertex past the cage
  EXPECT_EQ(calibrate::cageEditProblem(c, c.V, deformed, 0),
            "the drag pushes 1 vertices of the generic outside its cage");
  EXPECT_EQ(calibrate::cageEditProblem(c, c.V, deformed, 1), "");  // no more than before
}

}  // namespace
