// The head sculpt: smooth unions of ellipsoids, capsules and tubes for cranium, brow, cheeks,
// jaw, chin, nose, lips and ears, then subtractions for the eye sockets, the mouth slit with
// its cavity, and the nostrils. Every number is a hand-placed control in cm.
#include "head_sculpt.h"

#include <cmath>

#include "sdf.h"

namespace content {
namespace {

const HeadShape kShape{};

double sq(double v) {
  return v * v;
}
double smooth01(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Lens (almond) in the eye's (u, v) plane: upper arc through (±w, 0) and (0, up), lower arc
// through (±w, 0) and (0, −down). Negative inside.
double almond(double u, double v, double w, double up, double down) {
  const double rUp = (w * w + up * up) / (2 * up);
  const double rDown = (w * w + down * down) / (2 * down);
  const double dUp = std::hypot(u, v - (up - rUp)) - rUp;  // disc whose top is the upper lid
  const double dDown = std::hypot(u, v + (down - rDown)) - rDown;
  return std::max(dUp, dDown);
}

// An elliptical tube along x at height yc, bending back as z = zc − bend·x², tapering to
// the ends at |x| = halfWidth.
double lipTube(const Vec3& p, double yc, double zc, double ry, double rz, double halfWidth) {
  const double x = std::abs(p.x());
  const double s = std::sqrt(std::max(0.0, 1.0 - sq(std::min(x, halfWidth) / halfWidth)));
  const double t = 0.3 + 0.7 * s;
  const double zCurve = zc - 0.17 * x * x;
  const double a = ry * t, b = rz * t;
  const double qy = p.y() - yc, qz = p.z() - zCurve;
  const double k = std::hypot(qy / a, qz / b);
  const double d2 = (k - 1.0) * std::min(a, b);
  return sint(d2, x - halfWidth - 0.2, 0.25);
}

// Lips: thick enough that the slit cuts flat faces that nearly meet (lips touching).
double upperLip(const Vec3& p) {
  return lipTube(p, -4.05, 9.38, 0.55, 0.5, 2.45);
}
double lowerLip(const Vec3& p) {
  return lipTube(p, -5.0, 9.22, 0.6, 0.52, 2.4);
}

// Mirror to the face's left for the paired features.
Vec3 left(const Vec3& p) {
  return {std::abs(p.x()), p.y(), p.z()};
}

// Ear frame: outward, slightly forward-facing plate behind the jaw joint.
struct EarFrame {
  Vec3 centre{6.7, 1.2, -1.3};
  Vec3 n = Vec3(0.93, 0.0, 0.37).normalized();   // out of the ear's front face
  Vec3 u = Vec3(0.0, 0.985, 0.17).normalized();  // up, leaning back a little (top further back... )
  Vec3 w() const { return n.cross(u).normalized(); }  // forward
};

double earSdf(const Vec3& pl) {
  static const EarFrame e;
  const Vec3 q = pl - e.centre;
  const Vec3 w = e.w();
  const double a = q.dot(e.n), b = q.dot(e.u), c = q.dot(w);
  // Outline: an egg, wider at the top.
  const double halfH = 3.0, halfW = (b > 0 ? 1.75 : 1.35);
  const double outline = (std::hypot(b / halfH, c / halfW) - 1.0) * std::min(halfH, halfW);
  // Plate: from inside the head out to the rim's base.
  const double plate = std::max(outline, std::max(a - 0.45, -a - 1.2));
  // Helix: a rolled rim along the outline, in front of the plate.
  const double ringIn = std::abs(outline + 0.3) - 0.0;
  const double helix = std::hypot(ringIn, a - 0.55) - 0.3;
  // Lobe: soft and thicker at the bottom.
  const double lobe = ellipsoid(Vec3(a, b, c), Vec3(0.25, -2.35, -0.1), Vec3(0.38, 0.75, 0.8));
  double ear = smin(smin(plate, helix, 0.2), lobe, 0.3);
  // Concha (the bowl) and scapha (the groove under the helix).
  const double concha = ellipsoid(Vec3(a, b, c), Vec3(0.95, -0.35, 0.25), Vec3(0.7, 1.1, 0.75));
  const double scapha = ellipsoid(Vec3(a, b, c), Vec3(0.9, 1.0, -0.35), Vec3(0.45, 1.4, 0.7));
  ear = ssub(ear, concha, 0.15);
  ear = ssub(ear, scapha, 0.15);
  // Tragus: a small flap in front of the concha.
  const double tragus = ellipsoid(Vec3(a, b, c), Vec3(0.5, -0.6, 1.15), Vec3(0.42, 0.5, 0.38));
  ear = smin(ear, tragus, 0.15);
  // Keep the ear out of the head's inside: only the part beyond the skull's surface matters.
  return ear;
}

// Smooth union with a part only when its bounding sphere could reach within k of d: the part's
// distance is at least the sphere bound, and smin(d, b, k) = d once b ≥ d + k. Pure speed.
template <class PartFn>
double unionNear(double d, const Vec3& p, const Vec3& centre, double radius, double k, PartFn part,
                 double kOverride = 0) {
  if (kOverride > 0) k = kOverride;
  if ((p - centre).norm() - radius > d + k) return d;
  return smin(d, part(), k);
}

double craniumAndFace(const Vec3& p, bool withEars = true) {
  const Vec3 pl = left(p);
  // Cranium: the main ellipsoid and a broader parietal vault.
  double d = ellipsoid(p, Vec3(0, 4.0, -0.8), Vec3(7.2, 8.5, 9.4));
  d = smin(d, ellipsoid(p, Vec3(0, 6.6, -1.6), Vec3(7.05, 5.7, 8.1)), 1.0);
  // Flatten the sides a little at the temples (the skull is narrower in front of the ears).
  if ((pl - Vec3(8.6, 4.6, 5.4)).norm() < 4.5)
    d = ssub(d, ellipsoid(pl, Vec3(8.6, 4.6, 5.4), Vec3(1.9, 3.2, 3.0)), 1.2);
  // Brow ridge.
  d = unionNear(d, pl, Vec3(2.2, 5.0, 7.9), 3.2, 1.4, [&] {
    return roundCone(pl, Vec3(0.0, 5.0, 8.4), Vec3(4.0, 5.05, 7.25), 0.5, 0.3);
  });
  // Mid-face (maxilla) and mandible.
  d = smin(d, ellipsoid(p, Vec3(0, -1.9, 3.6), Vec3(4.9, 5.6, 5.7)), 2.0);
  d = smin(d, ellipsoid(p, Vec3(0, -5.6, 1.6), Vec3(5.1, 3.0, 6.3)), 1.8);
  // Fill between lower lip and chin, and the soft cheek over the teeth (no hollows).
  d = smin(d, ellipsoid(p, Vec3(0, -6.2, 6.4), Vec3(2.6, 2.0, 2.3)), 1.0);
  d = unionNear(d, pl, Vec3(3.9, -3.4, 4.6), 3.4, 1.5,
                [&] { return ellipsoid(pl, Vec3(3.9, -3.4, 4.6), Vec3(2.0, 2.8, 3.0)); });
  // Cheek bones and cheeks.
  d = unionNear(d, pl, Vec3(4.0, 0.0, 6.0), 4.5, 1.2, [&] {
    return smin(ellipsoid(pl, Vec3(4.4, 1.2, 5.5), Vec3(1.8, 1.25, 2.1)),
                ellipsoid(pl, Vec3(3.2, -1.6, 5.9), Vec3(2.2, 2.3, 2.3)), 1.4);
  });
  // Chin.
  d = unionNear(d, p, Vec3(0, -7.5, 7.7), 2.4, 1.0,
                [&] { return ellipsoid(p, Vec3(0, -7.5, 7.75), Vec3(2.0, 1.45, 1.5)); });
  // Nose: bridge, tip, wings, columella.
  d = unionNear(d, p, Vec3(0, 0.6, 9.6), 4.2, 0.55, [&] {
    double nose = roundCone(p, Vec3(0, 3.4, 8.35), Vec3(0, -0.5, 10.25), 0.5, 0.6);
    nose = smin(nose, sphere(p, kShape.noseTip, kShape.noseTipRadius), 0.45);
    nose = smin(nose, ellipsoid(pl, Vec3(1.0, -1.6, 9.35), Vec3(0.5, 0.45, 0.65)), 0.5);
    nose = smin(nose, ellipsoid(p, Vec3(0, -1.75, 9.9), Vec3(0.3, 0.55, 0.55)), 0.2);
    return nose;
  });
  // Lips.
  d = unionNear(
      d, p, Vec3(0, -4.5, 9.0), 3.4, 0.35, [&] { return std::min(upperLip(p), lowerLip(p)); }, 0.5);
  // Eyelids: a shell around each eyeball.
  const Vec3& ec = kShape.eyeCentre;
  d = unionNear(d, pl, Vec3(3.2, 3.0, 5.5), 2.7, 1.0,
                [&] { return ellipsoid(pl, Vec3(3.2, 3.0, 5.5), Vec3(2.6, 2.2, 2.6)); });
  d = unionNear(d, pl, ec, 1.7, 0.45,
                [&] { return ellipsoid(pl, ec + Vec3(0, 0.05, 0.0), Vec3(1.5, 1.5, 1.48)); });
  // Ears.
  if (withEars) d = unionNear(d, pl, Vec3(6.9, 1.1, -1.1), 3.7, 0.35, [&] { return earSdf(pl); });
  return d;
}

double mouthCarve(const Vec3& p) {
  const double slit = std::max({std::abs(p.y() - kShape.mouthY) - kShape.slitHalfGap,
                                std::abs(p.x()) - kShape.mouthHalfWidth, 8.3 - p.z()});
  const double cavity = roundBox(p, Vec3(0, -4.65, 6.7), Vec3(2.0, 0.9, 1.85), 0.4);
  return std::min(slit, cavity);
}

double socketCarve(const Vec3& p) {
  const Vec3 pl = left(p);
  const Vec3& ec = kShape.eyeCentre;
  const double ball = sphere(pl, ec, kShape.eyeRadius + kShape.socketGap);
  // Canthal tilt: the outer corner sits a little higher.
  const double u = pl.x() - ec.x(), v = pl.y() - ec.y() - 0.06 * u;
  const double aperture =
      std::max(almond(u, v, kShape.apertureHalfWidth, kShape.apertureUp, kShape.apertureDown),
               ec.z() + 0.3 - pl.z());
  return std::min(ball, aperture);
}

double nostrilCarve(const Vec3& p) {
  return ellipsoid(left(p), Vec3(0.55, -2.05, 9.72), Vec3(0.27, 0.3, 0.48));
}

double neck(const Vec3& p) {
  const double rx = 4.6, rz = 5.0, zc = -1.8;
  const double k = std::hypot(p.x() / rx, (p.z() - zc) / rz);
  const double tube = (k - 1.0) * std::min(rx, rz);
  return sint(std::max(tube, p.y() + 2.0), kShape.neckBottomY - p.y(), 1.2);
}

}  // namespace

const HeadShape& headShape() {
  return kShape;
}
double earDistance(const Vec3& p) {
  return earSdf(left(p));
}
double headWithoutEarsDistance(const Vec3& p) {
  return craniumAndFace(p, false);
}
double lipDistance(const Vec3& p) {
  return std::min(upperLip(p), lowerLip(p));
}

double skinSdf(const Vec3& p) {
  double d = craniumAndFace(p);
  if (p.y() < -1.0) d = smin(d, neck(p), 2.4);
  // Carve only near the carved features (ssub(d, c, k) = d once c ≥ −d + k).
  if ((p - Vec3(0, -4.6, 7.8)).norm() - 3.6 < -d + 0.06) d = ssub(d, mouthCarve(p), 0.06);
  if ((left(p) - kShape.eyeCentre).norm() - 2.2 < -d + 0.08) d = ssub(d, socketCarve(p), 0.08);
  if ((left(p) - Vec3(0.55, -2.05, 9.72)).norm() - 0.6 < -d + 0.08)
    d = ssub(d, nostrilCarve(p), 0.08);
  return d;
}

namespace {
// A band of teeth along the dental arch z = front − 0.22·x², between y0 and y1.
double teethArch(const Vec3& p, double front, double y0, double y1, double halfWidth) {
  const double x = std::abs(p.x());
  const double zc = front - 0.2 - 0.22 * x * x;
  const double band =
      std::max({std::abs(p.z() - zc) - 0.2, std::abs(p.y() - 0.5 * (y0 + y1)) - 0.5 * (y1 - y0),
                x - halfWidth});
  return band - 0.04;  // slightly rounded
}
}  // namespace

// The rows nearly meet (closed mouth) with 0.04 cm between the upper row's bottom surface and
// the lower row's top surface.
double upperTeethSdf(const Vec3& p) {
  return teethArch(p, 8.35, -4.5, -3.95, 1.75);
}
double lowerTeethSdf(const Vec3& p) {
  return teethArch(p, 8.18, -5.25, -4.62, 1.65);
}
double tongueSdf(const Vec3& p) {
  return ellipsoid(p, Vec3(0, -5.0, 6.3), Vec3(1.4, 0.38, 1.15));
}

SkinRegion skinRegion(const Vec3& p) {
  if (mouthCarve(p) < 0.12 && p.z() < 8.45) return SkinRegion::MouthInterior;
  if (nostrilCarve(p) < 0.1 && p.y() > -2.2) return SkinRegion::NostrilInterior;
  const Vec3& ec = kShape.eyeCentre;
  if (left(p).z() < ec.z() + 0.95 &&
      (left(p) - ec).norm() < kShape.eyeRadius + kShape.socketGap + 0.12)
    return SkinRegion::SocketInterior;
  return SkinRegion::Skin;
}

Eigen::Vector3d skinColour(const Vec3& p) {
  const Vec3 pl = left(p);
  Eigen::Vector3d skin(0.80, 0.60, 0.50);
  // Lips: inside the lip tubes' neighbourhood, in front.
  const double lips = std::min(upperLip(p), lowerLip(p));
  const double lipW = 1.0 - smooth01((lips + 0.02) / 0.08);
  const Eigen::Vector3d lip(0.70, 0.38, 0.38);
  Eigen::Vector3d c = skin + lipW * (lip - skin);
  // Cheeks slightly warmer.
  const double cheek = 1.0 - smooth01(((pl - Vec3(3.6, -1.2, 7.8)).norm() - 0.5) / 2.0);
  c += 0.05 * cheek * Eigen::Vector3d(0.3, -0.25, -0.2);
  // Eyebrows: an arched band above each eye.
  {
    const double u = pl.x() - 3.2;
    const double archY = 4.95 + 0.35 * std::exp(-sq((u - 0.2) / 1.4)) - 0.05 * u;
    const double band = std::abs(p.y() - archY) - (0.28 - 0.07 * std::max(0.0, u) / 2.0);
    const double along = std::abs(u + 0.1) - 2.05;
    const double bw = (1.0 - smooth01(band / 0.1)) * (1.0 - smooth01(along / 0.3)) * (p.z() > 5.5);
    const Eigen::Vector3d brow(0.24, 0.16, 0.11);
    c += bw * (brow - c);
  }
  // Hair: a short-cropped cap above a hairline that runs round the head — forehead (y 8),
  // above the ears (y 4.5), down to the nape (y −1): y = 4.25 + 4.5 cos θ − 0.75 cos 2θ with θ
  // the angle from the front around the vertical axis.
  {
    const double theta = std::atan2(std::abs(p.x()), p.z() + 0.5);
    const double hairlineY = 4.25 + 4.5 * std::cos(theta) - 0.75 * std::cos(2 * theta);
    double hair = smooth01((p.y() - hairlineY) / 0.5 + 0.5);
    if (hair > 0 && earSdf(pl) < 0.05 && craniumAndFace(p, false) > 0.02)
      hair = 0.0;  // not on the ears
    const Eigen::Vector3d hairC(0.17, 0.11, 0.07);
    c += hair * (hairC - c);
  }
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

double targetEdgeLength(const Vec3& p) {
  const Vec3 pl = left(p);
  auto region = [](double dist, double fine, double falloff) {
    return fine + (0.85 - fine) * smooth01(dist / falloff);
  };
  double len = 0.85;
  // The rounded rim of the neck cut curves tightly.
  len = std::min(len, region(p.y() - kShape.neckBottomY - 0.8, 0.4, 0.8));
  // Face front.
  if (p.z() > 3.0 && p.y() > -10.5 && p.y() < 7.5) len = std::min(len, 0.42);
  len = std::min(len, region((pl - kShape.eyeCentre).norm() - 1.8, 0.16, 1.2));
  len = std::min(len, region(ellipsoid(p, Vec3(0, -4.6, 9.0), Vec3(2.9, 1.4, 1.4)), 0.15, 1.0));
  len = std::min(len, region(ellipsoid(p, Vec3(0, -4.6, 6.8), Vec3(2.4, 1.1, 2.0)), 0.3, 0.3));
  len = std::min(len, region(ellipsoid(p, Vec3(0, -1.2, 9.9), Vec3(1.9, 1.3, 1.3)), 0.2, 1.0));
  len = std::min(len, region(capsule(p, Vec3(0, 3.4, 8.4), Vec3(0, -0.5, 10.2), 0.6), 0.3, 0.8));
  len = std::min(len, region(ellipsoid(pl, Vec3(7.0, 1.1, -1.1), Vec3(1.3, 3.4, 2.2)), 0.2, 0.8));
  return len;
}

}  // namespace content
