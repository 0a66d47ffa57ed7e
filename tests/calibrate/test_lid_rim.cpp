// The lid rule (calibrate/lid_rim.h, issue 19) on synthetic eyes without a hole in the skin:
// a closed eye (a sheet facing +Z whose skin folds, along a closure line from x = −1 to x = 1,
// into a pocket behind the lids, the upper lid overhanging the lower one, as Lee Perry-Smith's
// closed eyes do), an open one whose lids rest on an eyeball seen through them (MakeHuman's
// kind), the same with the eyeball deep behind the lids (the generic's kind: refused), and a
// flat sheet (refused).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "calibrate/lid_rim.h"
#include "calibrate/triangle_bvh.h"

namespace {

// The profile of the fold in (y, z), from the cheek up to the brow; kLowerMargin and
// kUpperMargin are the lids' margins, on the closure line.
constexpr double kProfile[][2] = {
    {-0.6, 0},     {-0.5, 0},     {-0.4, 0},   {-0.3, 0},   {-0.2, 0},   {-0.1, 0},
    {0, 0},                                                               // lower margin
    {-0.05, -0.1}, {-0.1, -0.25}, {0.0, -0.4}, {0.2, -0.4}, {0.4, -0.3},  // the pocket
    {0.25, -0.12}, {0.06, -0.01},                                         //
    {0, 0.03},                                                            // upper margin
    {0.1, 0.05},   {0.2, 0.05},   {0.3, 0.05}, {0.4, 0.05}, {0.5, 0.05}, {0.6, 0.05}};
constexpr int kProfileSize = static_cast<int>(std::size(kProfile));
constexpr int kLowerMargin = 6, kUpperMargin = 14;
constexpr int kColumns = 29;  // x = −1.4 … 1.4, step 0.1

// depth 0 (no fold at all: a flat sheet) or 1. The fold's depth, overhang and the line's height
// fall off as 1 − x² and vanish at the line's ends (x = ±1); beyond, the sheet is flat.
struct Sheet {
  th::MatX3d V;
  th::MatX3i F;
  std::vector<int> label;
  std::vector<std::vector<int>> neighbours;
};

Sheet closedEye(double depth) {
  Sheet s;
  s.V.resize(kColumns * kProfileSize, 3);
  for (int i = 0; i < kColumns; ++i) {
    const double x = -1.4 + 0.1 * i, a = depth * std::max(0.0, 1 - x * x);
    for (int j = 0; j < kProfileSize; ++j) {
      double y = kProfile[j][0], z = kProfile[j][1];
      if (j > kLowerMargin && j < kUpperMargin) y *= a;  // the pocket closes toward the ends
      s.V.row(i * kProfileSize + j) << x, y + 0.1 * a, a * z;
    }
  }
  s.F.resize(2 * (kColumns - 1) * (kProfileSize - 1), 3);
  int f = 0;
  for (int i = 0; i + 1 < kColumns; ++i)
    for (int j = 0; j + 1 < kProfileSize; ++j) {
      const int p = i * kProfileSize + j, q = p + kProfileSize;
      s.F.row(f++) << p, q, q + 1;
      s.F.row(f++) << p, q + 1, p + 1;
    }
  s.label.assign(static_cast<size_t>(s.V.rows()), 0);
  s.neighbours.resize(static_cast<size_t>(s.V.rows()));
  for (int t = 0; t < s.F.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      s.neighbours[static_cast<size_t>(s.F(t, k))].push_back(s.F(t, (k + 1) % 3));
      s.neighbours[static_cast<size_t>(s.F(t, (k + 1) % 3))].push_back(s.F(t, k));
    }
  return s;
}

calibrate::LidRim run(const Sheet& s) {
  const calibrate::TriangleBvh bvh(s.V, s.F);
  calibrate::LidRimInput in;
  in.V = &s.V;
  in.F = &s.F;
  in.label = &s.label;
  in.bvh = &bvh;
  in.skinNeighbours = &s.neighbours;
  in.centre = Eigen::Vector3d(0, 0.05, 0);  // a carried ring a little off the line
  in.xLo = -1.1;
  in.xHi = 0.9;
  in.height = 10;
  in.upperShares = {0.25, 0.5, 0.75};
  in.lowerShares = {0.25, 0.5, 0.75};
  return calibrate::findLidRim(in);
}

}  // namespace

TEST(LandmarkLidRim, ClosedEyeRingFromTheClosureLine) {
  const Sheet s = closedEye(1);
  const calibrate::LidRim r = run(s);
  ASSERT_TRUE(r.found) << r.why;
  EXPECT_TRUE(r.closed);  // no eyeball is seen
  const auto at = [&](int v) { return Eigen::Vector3d(s.V.row(v).transpose()); };
  // The corners at the line's ends.
  ASSERT_GE(r.cornerLo, 0);
  ASSERT_GE(r.cornerHi, 0);
  EXPECT_NEAR(at(r.cornerLo).x(), -1, 1e-9);
  EXPECT_NEAR(at(r.cornerHi).x(), 1, 1e-9);
  EXPECT_NEAR(at(r.cornerLo).y(), 0, 1e-9);
  EXPECT_NEAR(at(r.cornerHi).y(), 0, 1e-9);
  // At 25/50/75 % of the corner span (x = −0.5, 0, 0.5): the upper ring one row above the line
  // (the first row of the upper lid past its margin), the lower ring just below it.
  ASSERT_EQ(r.upper.size(), 3u);
  ASSERT_EQ(r.lower.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const double x = -0.5 + 0.5 * k;
    const int column = static_cast<int>(std::lround((x + 1.4) / 0.1));
    EXPECT_EQ(r.upper[static_cast<size_t>(k)], column * kProfileSize + kUpperMargin + 1) << x;
    EXPECT_EQ(r.lower[static_cast<size_t>(k)], column * kProfileSize + kLowerMargin - 1) << x;
  }
  // The pupil on the line at mid-eye, on its front (the upper margin, which overhangs).
  EXPECT_EQ(r.pupil, 14 * kProfileSize + kUpperMargin);
}

namespace {

// An open eye whose skin has no hole (as MakeHuman's): the lids' margins part by 0.4 at
// mid-eye, their inner sides fold back into a socket, and a separate part (a plate standing for
// the eyeball's front, label 1) sits `plateDepth` behind the margins. All of it closes toward
// x = ±1 as 1 − x², as in closedEye.
constexpr double kOpen[][2] = {
    {-0.7, 0},     {-0.6, 0},    {-0.5, 0},    {-0.4, 0},   {-0.3, 0},                  //
    {-0.2, 0},                                                                          // lower
    {-0.22, -0.1}, {-0.3, -0.3}, {-0.2, -0.5}, {0.2, -0.5}, {0.3, -0.3}, {0.22, -0.1},  //
    {0.2, 0},                                                                           // upper
    {0.3, 0},      {0.4, 0},     {0.5, 0},     {0.6, 0},    {0.7, 0}};
constexpr int kOpenSize = static_cast<int>(std::size(kOpen));
constexpr int kOpenLower = 5, kOpenUpper = 12;

Sheet openEye(double plateDepth) {
  Sheet s;
  constexpr int kPlate = 19 * 9;  // x = −0.9 … 0.9, y = −0.32 … 0.32
  s.V.resize(kColumns * kOpenSize + kPlate, 3);
  for (int i = 0; i < kColumns; ++i) {
    const double x = -1.4 + 0.1 * i, a = std::max(0.0, 1 - x * x);
    for (int j = 0; j < kOpenSize; ++j) {
      const bool fold = j >= kOpenLower && j <= kOpenUpper;
      s.V.row(i * kOpenSize + j) << x, fold ? a * kOpen[j][0] : kOpen[j][0],
          fold ? a * kOpen[j][1] : kOpen[j][1];
    }
  }
  const int plate0 = kColumns * kOpenSize;
  for (int i = 0; i < 19; ++i)
    for (int j = 0; j < 9; ++j) {
      const double x = -0.9 + 0.1 * i, a = 1 - x * x;
      s.V.row(plate0 + i * 9 + j) << x, -0.32 + 0.08 * j, -plateDepth * a - 0.01;
    }
  std::vector<Eigen::Vector3i> faces;
  for (int i = 0; i + 1 < kColumns; ++i)
    for (int j = 0; j + 1 < kOpenSize; ++j) {
      const int p = i * kOpenSize + j, q = p + kOpenSize;
      faces.push_back({p, q, q + 1});
      faces.push_back({p, q + 1, p + 1});
    }
  for (int i = 0; i + 1 < 19; ++i)
    for (int j = 0; j + 1 < 9; ++j) {
      const int p = plate0 + i * 9 + j, q = p + 9;
      faces.push_back({p, q, q + 1});
      faces.push_back({p, q + 1, p + 1});
    }
  s.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f)
    s.F.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
  s.label.assign(static_cast<size_t>(s.V.rows()), 0);
  for (int v = plate0; v < s.V.rows(); ++v) s.label[static_cast<size_t>(v)] = 1;
  s.neighbours.resize(static_cast<size_t>(s.V.rows()));
  for (int t = 0; t < s.F.rows(); ++t) {
    if (s.label[static_cast<size_t>(s.F(t, 0))] != 0) continue;  // skin edges only
    for (int k = 0; k < 3; ++k) {
      s.neighbours[static_cast<size_t>(s.F(t, k))].push_back(s.F(t, (k + 1) % 3));
      s.neighbours[static_cast<size_t>(s.F(t, (k + 1) % 3))].push_back(s.F(t, k));
    }
  }
  return s;
}

}  // namespace

TEST(LandmarkLidRim, OpenEyeRingIsTheRimAroundTheVisibleEyeball) {
  const Sheet s = openEye(0.06);  // the lids rest on the eyeball: their inner sides behind it
  const calibrate::LidRim r = run(s);
  ASSERT_TRUE(r.found) << r.why;
  EXPECT_FALSE(r.closed);
  EXPECT_EQ(r.pupil, -1);  // the pupil is the eyeball rule's
  ASSERT_GE(r.cornerLo, 0);
  ASSERT_GE(r.cornerHi, 0);
  EXPECT_NEAR(s.V(r.cornerLo, 0), -1, 1e-9);
  EXPECT_NEAR(s.V(r.cornerHi, 0), 1, 1e-9);
  ASSERT_EQ(r.upper.size(), 3u);
  ASSERT_EQ(r.lower.size(), 3u);
  for (int k = 0; k < 3; ++k) {  // on the margins themselves at x = −0.5, 0, 0.5
    const int column = static_cast<int>(std::lround((-0.5 + 0.5 * k + 1.4) / 0.1));
    EXPECT_EQ(r.upper[static_cast<size_t>(k)], column * kOpenSize + kOpenUpper) << k;
    EXPECT_EQ(r.lower[static_cast<size_t>(k)], column * kOpenSize + kOpenLower) << k;
  }
}

TEST(LandmarkLidRim, RefusesAnEyeballSeenOnlyDeepBehindTheLids) {
  // The generic's kind of eye: the eyeball is seen through the aperture, but far behind the
  // lids' margins (their inner sides are hidden by the lids, not by it).
  const calibrate::LidRim r = run(openEye(0.4));
  EXPECT_FALSE(r.found);
  std::printf("deep eyeball: %s\n", r.why.c_str());
}

TEST(LandmarkLidRim, RefusesWithoutAFold) {
  const calibrate::LidRim r = run(closedEye(0));
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.why.empty());
  std::printf("flat sheet: %s\n", r.why.c_str());
}
