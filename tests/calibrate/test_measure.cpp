// Surface distances (calibrate/measure.h) on meshes with known answers.
#include <gtest/gtest.h>

#include "calibrate/measure.h"
#include "grid_mesh.h"

namespace {
using namespace calibrate;

th::Mesh grid(int n, double z) { return th::test::gridMesh(n, 1.0, z); }

TEST(Measure, ParallelSquaresAreTheirGapApart) {
  const th::Mesh a = grid(6, 0), b = grid(11, 0.25);  // different triangulations
  const HausdorffDistance d = hausdorffDistance(a, b);
  for (const OneSidedDistance* s : {&d.ab, &d.ba}) {
    EXPECT_NEAR(s->min, 0.25, 1e-12);
    EXPECT_NEAR(s->max, 0.25, 1e-12);
    EXPECT_NEAR(s->mean, 0.25, 1e-12);
    EXPECT_NEAR(s->rms, 0.25, 1e-12);
  }
  EXPECT_NEAR(d.hausdorff, 0.25, 1e-12);
}

TEST(Measure, SampleCountsFollowMeshLab) {
  const th::Mesh a = grid(6, 0), b = grid(3, 0);
  SamplingOptions o;
  o.samples = 500;
  const OneSidedDistance s = oneSidedDistance(a, b, o);
  // every vertex + ~500 edge samples + 500 face samples
  EXPECT_GE(s.samples, 49 + 495 + 500);
  EXPECT_LE(s.samples, 49 + 500 + 500);
  o.edges = o.faces = false;
  EXPECT_EQ(oneSidedDistance(a, b, o).samples, 49);
  EXPECT_NEAR(oneSidedDistance(a, b, o).max, 0, 1e-12);  // coplanar
}

TEST(Measure, OneSidedDistancesDifferForAPartialOverlap) {
  // A is the left half of B: every point of A is on B, but B's right half is far from A.
  th::Mesh b = grid(8, 0);
  th::Mesh a = grid(4, 0);
  a.V.col(0) *= 0.5;
  const HausdorffDistance d = hausdorffDistance(a, b);
  EXPECT_NEAR(d.ab.max, 0, 1e-12);
  EXPECT_NEAR(d.ba.max, 0.5, 1e-12);
  EXPECT_NEAR(d.hausdorff, 0.5, 1e-12);
  EXPECT_GT(d.ba.mean, 0.05);
}

}  // namespace
