#include "feature_points.h"

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "head_sculpt.h"
#include "mesher.h"

namespace content {
namespace {

struct Placer {
  const th::Mesh& mesh;
  const std::vector<int>& part;

  Vec3 at(int v) const { return mesh.V.row(v).transpose(); }

  int best(int partId, const std::function<bool(const Vec3&)>& keep,
           const std::function<double(const Vec3&)>& score, const std::string& name) const {
    int bestV = -1;
    double bestS = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < mesh.vertexCount(); ++i) {
      if (part[static_cast<size_t>(i)] != partId) continue;
      const Vec3 p = at(i);
      if (!keep(p)) continue;
      const double s = score(p);
      if (s > bestS) {
        bestS = s;
        bestV = i;
      }
    }
    if (bestV < 0)
      throw std::runtime_error("feature point " + name +
                               ": no vertex satisfies its placement rule");
    return bestV;
  }
  int nearest(int partId, const Vec3& q, const std::string& name) const {
    return best(
        partId, [](const Vec3&) { return true; },
        [&](const Vec3& p) { return -(p - q).squaredNorm(); }, name);
  }
  // The skin vertex nearest to where a ray from the front at (x, y) meets the skin.
  int front(double x, double y, const std::string& name) const {
    Vec3 p(x, y, 13.0);
    for (int it = 0; it < 400; ++it) {
      const double d = skinSdf(p);
      if (d < 1e-4) break;
      p.z() -= std::max(d, 1e-3);
    }
    return nearest(kSkin, p, name);
  }
  int onSkin(const Vec3& q, const std::string& name) const {
    Vec3 p = q;
    projectToSurface([](const Vec3& r) { return skinSdf(r); }, p, 20);
    return nearest(kSkin, p, name);
  }
};

}  // namespace

PlacedPoints placeFeaturePoints(const th::Mesh& mesh, const std::vector<int>& partOfVertex) {
  const HeadShape& s = headShape();
  const Placer P{mesh, partOfVertex};
  PlacedPoints out;
  auto put = [&](const std::string& name, int v) { out.vertex[name] = v; };
  const double my = s.mouthY;
  const double band = s.slitHalfGap + 0.05;  // the slit faces of the lips
  // Per side: sign +1 for the face's left (x > 0), −1 for its right.
  struct Side {
    double sg;
    const char *upperLid, *lowerLid, *pupil, *outerCorner, *innerCorner, *lowerOuterLid,
        *upperOuterLid;
    const char *upperInner, *upperOuter, *lowerInner, *lowerOuter;  // 3.92–3.99 contour points
    const char *browInner, *browTop, *browOuter, *cheek, *cheekBone, *nostril, *noseBase,
        *noseBoneUp, *noseBoneLow;
    const char *innerCorner2, *innerUpper, *innerLower, *outerCorner8, *outerUpper, *outerLower,
        *cupid;
    const char *chinCorner, *jawCorner, *earTop, *earBack, *lobe, *lobeContact, *earContact,
        *hairEnd;
    int eye;
  };
  const Side sides[2] = {
      {+1,     "3.1",  "3.3",  "3.5",  "3.7",  "3.11", "3.9",   "3.13", "3.96", "3.97",
       "3.98", "3.99", "4.1",  "4.3",  "4.5",  "5.1",  "5.3",   "9.1",  "9.5",  "9.7",
       "9.13", "2.4",  "2.6",  "2.8",  "8.3",  "8.5",  "8.7",   "8.10", "2.11", "2.13",
       "10.1", "10.3", "10.5", "10.7", "10.9", "11.3", kLeftEye},
      {-1,     "3.2",  "3.4",  "3.6",  "3.12",  "3.8",  "3.10",   "3.14", "3.93", "3.92",
       "3.95", "3.94", "4.2",  "4.4",  "4.6",   "5.2",  "5.4",    "9.2",  "9.4",  "9.6",
       "9.14", "2.5",  "2.7",  "2.9",  "8.4",   "8.6",  "8.8",    "8.9",  "2.12", "2.14",
       "10.2", "10.4", "10.6", "10.8", "10.10", "11.2", kRightEye},
  };
  const Vec3 ec0 = s.eyeCentre;
  for (const Side& d : sides) {
    const double g = d.sg;
    const Vec3 ec(g * ec0.x(), ec0.y(), ec0.z());
    auto tiltY = [&](double x) { return ec.y() + 0.06 * g * (x - ec.x()); };
    // Lid margins at a given x: the lowest upper-lid / highest lower-lid skin vertex in front.
    auto upperMargin = [&](double x, const char* name) {
      return P.best(
          kSkin,
          [&](const Vec3& p) {
            return std::abs(p.x() - x) < 0.12 && p.y() > tiltY(p.x()) && p.z() > ec.z() + 0.45 &&
                   p.y() < ec.y() + 1.2;
          },
          [&](const Vec3& p) { return -p.y(); }, name);
    };
    auto lowerMargin = [&](double x, const char* name) {
      return P.best(
          kSkin,
          [&](const Vec3& p) {
            return std::abs(p.x() - x) < 0.12 && p.y() < tiltY(p.x()) && p.z() > ec.z() + 0.45 &&
                   p.y() > ec.y() - 1.2;
          },
          [&](const Vec3& p) { return p.y(); }, name);
    };
    put(d.upperLid, upperMargin(ec.x(), d.upperLid));
    put(d.lowerLid, lowerMargin(ec.x(), d.lowerLid));
    // The eyeball's front pole is vertex 0 of its part: the pupil.
    put(d.pupil,
        P.best(
            d.eye, [](const Vec3&) { return true; }, [](const Vec3& p) { return p.z(); }, d.pupil));
    const double aw = s.apertureHalfWidth;
    put(d.outerCorner,
        P.onSkin(Vec3(ec.x() + g * (aw - 0.05), tiltY(ec.x() + g * aw), ec.z() + 0.75),
                 d.outerCorner));
    put(d.innerCorner,
        P.onSkin(Vec3(ec.x() - g * (aw - 0.05), tiltY(ec.x() - g * aw), ec.z() + 0.75),
                 d.innerCorner));
    put(d.upperInner, upperMargin(ec.x() - g * 0.5 * aw, d.upperInner));
    put(d.upperOuter, upperMargin(ec.x() + g * 0.5 * aw, d.upperOuter));
    put(d.lowerInner, lowerMargin(ec.x() - g * 0.5 * aw, d.lowerInner));
    put(d.lowerOuter, lowerMargin(ec.x() + g * 0.5 * aw, d.lowerOuter));
    put(d.upperOuterLid, P.front(ec.x(), ec.y() + 1.05, d.upperOuterLid));
    put(d.lowerOuterLid, P.front(ec.x(), ec.y() - 0.95, d.lowerOuterLid));
    // Brows follow the painted arch (head_sculpt.cpp skinColour).
    put(d.browInner, P.front(g * 1.4, 5.05, d.browInner));
    put(d.browTop, P.front(g * 3.3, 5.3, d.browTop));
    put(d.browOuter, P.front(g * 4.9, 4.95, d.browOuter));
    put(d.cheek, P.front(g * 4.2, -2.6, d.cheek));
    put(d.cheekBone, P.front(g * 3.9, 0.1, d.cheekBone));
    put(d.nostril, P.onSkin(Vec3(g * 1.55, -1.65, 9.35), d.nostril));
    put(d.noseBase, P.onSkin(Vec3(g * 0.85, -2.15, 9.6), d.noseBase));
    put(d.noseBoneUp, P.front(g * 0.7, 3.0, d.noseBoneUp));
    put(d.noseBoneLow, P.front(g * 0.72, 1.4, d.noseBoneLow));
    // Inner lip contour: the lip margins at the slit; corners where the slit ends.
    const double cornerX = s.mouthHalfWidth;
    put(d.innerCorner2, P.best(
                            kSkin,
                            [&](const Vec3& p) {
                              return std::abs(p.y() - my) < 0.13 && p.z() > 8.3 && g * p.x() > 0;
                            },
                            [&](const Vec3& p) { return g * p.x(); }, d.innerCorner2));
    auto slitFace = [&](double x, bool upper, const char* name) {
      return P.best(
          kSkin,
          [&](const Vec3& p) {
            return std::abs(p.x() - x) < 0.15 &&
                   (upper ? (p.y() > my && p.y() < my + band) : (p.y() < my && p.y() > my - band));
          },
          [](const Vec3& p) { return p.z(); }, name);
    };
    put(d.innerUpper, slitFace(g * 0.5 * cornerX, true, d.innerUpper));
    put(d.innerLower, slitFace(g * 0.5 * cornerX, false, d.innerLower));
    put(d.outerCorner8, P.front(g * (cornerX + 0.2), my, d.outerCorner8));
    put(d.outerUpper, P.front(g * 1.2, -3.68, d.outerUpper));
    put(d.outerLower, P.front(g * 1.2, -5.4, d.outerLower));
    put(d.cupid, P.front(g * 0.45, -3.55, d.cupid));
    put(d.chinCorner, P.onSkin(Vec3(g * 2.1, -8.3, 7.2), d.chinCorner));
    put(d.jawCorner, P.onSkin(Vec3(g * 6.0, -6.8, 0.3), d.jawCorner));
    // Ears: extremes of the ear sculpt's vertices.
    auto onEar = [&](const Vec3& p) { return g * p.x() > 5.5 && earDistance(p) < 0.03; };
    put(d.earTop, P.best(
                      kSkin, onEar, [](const Vec3& p) { return p.y(); }, d.earTop));
    put(d.earBack, P.best(
                       kSkin, onEar, [](const Vec3& p) { return -p.z(); }, d.earBack));
    put(d.lobe, P.best(
                    kSkin, onEar, [](const Vec3& p) { return -p.y(); }, d.lobe));
    put(d.lobeContact, P.onSkin(Vec3(g * 6.75, -1.0, 0.2), d.lobeContact));
    put(d.earContact, P.onSkin(Vec3(g * 6.95, 3.4, 0.0), d.earContact));
    put(d.hairEnd, P.front(g * 3.4, 7.78, d.hairEnd));
  }
  // Mid-line points.
  auto mid = [](const Vec3& p) { return std::abs(p.x()) < 0.2; };
  put("2.1", P.best(
                 kSkin, [&](const Vec3& p) { return mid(p) && p.z() > 4.0 && p.y() < -6.0; },
                 [](const Vec3& p) {
                   return (p - Vec3(0, -6.0, 5.0)).dot(Vec3(0, -1, 0.75).normalized());
                 },
                 "2.1"));
  put("2.10", P.best(
                  kSkin, [&](const Vec3& p) { return mid(p) && p.y() < -6.4 && p.y() > -8.6; },
                  [](const Vec3& p) { return p.z(); }, "2.10"));
  auto slitMid = [&](bool upper, const char* name) {
    return P.best(
        kSkin,
        [&](const Vec3& p) {
          return mid(p) &&
                 (upper ? (p.y() > my && p.y() < my + band) : (p.y() < my && p.y() > my - band));
        },
        [](const Vec3& p) { return p.z(); }, name);
  };
  put("2.2", slitMid(true, "2.2"));
  put("2.3", slitMid(false, "2.3"));
  put("8.1", P.front(0.0, -3.62, "8.1"));
  put("8.2", P.front(0.0, -5.5, "8.2"));
  put("9.3", P.best(
                 kSkin, [&](const Vec3& p) { return mid(p); }, [](const Vec3& p) { return p.z(); },
                 "9.3"));
  put("9.12", P.front(0.0, 1.6, "9.12"));
  {  // Subnasale: scanning the mid-line from the lip upwards, the last hit on the philtrum
     // before the rays start to meet the nose (the largest forward jump of the profile).
    auto hitZ = [](double y) {
      Vec3 p(0, y, 13.0);
      for (int it = 0; it < 400 && skinSdf(p) > 1e-4; ++it) p.z() -= std::max(skinSdf(p), 1e-3);
      return p.z();
    };
    double bestY = -2.3, bestJump = -1e9, prev = hitZ(-3.3);
    for (double y = -3.29; y <= -1.5; y += 0.01) {
      const double z = hitZ(y);
      if (z - prev > bestJump) {
        bestJump = z - prev;
        bestY = y - 0.01;
      }
      prev = z;
    }
    put("9.15", P.front(0.0, bestY, "9.15"));
  }
  auto teeth = [&](int partId, bool top, const char* name) {
    double zMax = -1e9;
    for (int i = 0; i < mesh.vertexCount(); ++i)
      if (partOfVertex[static_cast<size_t>(i)] == partId) zMax = std::max(zMax, mesh.V(i, 2));
    return P.best(
        partId, [&](const Vec3& p) { return std::abs(p.x()) < 0.25 && p.z() > zMax - 0.2; },
        [&](const Vec3& p) { return top ? p.y() : -p.y(); }, name);
  };
  put("9.8", teeth(kUpperTeeth, true, "9.8"));
  put("9.10", teeth(kUpperTeeth, false, "9.10"));
  put("9.11", teeth(kLowerTeeth, true, "9.11"));
  put("9.9", teeth(kLowerTeeth, false, "9.9"));
  put("6.1", P.best(
                 kTongue, [&](const Vec3& p) { return std::abs(p.x()) < 0.3; },
                 [](const Vec3& p) { return p.z(); }, "6.1"));
  put("6.2", P.best(
                 kTongue, [&](const Vec3& p) { return std::abs(p.x()) < 0.2; },
                 [](const Vec3& p) { return p.y() - 0.3 * std::abs(p.z() - 6.3); }, "6.2"));
  put("6.3",
      P.best(
          kTongue, [](const Vec3&) { return true; }, [](const Vec3& p) { return p.x(); }, "6.3"));
  put("6.4",
      P.best(
          kTongue, [](const Vec3&) { return true; }, [](const Vec3& p) { return -p.x(); }, "6.4"));
  put("7.1", P.best(
                 kSpineMarker, [](const Vec3&) { return true; },
                 [](const Vec3& p) { return p.y(); }, "7.1"));
  put("11.1", P.front(0.0, 8.1, "11.1"));
  put("11.4", P.best(
                  kSkin, [&](const Vec3& p) { return mid(p); }, [](const Vec3& p) { return p.y(); },
                  "11.4"));
  put("11.6", P.best(
                  kSkin, [&](const Vec3& p) { return mid(p) && p.y() > 0; },
                  [](const Vec3& p) { return -p.z(); }, "11.6"));
  out.absent["11.5"] =
      "hair thickness above 11.4: the generic head has painted, not modelled, hair";
  return out;
}

}  // namespace content
