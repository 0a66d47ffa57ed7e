// CPU reference deformer (see face_rig.h). Raised-cosine zones after Xface's
// RaisedCosInfluence (reference mpeg4-fa.md §6.1–6.2); rotations per ISO/IEC 14496-2 C.3
// (AU = 1e-5 rad) about the eye pivots and FP 7.1, not Xface's buggy gains (§6.3).
#include "faps/face_rig.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>

#include "common/error.h"

namespace faps {
using th::connectedComponents;
namespace {

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

double influenceDistance(InfluenceType type, const Eigen::Vector3d& p, const Eigen::Vector3d& c) {
  switch (type) {
    case InfluenceType::Sph:
      return (p - c).norm();
    case InfluenceType::WaveX:
      return std::abs(p.x() - c.x());
    case InfluenceType::WaveY:
      return std::abs(p.y() - c.y());
    case InfluenceType::WaveZ:
      return std::abs(p.z() - c.z());
  }
  return 0.0;
}

const Eigen::Vector3d* findPoint(const FeaturePoints& p, const char* name) {
  auto it = p.find(name);
  return it == p.end() ? nullptr : &it->second;
}

int nearestVertex(const MatX3d& V, const Eigen::Vector3d& q) {
  int best = 0;
  double bestD = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    double d = (V.row(i).transpose() - q).squaredNorm();
    if (d < bestD) {
      bestD = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

// An eyeball: its own connected component if the pupil point lies on one (rigid), otherwise
// the iris region of the single-surface face, blended out before the lids.
RotatingPart findEye(const MatX3d& V, const std::vector<int>& component,
                     const Eigen::Vector3d& pupil, const Fapu& fapu, const FeaturePoints& points,
                     bool left, std::vector<std::string>& notes) {
  RotatingPart eye;
  const char* side = left ? "left" : "right";
  const int nv = nearestVertex(V, pupil);
  if (component[static_cast<size_t>(nv)] != 0) {
    const int label = component[static_cast<size_t>(nv)];
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      if (component[static_cast<size_t>(i)] == label) {
        eye.vertices.push_back(static_cast<int>(i));
        eye.weights.push_back(1.0);
        lo = lo.cwiseMin(V.row(i).transpose());
        hi = hi.cwiseMax(V.row(i).transpose());
      }
    eye.pivot = 0.5 * (lo + hi);
    eye.separateMesh = true;
    notes.push_back(std::string(side) + " eye: separate mesh of " +
                    std::to_string(eye.vertices.size()) + " vertices, pivot at its centre");
    return eye;
  }
  // Single surface: eyeball radius ≈ half the eye's corner-to-corner width.
  const Eigen::Vector3d* outer = findPoint(points, left ? "3.7" : "3.12");
  const Eigen::Vector3d* inner = findPoint(points, left ? "3.11" : "3.8");
  const double radius = (outer && inner) ? 0.5 * (*outer - *inner).norm() : 1.2 * fapu.IRISD0;
  eye.pivot = pupil - Eigen::Vector3d(0, 0, radius);
  const double rOut = 0.5 * fapu.IRISD0, rIn = 0.35 * fapu.IRISD0;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d p = V.row(i);
    if (p.z() < eye.pivot.z()) continue;
    const double dxy = std::hypot(p.x() - pupil.x(), p.y() - pupil.y());
    if (dxy >= rOut || (p - eye.pivot).norm() > 1.5 * radius) continue;
    const double w = 1.0 - smoothstep((dxy - rIn) / (rOut - rIn));
    if (w <= 0) continue;
    eye.vertices.push_back(static_cast<int>(i));
    eye.weights.push_back(w);
  }
  notes.push_back(
      std::string(side) + " eye: part of the face surface; " + std::to_string(eye.vertices.size()) +
      " iris-region vertices rotate about a pivot " + std::to_string(radius) + " behind the pupil");
  return eye;
}

}  // namespace

Eigen::Matrix3d eyeRotation(double yaw, double pitch) {
  // +yaw about +y turns +z toward +x (face's left); +pitch about +x turns +z toward −y (down).
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d headRotation(double pitch, double yaw, double roll) {
  // +roll about +z turns +y toward −x: the top of the head tilts to the face's right.
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

FeaturePoints featurePointsFromFdp(const Fdp& fdp, const MatX3d& V) {
  FeaturePoints out;
  for (const FdpItem& item : fdp.items)
    if (item.controlVertex >= 0 && item.controlVertex < V.rows())
      out[item.name] = V.row(item.controlVertex).transpose();
  return out;
}

FaceRig buildFaceRig(const MatX3d& V, const MatX3i& F, const Fdp& fdp, const FeaturePoints& points,
                     const Fapu& fapu, const std::string& source, const RigOptions& options) {
  FaceRig rig;
  const int n = static_cast<int>(V.rows());
  if (n == 0) throw th::InputError(source, 0, "the mesh is empty");
  rig.neutral = V;
  rig.fapu = fapu;
  rig.basis = Eigen::MatrixXd::Zero(3 * static_cast<Eigen::Index>(n), kFapCount);
  rig.minValue.fill(-std::numeric_limits<double>::infinity());
  rig.maxValue.fill(std::numeric_limits<double>::infinity());
  for (const FapRange& r : fdp.ranges) {
    if (r.fap < 1 || r.fap > kFapCount || !(r.min <= 0 && r.max >= 0))
      throw th::InputError(source, 0,
                           "FDP range of motion for FAP " + std::to_string(r.fap) +
                               " is not valid (it must contain 0)",
                           "range[fap=" + std::to_string(r.fap) + "]");
    rig.minValue[static_cast<size_t>(r.fap - 1)] = r.min;
    rig.maxValue[static_cast<size_t>(r.fap - 1)] = r.max;
  }

  for (const FdpItem& item : fdp.items) {
    if (item.controlVertex < 0 || item.controlVertex >= n)
      throw th::InputError(
          source, 0, "control vertex " + std::to_string(item.controlVertex) + " outside the mesh",
          "fdp[name=" + item.name + "]");
    for (int v : item.indices)
      if (v < 0 || v >= n)
        throw th::InputError(source, 0, "zone vertex " + std::to_string(v) + " outside the mesh",
                             "fdp[name=" + item.name + "]/indices");
    // Group this item's influences by (corrected) FAP so their gains normalise together.
    std::map<int, std::vector<Influence>> byFap;
    for (Influence in : item.influences) {
      if (options.fixAliceOffByOne &&
          ((item.name == "8.7" && in.fap == 58) || (item.name == "8.8" && in.fap == 59))) {
        rig.notes.push_back("FDP " + item.name + ": influence on FAP " + std::to_string(in.fap) +
                            " moved to FAP " + std::to_string(in.fap - 1) +
                            " (known Alice off-by-one)");
        in.fap -= 1;
      }
      byFap[in.fap].push_back(in);
    }
    const Eigen::Vector3d c = V.row(item.controlVertex);
    std::vector<int> zone = item.indices;
    // The weight profile: the item's own per-vertex weights when it carries them (their value
    // at the control vertex is the profile's peak), else the raised cosine per influence.
    std::vector<double> profile = item.weights;
    if (!profile.empty() && profile.size() != zone.size())
      throw th::InputError(source, 0,
                           std::to_string(profile.size()) + " weights for " +
                               std::to_string(zone.size()) + " zone vertices",
                           "fdp[name=" + item.name + "]/weights");
    if (!std::binary_search(zone.begin(), zone.end(), item.controlVertex)) {
      const auto at = std::lower_bound(zone.begin(), zone.end(), item.controlVertex);
      if (!profile.empty()) profile.insert(profile.begin() + (at - zone.begin()), 0.0);
      zone.insert(at, item.controlVertex);
    }
    double controlProfile = 1.0;
    if (!profile.empty())
      controlProfile = profile[static_cast<size_t>(
          std::lower_bound(zone.begin(), zone.end(), item.controlVertex) - zone.begin())];
    for (auto& [fap, influences] : byFap) {
      const FapInfo& info = fapInfo(fap);
      if (info.kind == FapKind::HighLevel || info.kind == FapKind::EyeRotation ||
          info.kind == FapKind::HeadRotation) {
        rig.notes.push_back("FDP " + item.name + ": influence on FAP " + std::to_string(fap) +
                            " ignored (that FAP is not a zone deformation)");
        continue;
      }
      double coefSum = 0;
      for (const Influence& in : influences) coefSum += in.weight;
      double gain = 1.0;
      if (options.gain == GainMode::Standard) {
        if (coefSum == 0.0 || controlProfile <= 0.0) {
          rig.notes.push_back("FDP " + item.name + ": FAP " + std::to_string(fap) + " disabled (" +
                              (coefSum == 0.0 ? "influence weight 0" : "control vertex weight 0") +
                              ")");
          continue;
        }
        gain = 1.0 / (2.0 * coefSum * controlProfile);
      }
      const double unit = fapu.unitValue(info.unit);
      // Tongue roll lifts by lateral distance from the tongue's mid-line.
      double midX = c.x();
      if (const Eigen::Vector3d* t = findPoint(points, "6.1")) midX = t->x();
      for (const Influence& in : influences) {
        if (in.weight == 0.0) continue;
        double dmax = 0;
        for (int v : zone)
          dmax = std::max(dmax, influenceDistance(in.type, V.row(v).transpose(), c));
        for (size_t k = 0; k < zone.size(); ++k) {
          const int v = zone[k];
          const Eigen::Vector3d p = V.row(v);
          const double d = influenceDistance(in.type, p, c);
          // dmax == 0: every zone vertex sits at the control point's distance 0 → full weight.
          const double w = !profile.empty() ? 2.0 * in.weight * profile[k]
                           : dmax > 0 ? in.weight * (1.0 + std::cos(std::numbers::pi * d / dmax))
                                      : 2.0 * in.weight;
          if (w == 0.0) continue;
          Eigen::Vector3d dir = info.direction;
          if (info.kind == FapKind::Radial) {
            Eigen::Vector2d r(p.x() - c.x(), p.y() - c.y());
            const double len = r.norm();
            dir = len > 0 ? Eigen::Vector3d(r.x() / len, r.y() / len, 0) : Eigen::Vector3d::Zero();
          } else if (info.kind == FapKind::TongueRoll) {
            dir = Eigen::Vector3d(0, std::abs(p.x() - midX), 0);
          }
          rig.basis.block<3, 1>(3 * v, fap - 1) += (w * gain * unit) * dir;
        }
      }
      rig.active.set(static_cast<size_t>(fap - 1));
    }
  }

  // Eyes.
  int componentCount = 0;
  const std::vector<int> component = connectedComponents(n, F, &componentCount);
  const Eigen::Vector3d* l = findPoint(points, "3.5");
  const Eigen::Vector3d* r = findPoint(points, "3.6");
  if (l) {
    rig.leftEye = findEye(V, component, *l, fapu, points, true, rig.notes);
    rig.active.set(22);
    rig.active.set(24);
  }
  if (r) {
    rig.rightEye = findEye(V, component, *r, fapu, points, false, rig.notes);
    rig.active.set(23);
    rig.active.set(25);
  }
  // The eyeball thrust FAPs move a separate eyeball as a whole, when the FDP has no zone.
  for (auto [eye, fap] : {std::pair{&rig.leftEye, 27}, std::pair{&rig.rightEye, 28}}) {
    if (rig.active[static_cast<size_t>(fap - 1)] || !eye->separateMesh) continue;
    const double unit = fapu.unitValue(FapUnit::ES);
    for (int v : eye->vertices) rig.basis(3 * v + 2, fap - 1) += unit;
    rig.active.set(static_cast<size_t>(fap - 1));
  }

  // Head pivot (FP 7.1): given, or estimated at ear-lobe height on the mid-plane, a little
  // behind the lobes (the top of the spine lies behind the jaw joints).
  if (const Eigen::Vector3d* p71 = findPoint(points, "7.1")) {
    rig.headPivot = *p71;
  } else {
    const Eigen::Vector3d* e1 = findPoint(points, "10.5");
    const Eigen::Vector3d* e2 = findPoint(points, "10.6");
    if (!e1 || !e2)
      throw th::InputError(source, 0,
                           "FP 7.1 (head pivot) is missing and cannot be estimated without "
                           "the ear lobes 10.5 and 10.6",
                           "7.1");
    const Eigen::Vector3d mid = 0.5 * (*e1 + *e2);
    double midX = mid.x();
    if (l && r) midX = 0.5 * (l->x() + r->x());
    rig.headPivot = Eigen::Vector3d(midX, mid.y(), mid.z() - 0.15 * fapu.ES0);
    rig.notes.push_back("FP 7.1 estimated from the ear lobes 10.5/10.6");
  }
  const double yLow = V.col(1).minCoeff();
  rig.headWeight.resize(n);
  const double span = rig.headPivot.y() - yLow;
  for (int i = 0; i < n; ++i)
    rig.headWeight(i) = span > 0 ? smoothstep((V(i, 1) - yLow) / span) : 1.0;
  rig.active.set(47);
  rig.active.set(48);
  rig.active.set(49);
  return rig;
}

FrameTransforms FaceRig::transforms(const std::array<double, kFapCount>& v) const {
  FrameTransforms t;
  const double au = fapu.unitValue(FapUnit::AU);
  const double es = fapu.unitValue(FapUnit::ES);
  auto rigid = [](const Eigen::Matrix3d& R, const Eigen::Vector3d& c, Eigen::Matrix3d& outR,
                  Eigen::Vector3d& outT) {
    outR = R;
    outT = c - R * c;  // p ↦ c + R(p − c)
  };
  // Eye pivots follow the thrust FAPs 27/28 (+z, ES units).
  const Eigen::Vector3d lc = leftEye.pivot + Eigen::Vector3d(0, 0, v[26] * es);
  const Eigen::Vector3d rc = rightEye.pivot + Eigen::Vector3d(0, 0, v[27] * es);
  rigid(eyeRotation(v[22] * au, v[24] * au), lc, t.leftEyeR, t.leftEyeT);
  rigid(eyeRotation(v[23] * au, v[25] * au), rc, t.rightEyeR, t.rightEyeT);
  rigid(headRotation(v[47] * au, v[48] * au, v[49] * au), headPivot, t.headR, t.headT);
  return t;
}

void FaceRig::deformLinear(const std::array<double, kFapCount>& values, MatX3d& out) const {
  Eigen::Map<const Eigen::Matrix<double, kFapCount, 1>> x(values.data());
  Eigen::VectorXd d = basis * x;
  out = neutral;
  out += Eigen::Map<const MatX3d>(d.data(), neutral.rows(), 3);
}

std::array<double, kFapCount> FaceRig::limited(const std::array<double, kFapCount>& values) const {
  std::array<double, kFapCount> out;
  for (size_t n = 0; n < out.size(); ++n) out[n] = std::clamp(values[n], minValue[n], maxValue[n]);
  return out;
}

void FaceRig::deform(const std::array<double, kFapCount>& raw, MatX3d& out) const {
  const std::array<double, kFapCount> values = limited(raw);
  deformLinear(values, out);
  const FrameTransforms t = transforms(values);
  auto blend = [&](int i, double w, const Eigen::Matrix3d& R, const Eigen::Vector3d& T) {
    const Eigen::Vector3d p = out.row(i);
    out.row(i) = (p + w * (R * p + T - p)).transpose();
  };
  for (size_t k = 0; k < leftEye.vertices.size(); ++k)
    blend(leftEye.vertices[k], leftEye.weights[k], t.leftEyeR, t.leftEyeT);
  for (size_t k = 0; k < rightEye.vertices.size(); ++k)
    blend(rightEye.vertices[k], rightEye.weights[k], t.rightEyeR, t.rightEyeT);
  for (int i = 0; i < out.rows(); ++i) blend(i, headWeight(i), t.headR, t.headT);
}

}  // namespace faps
