// All 66 low-level FAPs act on the default face in the standard's positive direction with
// magnitude value × FAPU and stay inside their zones; every shared FAP stream plays cleanly.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <set>

#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/fap_table.h"
#include "faps/high_level.h"
#include "test_support.h"

namespace {

const face::Face& face() {
  static const face::Face f = face::loadFace(TH_DEFAULT_FACE_DIR);
  return f;
}
const faps::FaceRig& rig() {
  static const faps::FaceRig r = face::buildRig(face());
  return r;
}
int vertexOf(const std::string& name) {
  return face().fdp.find(name)->controlVertex;
}

th::MatX3d deformOne(int fap, double value) {
  std::array<double, faps::kFapCount> v{};
  v[static_cast<size_t>(fap - 1)] = value;
  th::MatX3d out;
  rig().deform(v, out);
  return out;
}

// Vertices of all items that have an influence on `fap`.
std::set<int> zoneOf(int fap) {
  std::set<int> z;
  for (const faps::FdpItem& item : face().fdp.items)
    for (const faps::Influence& in : item.influences)
      if (in.fap == fap) {
        z.insert(item.indices.begin(), item.indices.end());
        z.insert(item.controlVertex);
      }
  return z;
}

TEST(DefaultFaceAnimation, All66LowLevelFapsAreActive) {
  for (int n = 3; n <= 68; ++n)
    EXPECT_TRUE(rig().active[static_cast<size_t>(n - 1)]) << "FAP " << n;
}

TEST(DefaultFaceAnimation, TranslationFapsMoveTheirPointByValueTimesFapuInsideTheirZone) {
  for (const faps::FapInfo& info : faps::fapTable()) {
    if (info.kind != faps::FapKind::Translation || info.number == 27 || info.number == 28) continue;
    SCOPED_TRACE("FAP " + std::to_string(info.number) + " " + std::string(info.name));
    // 300 units, or the FAP's range of motion where that is smaller.
    const double value = std::min(300.0, rig().maxValue[static_cast<size_t>(info.number - 1)]);
    const std::string point(info.featurePoint);
    ASSERT_NE(face().fdp.find(point), nullptr);
    const th::MatX3d out = deformOne(info.number, value);
    const int c = vertexOf(point);
    const Eigen::Vector3d moved = (out.row(c) - face().mesh.V.row(c)).transpose();
    const Eigen::Vector3d expected = value * face().fapu.unitValue(info.unit) * info.direction;
    EXPECT_LT((moved - expected).norm(), 1e-9 * (1 + expected.norm())) << moved.transpose();
    const std::set<int> zone = zoneOf(info.number);
    int outside = 0;
    for (int v = 0; v < out.rows(); ++v)
      if (!zone.count(v) && (out.row(v) - face().mesh.V.row(v)).norm() > 1e-12) ++outside;
    EXPECT_EQ(outside, 0);
  }
}

TEST(DefaultFaceAnimation, InnerAndOuterLipFapsTogetherMoveEachPointOnce) {
  // Streams (and lip coupling) send both contours; each corner must move by its own value, not
  // by the sum of two overlapping zones.
  const double value = 300;
  for (auto [inner, outer, innerPoint, outerPoint] :
       {std::tuple{6, 53, "2.4", "8.3"}, std::tuple{7, 54, "2.5", "8.4"},
        std::tuple{4, 51, "2.2", "8.1"}, std::tuple{5, 52, "2.3", "8.2"}}) {
    std::array<double, faps::kFapCount> v{};
    v[static_cast<size_t>(inner - 1)] = v[static_cast<size_t>(outer - 1)] = value;
    th::MatX3d out;
    rig().deform(v, out);
    for (auto [fap, point] : {std::pair{inner, innerPoint}, std::pair{outer, outerPoint}}) {
      const faps::FapInfo& info = faps::fapInfo(fap);
      const int c = vertexOf(point);
      const double along = (out.row(c) - face().mesh.V.row(c)).dot(info.direction.transpose());
      const double expected = value * face().fapu.unitValue(info.unit);
      EXPECT_NEAR(along, expected, 0.25 * expected)
          << "FAPs " << inner << "+" << outer << " at " << point;
    }
  }
}

TEST(DefaultFaceAnimation, ZonesRespectTheRegionMasks) {
  auto zone = [](const char* fp) {
    const faps::FdpItem* item = face().fdp.find(fp);
    return std::set<int>(item->indices.begin(), item->indices.end());
  };
  // Upper and lower lip zones do not reach across the mouth.
  for (const char* up : {"2.2", "2.6", "2.7", "8.1", "8.5", "8.6"})
    for (const char* low : {"2.3", "2.8", "2.9", "8.2", "8.7", "8.8"}) {
      EXPECT_FALSE(zone(up).count(vertexOf(low))) << up << " reaches " << low;
      EXPECT_FALSE(zone(low).count(vertexOf(up))) << low << " reaches " << up;
    }
  // Lids move only the lid: no eyeball, no other lid, no brow.
  const int leftEye = rig().leftEye.vertices.front(), rightEye = rig().rightEye.vertices.front();
  const std::vector<int> comp = th::connectedComponents(face().mesh.vertexCount(), face().mesh.F);
  for (const char* lid : {"3.1", "3.2", "3.3", "3.4"}) {
    for (int v : zone(lid)) {
      EXPECT_NE(comp[static_cast<size_t>(v)], comp[static_cast<size_t>(leftEye)]) << lid;
      EXPECT_NE(comp[static_cast<size_t>(v)], comp[static_cast<size_t>(rightEye)]) << lid;
    }
    for (const char* other : {"3.1", "3.2", "3.3", "3.4", "4.1", "4.2", "4.3", "4.4"})
      if (std::string(other) != lid) {
        EXPECT_FALSE(zone(lid).count(vertexOf(other))) << lid << " reaches " << other;
      }
  }
  // The jaw carries the lower teeth and the tongue, not the upper teeth.
  EXPECT_TRUE(zone("2.1").count(vertexOf("9.9")));
  EXPECT_TRUE(zone("2.1").count(vertexOf("6.1")));
  EXPECT_FALSE(zone("2.1").count(vertexOf("9.8")));
  EXPECT_FALSE(zone("2.1").count(vertexOf("2.2")));
}

TEST(DefaultFaceAnimation, EyeAndHeadRotationsTurnTheStandardWay) {
  const double value = 20000;  // 0.2 rad
  const double angle = value * 1e-5;
  auto movedOf = [&](int fap, const char* point) {
    const th::MatX3d out = deformOne(fap, value);
    const int c = vertexOf(point);
    return std::pair<Eigen::Vector3d, Eigen::Vector3d>(face().mesh.V.row(c).transpose(),
                                                       out.row(c).transpose());
  };
  // Eyes: positive yaw looks to the face's left (+x), positive pitch looks down.
  for (auto [fap, point, pivot] :
       {std::tuple{23, "3.5", rig().leftEye.pivot}, std::tuple{24, "3.6", rig().rightEye.pivot}}) {
    const auto [before, after] = movedOf(fap, point);
    EXPECT_GT(after.x(), before.x() + 1e-3) << "FAP " << fap;
    const double turned = std::acos(
        std::clamp((before - pivot).normalized().dot((after - pivot).normalized()), -1.0, 1.0));
    EXPECT_NEAR(turned, angle, 1e-9) << "FAP " << fap;
  }
  for (auto [fap, point] : {std::pair{25, "3.5"}, std::pair{26, "3.6"}}) {
    const auto [before, after] = movedOf(fap, point);
    EXPECT_LT(after.y(), before.y() - 1e-3) << "FAP " << fap;
  }
  // Eyeball thrust: the pupil comes forward by value × ES.
  for (auto [fap, point] : {std::pair{27, "3.5"}, std::pair{28, "3.6"}}) {
    const auto [before, after] = movedOf(fap, point);
    EXPECT_NEAR(after.z() - before.z(),
                300 * face().fapu.unitValue(faps::FapUnit::ES) * value / 300, 1e-9)
        << fap;
  }
  // Head about 7.1: pitch nods the nose down, yaw turns it to the face's left, roll tilts the
  // top of the head toward the right shoulder.
  const Eigen::Vector3d pivot = rig().headPivot;
  EXPECT_LT(movedOf(48, "9.3").second.y(), movedOf(48, "9.3").first.y());
  EXPECT_GT(movedOf(49, "9.3").second.x(), movedOf(49, "9.3").first.x());
  EXPECT_LT(movedOf(50, "11.4").second.x(), movedOf(50, "11.4").first.x());
  // The turn about each axis (pitch x, yaw y, roll z), seen in the plane across that axis.
  for (auto [fap, axis] : {std::pair{48, 0}, std::pair{49, 1}, std::pair{50, 2}}) {
    const auto [before, after] = movedOf(fap, "9.3");
    EXPECT_NEAR((before - pivot).norm(), (after - pivot).norm(), 1e-9);
    Eigen::Vector3d a = before - pivot, b = after - pivot;
    a[axis] = 0;
    b[axis] = 0;
    EXPECT_NEAR(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)), angle, 1e-6)
        << "FAP " << fap;
  }
}

TEST(DefaultFaceAnimation, PupilDilationAndTongueRoll) {
  for (auto [fap, point] : {std::pair{29, "3.5"}, std::pair{30, "3.6"}}) {
    const th::MatX3d out = deformOne(fap, 200);
    const Eigen::Vector3d c = face().mesh.V.row(vertexOf(point)).transpose();
    int grew = 0;
    for (int v : face().fdp.find(point)->indices) {
      const Eigen::Vector3d p = face().mesh.V.row(v).transpose(), q = out.row(v).transpose();
      const double r0 = std::hypot(p.x() - c.x(), p.y() - c.y()),
                   r1 = std::hypot(q.x() - c.x(), q.y() - c.y());
      EXPECT_GE(r1, r0 - 1e-12);
      grew += r1 > r0 + 1e-9;
    }
    EXPECT_GT(grew, 10) << "FAP " << fap;
  }
  const double value = 10000;
  const th::MatX3d out = deformOne(47, value);
  const double mid = face().points.at("6.1").x();
  for (const char* side : {"6.3", "6.4"}) {
    const int c = vertexOf(side);
    EXPECT_NEAR(out(c, 1) - face().mesh.V(c, 1), std::abs(face().mesh.V(c, 0) - mid) * value * 1e-5,
                1e-9)
        << side;
  }
}

TEST(DefaultFaceAnimation, BlinkClosesTheLidsOverTheEye) {
  // One IRISD (1024 units) brings the upper lid down to the lower lid's neutral height.
  for (auto [fap, top, bottom] : {std::tuple{19, "3.1", "3.3"}, std::tuple{20, "3.2", "3.4"}}) {
    const th::MatX3d out = deformOne(fap, 1024);
    EXPECT_NEAR(out(vertexOf(top), 1), face().mesh.V(vertexOf(bottom), 1),
                0.05 * face().fapu.IRISD0)
        << top;
  }
}

TEST(DefaultFaceAnimation, RangesOfMotionAreExplicitAndLeaveRoomToMove) {
  // The FDP states each range (fdp build, zone_builder.cpp); the rig uses exactly those, and
  // each bound it sets still lets its FAP move the point a visible distance (>= 2 mm).
  ASSERT_FALSE(face().fdp.ranges.empty());
  for (const faps::FapRange& r : face().fdp.ranges) {
    SCOPED_TRACE("FAP " + std::to_string(r.fap));
    const size_t i = static_cast<size_t>(r.fap - 1);
    EXPECT_EQ(rig().minValue[i], r.min);
    EXPECT_EQ(rig().maxValue[i], r.max);
    const double unit = face().fapu.unitValue(faps::fapInfo(r.fap).unit);
    EXPECT_GE(-r.min * unit, 0.2);
    EXPECT_GE(r.max * unit, 0.2);
  }
  // Beyond a bound the face holds still; the test above checks value × FAPU inside it.
  const faps::FapRange& r = face().fdp.ranges.front();
  const double bound = std::isfinite(r.max) ? r.max : r.min;
  const th::MatX3d at = deformOne(r.fap, bound), beyond = deformOne(r.fap, 3 * bound);
  EXPECT_EQ(at, beyond);
}

TEST(DefaultFaceAnimation, EveryStreamPlaysWithoutInvertedTrianglesOrRunaways) {
  // The shared streams when ../shared is there, and always the project's own demo stream.
  std::vector<std::filesystem::path> files;
  for (const std::filesystem::path& dir :
       {th::test::sharedData("faps"), th::test::sourceDir() / "content" / "faps"}) {
    if (dir.empty() || !std::filesystem::is_directory(dir)) continue;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".fap") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << "no FAP stream found";
  if (th::test::sharedData("faps").empty())
    std::cout << "[ NOTE     ] ../shared/data/faps absent: playing only content/faps/*.fap\n";
  const th::Mesh& m = face().mesh;
  const th::Aabb box = th::boundingBox(m.V);
  const double slack = 0.3 * box.extent().norm();
  faps::FapReadOptions read;
  read.allowFractional = true;
  read.allowFrameCountMismatch = true;
  for (const auto& file : files) {
    SCOPED_TRACE(file.filename().string());
    const faps::FapStream stream = faps::readFap(file, read);
    const auto frames = faps::resolveFrames(stream);
    th::MatX3d out;
    int inverted = 0, runaway = 0, clamped = 0;
    for (const auto& frame : frames) {
      std::array<double, faps::kFapCount> values = faps::lowLevelValues(frame);
      clamped += rig().limited(values) != values;
      // Head rotation is rigid; compare the rest with the neutral orientation of each triangle.
      values[47] = values[48] = values[49] = 0;
      rig().deform(values, out);
      for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
        const Eigen::Vector3d a0 = m.V.row(m.F(f, 0)), b0 = m.V.row(m.F(f, 1)),
                              c0 = m.V.row(m.F(f, 2));
        const Eigen::Vector3d a1 = out.row(m.F(f, 0)), b1 = out.row(m.F(f, 1)),
                              c1 = out.row(m.F(f, 2));
        const Eigen::Vector3d n0 = (b0 - a0).cross(c0 - a0), n1 = (b1 - a1).cross(c1 - a1);
        // Rigidly rotated eyeballs turn their triangles by at most the eye angle (< 90°).
        if (n0.dot(n1) <= 0) ++inverted;
      }
      for (int v = 0; v < out.rows(); ++v) {
        const Eigen::Vector3d p = out.row(v).transpose();
        if (((p - box.min).array() < -slack).any() || ((p - box.max).array() > slack).any())
          ++runaway;
      }
    }
    // The zones' weights fade into each other and their radii keep the streams' amplitudes
    // under the fold bound (content/README.md "Folds"): not one triangle turns over.
    EXPECT_EQ(inverted, 0) << "inverted triangle-frames (th_fold_probe says which FAPs)";
    RecordProperty(file.stem().string() + "_inverted_triangle_frames", std::to_string(inverted));
    RecordProperty(file.stem().string() + "_frames_clamped_by_a_range_of_motion",
                   std::to_string(clamped));
    EXPECT_EQ(runaway, 0) << "vertex-frames outside the sane bound";
  }
}

}  // namespace
