// The neck cut (calibrate/neck_cut.h) on cylinders: the input's lowest open loop is its cut, a
// fitted rim inside the input's neck is moved onto it at its own height, one past the cut is
// clamped onto the cut's loop, the cap follows without folding, and measureNeck says so.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "calibrate/fold_repair.h"
#include "calibrate/neck_cut.h"
#include "calibrate/triangle_bvh.h"

namespace {

constexpr int kSides = 24;
constexpr double kPi = 3.14159265358979323846;

struct Tube {
  th::MatX3d V;
  th::MatX3i F;
  std::vector<bool> cap;  // the bottom disk's vertices (closed tubes only)
  std::vector<int> rim;   // the lowest side ring
};

// A tube of radius 1 around +y with one ring of kSides vertices per height (ascending). closed:
// the bottom closed by a flat cap (an inner ring at radius 0.5 and a centre, all cap) and the
// top by a centre vertex; open: both ends left open (two boundary loops).
Tube tube(const std::vector<double>& heights, bool closed) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  const auto ring = [&](double radius, double y) {
    const int first = static_cast<int>(v.size());
    for (int k = 0; k < kSides; ++k) {
      const double a = 2 * kPi * k / kSides;
      v.emplace_back(radius * std::cos(a), y, radius * std::sin(a));
    }
    return first;
  };
  // Quads between two rings, split in two, facing outward (rings ascending in y).
  const auto band = [&](int lower, int upper) {
    for (int k = 0; k < kSides; ++k) {
      const int k1 = (k + 1) % kSides;
      f.emplace_back(lower + k, upper + k, lower + k1);
      f.emplace_back(lower + k1, upper + k, upper + k1);
    }
  };
  Tube t;
  int capFirst = 0, capCount = 0;
  int previous = -1;
  if (closed) {
    capFirst = static_cast<int>(v.size());
    v.emplace_back(0, heights.front(), 0);  // the cap's centre
    const int inner = ring(0.5, heights.front());
    for (int k = 0; k < kSides; ++k) f.emplace_back(capFirst, inner + k, inner + (k + 1) % kSides);
    capCount = 1 + kSides;
    previous = inner;
  }
  for (double y : heights) {
    const int r = ring(1, y);
    if (t.rim.empty())
      for (int k = 0; k < kSides; ++k) t.rim.push_back(r + k);
    if (previous >= 0) band(previous, r);
    previous = r;
  }
  if (closed) {
    const int top = static_cast<int>(v.size());
    v.emplace_back(0, heights.back(), 0);
    for (int k = 0; k < kSides; ++k) f.emplace_back(top, previous + (k + 1) % kSides, previous + k);
  }
  t.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) t.V.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  t.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) t.F.row(static_cast<Eigen::Index>(i)) = f[i].transpose();
  t.cap.assign(v.size(), false);
  for (int i = capFirst; i < capFirst + capCount; ++i) t.cap[static_cast<size_t>(i)] = true;
  return t;
}

// The generic's closed neck (rim at y = −0.5) over an open input neck cut at y = −1 (its rings
// at `inputHeights`), with the input's BVH and cut.
struct NeckScene {
  Tube generic, input;
  calibrate::TriangleBvh bvh;
  calibrate::NeckCut cut;
  explicit NeckScene(std::vector<double> inputHeights)
      : generic(tube({-0.5, 0, 0.5, 1}, true)),
        input(tube(std::move(inputHeights), false)),
        bvh(input.V, input.F),
        cut(calibrate::findNeckCut(input.V, input.F, 0.0)) {}
  calibrate::NeckMeasure measure(const th::MatX3d& V) const {
    return calibrate::measureNeck(V, generic.F, generic.cap, bvh, cut);
  }
  calibrate::NeckResult close(th::MatX3d& V) const {
    return calibrate::closeNeckCut(V, generic.F, generic.V, generic.cap, {}, bvh, cut);
  }
};

int newlyInverted(const Tube& generic, const th::MatX3d& before, const th::MatX3d& after) {
  const std::vector<bool> was = calibrate::invertedTriangles(generic.V, generic.F, before),
                          now = calibrate::invertedTriangles(generic.V, generic.F, after);
  int n = 0;
  for (size_t i = 0; i < now.size(); ++i) n += now[i] && !was[i] ? 1 : 0;
  return n;
}

TEST(NeckCut, TheInputsLowestOpenLoopBelowTheChinIsItsCut) {
  const Tube input = tube({-1, 0, 1, 1.5}, false);
  const calibrate::NeckCut cut = calibrate::findNeckCut(input.V, input.F, 0.0);
  ASSERT_FALSE(cut.empty());
  EXPECT_EQ(cut.loop.size(), static_cast<size_t>(kSides));
  EXPECT_NEAR(cut.centre.y(), -1, 1e-12);
  EXPECT_NEAR(cut.normal.dot(Eigen::Vector3d::UnitY()), 1, 1e-12);
  EXPECT_NEAR(cut.height(Eigen::Vector3d(0.3, -0.5, 0.2)), 0.5, 1e-12);
  EXPECT_NEAR((cut.closestOnLoop(Eigen::Vector3d(2, -1.4, 0)) - Eigen::Vector3d(1, -1, 0)).norm(),
              0, 1e-12);
  // No loop below y = −2 (a closed head, or only eye and mouth openings): no cut.
  EXPECT_TRUE(calibrate::findNeckCut(input.V, input.F, -2.0).empty());
  const Tube closed = tube({-0.5, 0, 0.5}, true);
  EXPECT_TRUE(calibrate::findNeckCut(closed.V, closed.F, 10.0).empty());
}

TEST(NeckCut, TheRimIsTheOuterSkinAroundTheCap) {
  const Tube generic = tube({-0.5, 0, 0.5, 1}, true);
  EXPECT_EQ(calibrate::capRim(generic.F, generic.cap), generic.rim);
  EXPECT_TRUE(calibrate::capRim(generic.F, {}).empty());
}

// The generic's neck ends along the input's (its rim at y = −0.5, the input's cut at −1) but
// the fit left its rim inside the input's neck (radius 0.85): the rim goes onto the input at its
// own height, the cap follows, nothing folds.
TEST(NeckCut, ARimInsideTheInputsNeckIsProjectedOntoIt) {
  const NeckScene scene({-1, -0.5, 0, 0.5, 1, 1.5});
  const Tube& generic = scene.generic;
  th::MatX3d V = generic.V;
  for (int v : generic.rim) {
    V(v, 0) *= 0.85;
    V(v, 2) *= 0.85;
  }
  for (size_t v = 0; v < generic.cap.size(); ++v)
    if (generic.cap[v])
      V.row(static_cast<Eigen::Index>(v)).array() *= Eigen::Array3d(0.85, 1, 0.85).transpose();
  const calibrate::NeckMeasure before = scene.measure(V);
  ASSERT_TRUE(before.measured);
  EXPECT_NEAR(before.rimToInputMax, 0.15, 0.02);
  const th::MatX3d start = V;
  const calibrate::NeckResult r = scene.close(V);
  EXPECT_EQ(r.rimVertices, kSides);
  EXPECT_EQ(r.projected, kSides);
  EXPECT_EQ(r.clamped, 0);
  EXPECT_EQ(r.pulledBack, 0);
  EXPECT_EQ(newlyInverted(generic, start, V), 0);
  for (int v : generic.rim) {
    EXPECT_NEAR(V(v, 1), -0.5, 1e-9) << "the rim keeps its height";
    EXPECT_NEAR(std::hypot(V(v, 0), V(v, 2)), 1, 1e-9);
  }
  // The cap followed outward (its inner ring was at 0.85 · 0.5).
  EXPECT_GT(std::hypot(V(1, 0), V(1, 2)), 0.85 * 0.5 + 0.01);
  const calibrate::NeckMeasure after = scene.measure(V);
  EXPECT_LT(after.rimToInputMax, 1e-9);
  EXPECT_NEAR(after.rimAboveCutMax, 0.5, 1e-9);
  EXPECT_NEAR(after.rimToCutMean, 0.5, 1e-9);
  EXPECT_EQ(after.capBelowCutMax, 0);
  // Nothing else moved.
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (generic.cap[static_cast<size_t>(v)] ||
        std::find(generic.rim.begin(), generic.rim.end(), v) != generic.rim.end())
      continue;
    EXPECT_EQ((V.row(v) - start.row(v)).norm(), 0) << v;
  }
}

// The generic's neck reaches 0.3 past the input's cut: the rim is clamped onto the cut's loop
// and the cap, which hung 0.3 below the cut, closes it.
TEST(NeckCut, ARimPastTheInputsCutIsClampedOntoIt) {
  const NeckScene scene({-1, -0.5, 0, 0.5, 1.5});
  const Tube& generic = scene.generic;
  th::MatX3d V = generic.V;
  V.col(1).array() -= 0.8;  // the rim at −1.3, the ring above it at −0.8
  EXPECT_NEAR(scene.measure(V).capBelowCutMax, 0.3, 1e-9);
  const th::MatX3d start = V;
  const calibrate::NeckResult r = scene.close(V);
  EXPECT_EQ(r.clamped, kSides);
  EXPECT_EQ(r.projected, 0);
  EXPECT_EQ(newlyInverted(generic, start, V), 0);
  const calibrate::NeckMeasure after = scene.measure(V);
  EXPECT_LT(after.rimToCutMax, 1e-9);
  EXPECT_LT(after.rimToInputMax, 1e-9);
  EXPECT_LT(after.capBelowCutMax, 1e-9);
}

// A rim already on the input (within the tolerance) and a fixed rim vertex stay put.
TEST(NeckCut, ARimOnTheInputStays) {
  const NeckScene scene({-1, -0.5, 0, 0.5, 1.5});
  const Tube& generic = scene.generic;
  th::MatX3d V = generic.V;
  const calibrate::NeckResult r = scene.close(V);
  EXPECT_EQ(r.projected + r.clamped, 0);
  EXPECT_EQ((V - generic.V).norm(), 0);
  // No cut (a closed input): nothing moves.
  const calibrate::NeckResult none = calibrate::closeNeckCut(V, generic.F, generic.V, generic.cap,
                                                             {}, scene.bvh, calibrate::NeckCut{});
  EXPECT_EQ(none.rimVertices, 0);
}

}  // namespace
