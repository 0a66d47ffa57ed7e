// seatInnerParts and faceForward (calibrate/part_seating.h) on spheres: a part through the
// skin's front retreats until it clears it; an eyeball larger than its hidden socket has the
// socket's walls pushed out; a socket wall closing the eye's aperture is carried back with the
// eyeball (frontRays counts what it blocks); the face's forward axis from landmarks.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "calibrate/part_seating.h"
#include "face/face.h"

namespace {

// A closed UV sphere (poles on ±z), outward-facing, appended to V/F; returns its first vertex.
int appendSphere(th::MatX3d& V, th::MatX3i& F, const Eigen::Vector3d& c, double r, int rings = 12,
                 int segments = 16) {
  const int first = static_cast<int>(V.rows());
  std::vector<Eigen::Vector3d> pts{c + Eigen::Vector3d(0, 0, r)};
  for (int i = 1; i < rings; ++i) {
    const double t = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double p = 2 * M_PI * j / segments;
      pts.push_back(c + r * Eigen::Vector3d(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p),
                                            std::cos(t)));
    }
  }
  pts.push_back(c - Eigen::Vector3d(0, 0, r));
  std::vector<Eigen::Vector3i> tris;
  const auto ring = [&](int i, int j) { return first + 1 + (i - 1) * segments + (j % segments); };
  const int south = first + static_cast<int>(pts.size()) - 1;
  for (int j = 0; j < segments; ++j) {
    tris.emplace_back(first, ring(1, j), ring(1, j + 1));
    tris.emplace_back(south, ring(rings - 1, j + 1), ring(rings - 1, j));
    for (int i = 1; i + 1 < rings; ++i) {
      tris.emplace_back(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      tris.emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  }
  V.conservativeResize(V.rows() + static_cast<Eigen::Index>(pts.size()), 3);
  for (size_t i = 0; i < pts.size(); ++i) V.row(first + static_cast<Eigen::Index>(i)) = pts[i];
  const Eigen::Index f0 = F.rows();
  F.conservativeResize(f0 + static_cast<Eigen::Index>(tris.size()), 3);
  for (size_t i = 0; i < tris.size(); ++i) F.row(f0 + static_cast<Eigen::Index>(i)) = tris[i];
  return first;
}

double pairwise(const th::MatX3d& V, int a, int b) {
  return (V.row(a) - V.row(b)).norm();
}

TEST(PartSeating, APartThroughTheSkinsFrontRetreatsUntilItClearsItAndKeepsItsShape) {
  th::MatX3d V(0, 3);
  th::MatX3i F(0, 3);
  appendSphere(V, F, Eigen::Vector3d::Zero(), 1.0, 24, 32);
  const int part = appendSphere(V, F, Eigen::Vector3d(0, 0, 0.95), 0.2);
  std::vector<int> label(static_cast<size_t>(V.rows()), 0);
  for (Eigen::Index v = part; v < V.rows(); ++v) label[static_cast<size_t>(v)] = 1;
  const th::MatX3d before = V;

  const std::vector<calibrate::PartSeat> seats =
      calibrate::seatInnerParts(V, F, before, label, Eigen::Vector3d::UnitZ());
  ASSERT_EQ(seats.size(), 1u);
  EXPECT_GT(seats[0].crossingBefore, 10);
  EXPECT_EQ(seats[0].crossingAfter, 0);
  EXPECT_EQ(seats[0].scale, 1.0);  // going back clears it for less than any shrink would
  EXPECT_GT(seats[0].retreat, 0.14);
  EXPECT_LT(seats[0].retreat, 0.4);
  // Moved straight back, shape kept, skin untouched.
  EXPECT_NEAR(V(part, 0), before(part, 0), 1e-12);
  EXPECT_NEAR(V(part, 2), before(part, 2) - seats[0].retreat, 1e-12);
  EXPECT_NEAR(pairwise(V, part, part + 5), pairwise(before, part, part + 5), 1e-12);
  EXPECT_TRUE(V.topRows(part) == before.topRows(part));
}

TEST(PartSeating, AnEyeballLargerThanItsHiddenSocketPushesTheWallsOutAndKeepsItsSize) {
  th::MatX3d V(0, 3);
  th::MatX3i F(0, 3);
  appendSphere(V, F, Eigen::Vector3d::Zero(), 1.0, 24, 32);
  // The socket is smaller than the eyeball and off its centre, so their surfaces cross.
  const Eigen::Vector3d centre(0, 0, 0.5);
  const int socket = appendSphere(V, F, Eigen::Vector3d(0, 0, 0.42), 0.25, 16, 24);
  const int eye = appendSphere(V, F, centre, 0.3, 16, 24);
  std::vector<int> label(static_cast<size_t>(V.rows()), 0);
  std::vector<bool> cavity(static_cast<size_t>(V.rows()), false);
  for (Eigen::Index v = socket; v < eye; ++v) cavity[static_cast<size_t>(v)] = true;
  for (Eigen::Index v = eye; v < V.rows(); ++v) label[static_cast<size_t>(v)] = 1;
  // Anchored where it is (an identity similarity), so it is not centred and shrunk to the
  // socket first.
  calibrate::PartAnchor anchor;
  anchor.label = 1;
  anchor.from.resize(4, 3);
  anchor.from << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  anchor.to = anchor.from;
  const th::MatX3d before = V;

  const auto seats =
      calibrate::seatInnerParts(V, F, before, label, Eigen::Vector3d::UnitZ(), cavity, {anchor});
  ASSERT_EQ(seats.size(), 1u);
  EXPECT_TRUE(seats[0].anchored);
  EXPECT_GT(seats[0].crossingBefore, 10);
  EXPECT_EQ(seats[0].crossingAfter, 0);
  EXPECT_EQ(seats[0].scale, 1.0);
  EXPECT_EQ(seats[0].retreat, 0.0);  // the outer skin was never crossed
  EXPECT_GT(seats[0].wallsPushed, 10);
  EXPECT_LT(seats[0].wallsPushed, eye - socket);  // the socket's floor was already clear
  for (Eigen::Index v = socket; v < eye; ++v)
    EXPECT_GT((V.row(v).transpose() - centre).norm(), 0.3 * 1.06 - 1e-9) << v;
  EXPECT_TRUE(V.topRows(socket) == before.topRows(socket));  // the seen skin is not moved
}

TEST(PartSeating, WithoutAnAnchorAnEyeballIsCentredAndShrunkIntoItsSocket) {
  th::MatX3d V(0, 3);
  th::MatX3i F(0, 3);
  appendSphere(V, F, Eigen::Vector3d::Zero(), 1.0, 24, 32);
  const int socket = appendSphere(V, F, Eigen::Vector3d(0, 0, 0.5), 0.25, 16, 24);
  const int eye = appendSphere(V, F, Eigen::Vector3d(0, 0.02, 0.52), 0.3, 16, 24);
  std::vector<int> label(static_cast<size_t>(V.rows()), 0);
  std::vector<bool> cavity(static_cast<size_t>(V.rows()), false);
  for (Eigen::Index v = socket; v < eye; ++v) cavity[static_cast<size_t>(v)] = true;
  for (Eigen::Index v = eye; v < V.rows(); ++v) label[static_cast<size_t>(v)] = 1;
  const th::MatX3d before = V;
  const auto seats =
      calibrate::seatInnerParts(V, F, before, label, Eigen::Vector3d::UnitZ(), cavity);
  ASSERT_EQ(seats.size(), 1u);
  EXPECT_FALSE(seats[0].anchored);
  EXPECT_EQ(seats[0].crossingAfter, 0);
  EXPECT_NEAR(seats[0].centred, std::hypot(0.02, 0.02), 1e-3);
  EXPECT_LT(seats[0].scale, 0.25 / 0.3);
  EXPECT_EQ(seats[0].wallsPushed, 0);
}

TEST(PartSeating, FaceForwardIsTheDirectionTheFaceLooksIn) {
  const face::Face generic = face::loadFace(face::defaultFacePath());
  const Eigen::Vector3d f = calibrate::faceForward(generic.landmarks);
  EXPECT_GT(f.dot(Eigen::Vector3d::UnitZ()), 0.99) << f.transpose();  // the MPEG-4 frame: +z
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  calibrate::Landmarks turned = generic.landmarks;
  for (calibrate::Landmark& l : turned.points) l.position = 7.0 * (R * l.position);
  EXPECT_GT(calibrate::faceForward(turned).dot(R * f), 0.999);
}

TEST(PartSeating, EyeAnchorsTakeTheEyesCornersLidsAndPupilOnTheirEyeball) {
  const face::Face generic = face::loadFace(face::defaultFacePath());
  std::vector<int> label = th::connectedComponents(generic.mesh.vertexCount(), generic.mesh.F);
  const auto anchors = calibrate::eyeAnchors(generic.landmarks, generic.landmarks, label);
  ASSERT_EQ(anchors.size(), 2u);
  for (const calibrate::PartAnchor& a : anchors) {
    EXPECT_NE(a.label, 0);
    EXPECT_EQ(a.from.rows(), 5);
    EXPECT_TRUE(a.from == a.to);
  }
  EXPECT_NE(anchors[0].label, anchors[1].label);
  // A generic whose pupils are skin vertices has no eyeball to anchor.
  std::fill(label.begin(), label.end(), 0);
  EXPECT_TRUE(calibrate::eyeAnchors(generic.landmarks, generic.landmarks, label).empty());
}

// The outer skin as a unit sphere with an opening about +z (faces whose corners all lie above
// z = 0.9: an aperture about 25° wide), a hidden socket of radius 0.3 about (0, 0, 0.5), open
// in front (its faces above z = 0.7 dropped) and, when `turned`, turned 90° about y so that its
// opening faces +x and its wall closes the aperture; an eyeball of radius 0.2 in it.
struct ApertureScene {
  th::MatX3d V = th::MatX3d(0, 3), modelled;
  th::MatX3i F = th::MatX3i(0, 3);
  std::vector<int> label;
  std::vector<bool> cavity;
  int socket = 0, eye = 0;
};

// The faces of F from row `from` on, less those whose three corners have z above `cut`.
void dropCap(th::MatX3i& F, const th::MatX3d& V, Eigen::Index from, double cut) {
  th::MatX3i kept(F.rows(), 3);
  Eigen::Index n = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    bool above = f >= from;
    for (int k = 0; k < 3; ++k) above = above && V(F(f, k), 2) > cut;
    if (!above) kept.row(n++) = F.row(f);
  }
  F = kept.topRows(n);
}

ApertureScene apertureScene(bool turned, bool open = true) {
  ApertureScene s;
  const Eigen::Vector3d centre(0, 0, 0.5);
  appendSphere(s.V, s.F, Eigen::Vector3d::Zero(), 1.0, 24, 32);
  if (open) dropCap(s.F, s.V, 0, 0.9);
  const Eigen::Index socketFaces = s.F.rows();
  s.socket = appendSphere(s.V, s.F, centre, 0.3, 16, 24);
  dropCap(s.F, s.V, socketFaces, 0.7);
  s.eye = appendSphere(s.V, s.F, centre, 0.2, 16, 24);
  s.label.assign(static_cast<size_t>(s.V.rows()), 0);
  s.cavity.assign(static_cast<size_t>(s.V.rows()), false);
  for (int v = s.socket; v < s.eye; ++v) s.cavity[static_cast<size_t>(v)] = true;
  for (Eigen::Index v = s.eye; v < s.V.rows(); ++v) s.label[static_cast<size_t>(v)] = 1;
  s.modelled = s.V;
  if (turned) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).matrix();
    for (int v = s.socket; v < s.eye; ++v)
      s.V.row(v) = (centre + R * (s.V.row(v).transpose() - centre)).transpose();
  }
  return s;
}

TEST(PartSeating, FrontRaysCountTheApertureRaysAHiddenWallBlocks) {
  const Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
  constexpr int all = calibrate::FrontRays::kRays;
  const ApertureScene seen = apertureScene(false);
  calibrate::FrontRays r =
      calibrate::frontRays(seen.V, seen.F, seen.label, seen.cavity, 1, forward);
  EXPECT_EQ(r.open, all);
  EXPECT_EQ(r.blocked, 0);
  const ApertureScene closedByWall = apertureScene(true);
  r = calibrate::frontRays(closedByWall.V, closedByWall.F, closedByWall.label, closedByWall.cavity,
                           1, forward);
  EXPECT_EQ(r.open, all);
  EXPECT_EQ(r.blocked, all);
  // Sideways (+x), out through the turned socket's opening: the outer skin covers every ray.
  r = calibrate::frontRays(closedByWall.V, closedByWall.F, closedByWall.label, closedByWall.cavity,
                           1, Eigen::Vector3d::UnitX());
  EXPECT_EQ(r.open, 0);
  EXPECT_EQ(r.blocked, 0);
  // A closed lid (no aperture) covers every ray, wall or not.
  const ApertureScene lid = apertureScene(true, false);
  r = calibrate::frontRays(lid.V, lid.F, lid.label, lid.cavity, 1, forward);
  EXPECT_EQ(r.open, 0);
  EXPECT_EQ(r.blocked, 0);
}

// Anchored where it is (an identity similarity), as the eyes are from their landmarks.
calibrate::PartAnchor stayPut() {
  calibrate::PartAnchor anchor;
  anchor.label = 1;
  anchor.from.resize(4, 3);
  anchor.from << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  anchor.to = anchor.from;
  return anchor;
}

TEST(PartSeating, ASocketWallClosingTheApertureIsCarriedBackWithTheEyeball) {
  ApertureScene s = apertureScene(true);
  const th::MatX3d before = s.V;
  // Seated looking down +Z, the eyeball anchored where it was modelled.
  const auto seat = [](ApertureScene& scene) {
    return calibrate::seatInnerParts(scene.V, scene.F, scene.modelled, scene.label,
                                     Eigen::Vector3d::UnitZ(), scene.cavity, {stayPut()});
  };
  const auto seats = seat(s);
  ASSERT_EQ(seats.size(), 1u);
  EXPECT_EQ(seats[0].crossingAfter, 0);
  EXPECT_EQ(seats[0].scale, 1.0);
  EXPECT_EQ(seats[0].frontRaysOpen, calibrate::FrontRays::kRays);
  EXPECT_EQ(seats[0].frontRaysBlocked, 0);
  // A socket with no rim is carried whole: every socket vertex a face uses is back where it
  // was modelled around the eyeball (the dropped cap's vertices are no wall).
  std::vector<bool> used(static_cast<size_t>(s.V.rows()), false);
  for (Eigen::Index f = 0; f < s.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) used[static_cast<size_t>(s.F(f, k))] = true;
  int walls = 0;
  for (int v = s.socket; v < s.eye; ++v) {
    if (!used[static_cast<size_t>(v)]) continue;
    ++walls;
    EXPECT_LT((s.V.row(v) - s.modelled.row(v)).norm(), 1e-9) << v;
  }
  EXPECT_EQ(seats[0].wallsCarried, walls);
  // The seen skin is not moved.
  EXPECT_TRUE(s.V.topRows(s.socket) == before.topRows(s.socket));
  // A socket already clear of its eyeball and of its aperture keeps its fitted walls.
  ApertureScene clear = apertureScene(false);
  for (int v = clear.socket; v < clear.eye; ++v) clear.V(v, 0) += 0.01;  // fitted, not modelled
  const th::MatX3d fitted = clear.V;
  const auto kept = seat(clear);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].wallsCarried, 0);
  EXPECT_EQ(kept[0].frontRaysBlocked, 0);
  EXPECT_TRUE(clear.V.topRows(clear.eye) == fitted.topRows(clear.eye));
}

}  // namespace
