#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/error.h"
#include "faps/face_rig.h"

namespace {

using faps::FaceRig;
using Values = std::array<double, faps::kFapCount>;

// A synthetic "face": a 21×21 grid in the z = 0 plane (x,y ∈ [−10,10]) plus two separate
// octahedral "eyeballs". Vertex ids of the grid: row-major, id = (y+10)*21 + (x+10).
struct Synthetic {
  th::MatX3d V;
  th::MatX3i F;
  faps::Fdp fdp;
  faps::FeaturePoints points;
  faps::Fapu fapu;
  int leftEyeFront = -1;
  std::vector<int> leftEye;
};

int gridId(int x, int y) {
  return (y + 10) * 21 + (x + 10);
}

Synthetic makeSynthetic() {
  Synthetic s;
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  for (int y = -10; y <= 10; ++y)
    for (int x = -10; x <= 10; ++x) v.emplace_back(x, y, 0);
  for (int y = -10; y < 10; ++y)
    for (int x = -10; x < 10; ++x) {
      f.emplace_back(gridId(x, y), gridId(x + 1, y), gridId(x + 1, y + 1));
      f.emplace_back(gridId(x, y), gridId(x + 1, y + 1), gridId(x, y + 1));
    }
  auto octahedron = [&](const Eigen::Vector3d& c, double r, std::vector<int>* ids) {
    const int base = static_cast<int>(v.size());
    const Eigen::Vector3d d[6] = {{r, 0, 0},  {-r, 0, 0}, {0, r, 0},
                                  {0, -r, 0}, {0, 0, r},  {0, 0, -r}};
    for (auto& o : d) v.push_back(c + o);
    const int t[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                         {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    for (auto& tri : t) f.emplace_back(base + tri[0], base + tri[1], base + tri[2]);
    if (ids)
      for (int k = 0; k < 6; ++k) ids->push_back(base + k);
    return base + 4;  // front (+z) vertex
  };
  s.leftEyeFront = octahedron({3, 5, 1}, 0.8, &s.leftEye);
  const int rightFront = octahedron({-3, 5, 1}, 0.8, nullptr);
  s.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) s.V.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  s.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) s.F.row(static_cast<Eigen::Index>(i)) = f[i].transpose();

  auto zone = [&](int cx, int cy, int r) {
    std::vector<int> z;
    for (int y = -10; y <= 10; ++y)
      for (int x = -10; x <= 10; ++x)
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) z.push_back(gridId(x, y));
    std::sort(z.begin(), z.end());
    return z;
  };
  using faps::InfluenceType;
  s.fdp.items.push_back(
      {"2.1", gridId(0, -6), "synthetic", zone(0, -6, 3), {{3, InfluenceType::Sph, 0.3}}, {}});
  s.fdp.items.push_back({"4.1",
                         gridId(2, 6),
                         "synthetic",
                         zone(2, 6, 2),
                         {{31, InfluenceType::WaveY, 0.2}, {37, InfluenceType::Sph, 0.3}},
                         {}});
  // A one-vertex zone (dmax = 0): must not produce NaN.
  s.fdp.items.push_back(
      {"5.1", gridId(5, -2), "synthetic", {gridId(5, -2)}, {{39, InfluenceType::Sph, 0.25}}, {}});
  s.points = faps::featurePointsFromFdp(s.fdp, s.V);
  s.points["3.5"] = s.V.row(s.leftEyeFront).transpose();
  s.points["3.6"] = s.V.row(rightFront).transpose();
  s.points["7.1"] = Eigen::Vector3d(0, -3, -4);
  s.fapu.IRISD0 = 1.0;
  s.fapu.ES0 = 6.0;
  s.fapu.ENS0 = 4.0;
  s.fapu.MNS0 = 2.0;
  s.fapu.MW0 = 5.0;
  return s;
}

Values frame(std::initializer_list<std::pair<int, double>> entries) {
  Values v{};
  for (auto [fap, value] : entries) v[static_cast<size_t>(fap - 1)] = value;
  return v;
}

Eigen::Vector3d displacement(const FaceRig& rig, const Values& v, int vertex) {
  th::MatX3d out;
  rig.deform(v, out);
  return (out.row(vertex) - rig.neutral.row(vertex)).transpose();
}

// The field of the th::InputError that buildFaceRig throws for s ("" when it does not throw).
std::string rigErrorField(const Synthetic& s) {
  try {
    faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp");
  } catch (const th::InputError& e) {
    EXPECT_EQ(e.file(), "synthetic.fdp");
    return e.field();
  }
  return "";
}

TEST(FaceRig, AllZeroFrameIsNeutral) {
  Synthetic s = makeSynthetic();
  FaceRig rig = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp");
  th::MatX3d out;
  rig.deform(Values{}, out);
  EXPECT_EQ(out, s.V);
}

TEST(FaceRig, FeaturePointMovesValueTimesFapuAlongTheStandardDirection) {
  Synthetic s = makeSynthetic();
  FaceRig rig = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp");
  const double mns = 2.0 / 1024, ens = 4.0 / 1024, es = 6.0 / 1024;
  Eigen::Vector3d d = displacement(rig, frame({{3, 512}}), gridId(0, -6));
  EXPECT_NEAR(d.y(), -512 * mns, 1e-12);  // open_jaw: down
  EXPECT_NEAR(d.x(), 0, 1e-12);
  // Two influences on one item for different FAPs.
  d = displacement(rig, frame({{31, 300}}), gridId(2, 6));
  EXPECT_NEAR(d.y(), 300 * ens, 1e-12);  // raise_l_i_eyebrow: up
  d = displacement(rig, frame({{37, 100}}), gridId(2, 6));
  EXPECT_NEAR(d.x(), -100 * es, 1e-12);  // squeeze_l_eyebrow: toward the face's right (−x)
  // One-vertex zone.
  d = displacement(rig, frame({{39, 200}}), gridId(5, -2));
  ASSERT_TRUE(d.allFinite());
  EXPECT_NEAR(d.x(), 200 * es, 1e-12);  // puff_l_cheek: left (+x)
}

TEST(FaceRig, XfaceGainIsTwiceTheCoefficient) {
  Synthetic s = makeSynthetic();
  faps::RigOptions o;
  o.gain = faps::GainMode::Xface;
  FaceRig rig = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp", o);
  Eigen::Vector3d d = displacement(rig, frame({{3, 512}}), gridId(0, -6));
  EXPECT_NEAR(d.y(), -2 * 0.3 * 512 * 2.0 / 1024, 1e-12);
}

TEST(FaceRig, ZoneFallsOffAndNothingOutsideMoves) {
  Synthetic s = makeSynthetic();
  FaceRig rig = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp");
  th::MatX3d out;
  rig.deform(frame({{3, 700}}), out);
  const auto& zone = s.fdp.items[0].indices;
  for (int i = 0; i < 21 * 21; ++i) {
    const double moved = (out.row(i) - s.V.row(i)).norm();
    if (!std::binary_search(zone.begin(), zone.end(), i)) {
      EXPECT_EQ(moved, 0.0) << "vertex " << i << " outside the zone moved";
    }
  }
  // Raised cosine: the zone edge (distance 3) gets weight 0, halfway more than the edge.
  EXPECT_NEAR((out.row(gridId(0, -3)) - s.V.row(gridId(0, -3))).norm(), 0, 1e-12);
  EXPECT_GT((out.row(gridId(0, -5)) - s.V.row(gridId(0, -5))).norm(),
            (out.row(gridId(0, -4)) - s.V.row(gridId(0, -4))).norm());
}

TEST(FaceRig, BidirectionalFapsMoveBothWays) {
  Synthetic s = makeSynthetic();
  FaceRig rig = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp");
  const Eigen::Vector3d up = displacement(rig, frame({{31, 250}}), gridId(2, 6));
  const Eigen::Vector3d down = displacement(rig, frame({{31, -250}}), gridId(2, 6));
  EXPECT_GT(up.y(), 0);
  EXPECT_LT(down.y(), 0);
  EXPECT_NEAR((up + down).norm(), 0, 1e-12);
}

double maxPairwiseChange(const th::MatX3d& a, const th::MatX3d& b, const std::vector<int>& ids) {
  double worst = 0;
  for (int i : ids)
    for (int j : ids)
      worst =
          std::max(worst, std::abs((a.row(i) - a.row(j)).norm() - (b.row(i) - b.row(j)).norm()));
  return worst;
}

TEST(FaceRig, EyeRotationIsRigidAndSigned) {
  Synthetic s = makeSynthetic();
  FaceRig rig = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp");
  ASSERT_TRUE(rig.leftEye.separateMesh);
  ASSERT_EQ(rig.leftEye.vertices.size(), 6u);
  th::MatX3d yaw, pitch;
  rig.deform(frame({{23, 20000}}), yaw);  // 0.2 rad to the face's left
  rig.deform(frame({{25, 20000}}), pitch);
  EXPECT_LT(maxPairwiseChange(s.V, yaw, s.leftEye), 1e-12);
  EXPECT_LT(maxPairwiseChange(s.V, pitch, s.leftEye), 1e-12);
  const Eigen::Vector3d front0 = s.V.row(s.leftEyeFront), pivot = rig.leftEye.pivot;
  const Eigen::Vector3d fy = yaw.row(s.leftEyeFront), fp = pitch.row(s.leftEyeFront);
  EXPECT_GT(fy.x(), front0.x());  // gaze turns to +x
  EXPECT_LT(fp.y(), front0.y());  // gaze turns down
  EXPECT_NEAR(std::acos((fy - pivot).normalized().dot((front0 - pivot).normalized())), 0.2, 1e-9);
  // The other eye does not move with the left eye's FAPs.
  EXPECT_EQ(yaw.row(rig.rightEye.vertices[0]), s.V.row(rig.rightEye.vertices[0]));
}

TEST(FaceRig, HeadRotationPreservesDistancesAboveThePivot) {
  Synthetic s = makeSynthetic();
  FaceRig rig = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp");
  std::vector<int> rigid;
  for (int i = 0; i < rig.vertexCount(); ++i)
    if (rig.headWeight(i) == 1.0) rigid.push_back(i);
  ASSERT_GT(rigid.size(), 100u);
  for (int fap : {48, 49, 50}) {
    th::MatX3d out;
    rig.deform(frame({{fap, 30000}}), out);
    EXPECT_LT(maxPairwiseChange(s.V, out, rigid), 1e-9) << "FAP " << fap;
    for (int i : rigid)
      EXPECT_NEAR((out.row(i).transpose() - rig.headPivot).norm(),
                  (s.V.row(i).transpose() - rig.headPivot).norm(), 1e-9);
  }
  // Signs: the eye front (in front of the pivot, above it) as a probe.
  const Eigen::Vector3d p0 = s.V.row(s.leftEyeFront);
  th::MatX3d out;
  rig.deform(frame({{48, 20000}}), out);  // pitch: nod down
  EXPECT_LT(out(s.leftEyeFront, 1) - p0.y(), 0);
  rig.deform(frame({{49, 20000}}), out);  // yaw: turn to the face's left
  EXPECT_GT(out(s.leftEyeFront, 0) - p0.x(), 0);
  rig.deform(frame({{50, 20000}}), out);  // roll: top tilts to the face's right (−x)
  EXPECT_LT(out(gridId(0, 10), 0), 0);
  // The base of the neck stays where it is.
  EXPECT_EQ(rig.headWeight(gridId(0, -10)), 0.0);
}

TEST(FaceRig, TransformsAgreeWithDeform) {
  Synthetic s = makeSynthetic();
  FaceRig rig = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp");
  const Values v = frame({{3, 300}, {23, 1000}, {49, 5000}});
  th::MatX3d lin, full;
  rig.deformLinear(v, lin);
  rig.deform(v, full);
  const faps::FrameTransforms t = rig.transforms(v);
  const int i = gridId(-7, 8);  // not an eye vertex: only the head transform applies
  const Eigen::Vector3d p = lin.row(i);
  const Eigen::Vector3d expected = p + rig.headWeight(i) * (t.headR * p + t.headT - p);
  EXPECT_NEAR((full.row(i).transpose() - expected).norm(), 0, 1e-12);
}

TEST(FaceRig, RejectsAnFdpThatDoesNotFitTheMesh) {
  Synthetic s = makeSynthetic();
  s.fdp.items[0].indices.push_back(100000);
  EXPECT_EQ(rigErrorField(s), "fdp[name=" + s.fdp.items[0].name + "]/indices");
  s = makeSynthetic();
  s.fdp.items[0].controlVertex = -1;
  EXPECT_EQ(rigErrorField(s), "fdp[name=" + s.fdp.items[0].name + "]");
}

TEST(FaceRig, AMissingHeadPivotWithoutEarLobesIsNamed) {
  Synthetic s = makeSynthetic();
  s.points.erase("7.1");
  s.points.erase("10.5");
  EXPECT_EQ(rigErrorField(s), "7.1");
}

TEST(FaceRig, AWeightProfileReplacesTheRaisedCosine) {
  Synthetic s = makeSynthetic();
  faps::FdpItem& jaw = s.fdp.items[0];
  const Eigen::Vector3d c = s.V.row(jaw.controlVertex);
  // The same zone once as Xface defines it and once with its raised cosine written out as
  // weights: the same deformation.
  double dmax = 0;
  for (int v : jaw.indices) dmax = std::max(dmax, (s.V.row(v).transpose() - c).norm());
  for (int v : jaw.indices)
    jaw.weights.push_back(
        0.5 * (1 + std::cos(std::numbers::pi * (s.V.row(v).transpose() - c).norm() / dmax)));
  const FaceRig plain =
      faps::buildFaceRig(s.V, s.F, makeSynthetic().fdp, s.points, s.fapu, "synthetic.fdp");
  const FaceRig weighted = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp");
  EXPECT_LT((plain.basis - weighted.basis).cwiseAbs().maxCoeff(), 1e-15);
  // Any profile: each vertex moves by its weight relative to the control vertex's, which moves
  // by value × FAPU (Standard) or 2·coef·weight × value × FAPU (Xface).
  for (size_t k = 0; k < jaw.weights.size(); ++k)
    jaw.weights[k] = jaw.indices[k] == jaw.controlVertex ? 0.8 : 0.1 * static_cast<double>(k % 7);
  const FaceRig standard = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp");
  faps::RigOptions xface;
  xface.gain = faps::GainMode::Xface;
  const FaceRig raw = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp", xface);
  const double mns = 2.0 / 1024;
  for (size_t k = 0; k < jaw.indices.size(); ++k) {
    const int v = jaw.indices[k];
    EXPECT_NEAR(displacement(standard, frame({{3, 512}}), v).y(), -512 * mns * jaw.weights[k] / 0.8,
                1e-12)
        << v;
    EXPECT_NEAR(displacement(raw, frame({{3, 512}}), v).y(), -2 * 0.3 * jaw.weights[k] * 512 * mns,
                1e-12)
        << v;
  }
  EXPECT_NEAR(displacement(standard, frame({{3, 512}}), jaw.controlVertex).y(), -512 * mns, 1e-12);
  // A profile that does not match its zone is refused.
  jaw.weights.pop_back();
  EXPECT_EQ(rigErrorField(s), "fdp[name=" + jaw.name + "]/weights");
}

TEST(FaceRig, RangesOfMotionClampTheValuesDeformUses) {
  Synthetic s = makeSynthetic();
  s.fdp.ranges.push_back({3, -100, 200});
  const FaceRig rig = faps::buildFaceRig(s.V, s.F, s.fdp, s.points, s.fapu, "synthetic.fdp");
  const double mns = 2.0 / 1024;
  EXPECT_NEAR(displacement(rig, frame({{3, 150}}), gridId(0, -6)).y(), -150 * mns,
              1e-12);  // inside: linear
  EXPECT_NEAR(displacement(rig, frame({{3, 512}}), gridId(0, -6)).y(), -200 * mns, 1e-12);
  EXPECT_NEAR(displacement(rig, frame({{3, -512}}), gridId(0, -6)).y(), 100 * mns, 1e-12);
  EXPECT_EQ(rig.limited(frame({{3, 512}, {31, 5000}}))[2], 200);
  EXPECT_EQ(rig.limited(frame({{3, 512}, {31, 5000}}))[30],
            5000);  // FAPs without a range: as given
  // deformLinear is the plain linear map (callers limit first).
  th::MatX3d lin;
  rig.deformLinear(frame({{3, 512}}), lin);
  EXPECT_NEAR(lin(gridId(0, -6), 1) - s.V(gridId(0, -6), 1), -512 * mns, 1e-12);
  s.fdp.ranges.push_back({31, 10, 20});  // does not contain 0
  EXPECT_EQ(rigErrorField(s), "range[fap=31]");
}

}  // namespace
