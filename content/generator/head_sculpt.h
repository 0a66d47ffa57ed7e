#pragma once
// The project's own generic head as a signed-distance sculpt (hand-placed anatomical controls,
// no external mesh). Units: centimetres; frame: MPEG-4 neutral face (+y up, +z out of the face,
// +x the face's own left), origin near the centre of the head at eye height − 3 cm. Chin to
// crown ≈ 21 cm, neck cut at y = −16. Neutral per ISO/IEC 14496-2 C.2 (reference mpeg4-fa.md
// §0): gaze +z, lids tangent to the iris, lips touching at a 2 mm slit, teeth closed.
//
// Parts (each extracted to its own closed surface): skin (head + neck, with eye sockets, mouth
// slit and oral cavity, nostrils, ears), two eyeballs (spheres, built separately), upper teeth,
// lower teeth, tongue.
#include <Eigen/Core>

namespace content {

using Vec3 = Eigen::Vector3d;

// The anatomical controls that feature-point placement also needs.
struct HeadShape {
  // Left eye (the right one mirrors x).
  Vec3 eyeCentre{3.2, 3.0, 7.05};
  double eyeRadius = 1.2;
  double socketGap = 0.1;  // eyeball to socket wall
  double apertureHalfWidth = 1.45;
  double apertureUp = 0.6;     // lid margin above the pupil (tangent to the iris)
  double apertureDown = 0.52;  // below
  double irisRadius = 0.56;    // = (apertureUp + apertureDown) / 2: lids tangent to the iris
  // Mouth.
  double mouthY = -4.5;  // lip line (horizontal)
  double slitHalfGap = 0.1;
  double mouthHalfWidth = 2.35;  // inner lip corners
  double lipFrontZ = 9.6;        // slit front at x = 0
  // Nose.
  Vec3 noseTip{0, -1.1, 10.35};  // centre of the tip sphere
  double noseTipRadius = 0.85;
  Vec3 subnasale{0, -2.3, 9.45};
  // Neck cut and spine.
  double neckBottomY = -12.5;
  Vec3 spineTop{0, -3.6, -2.0};  // FP 7.1, the head's rotation centre
};

const HeadShape& headShape();

// Skin surface of head and neck (negative inside).
double skinSdf(const Vec3& p);
double upperTeethSdf(const Vec3& p);
double lowerTeethSdf(const Vec3& p);
double tongueSdf(const Vec3& p);

// Signed distance to the ear sculpt alone (for classifying ear vertices).
double earDistance(const Vec3& p);
// Signed distance to the head sculpt without its ears (what of an ear stands off the head).
double headWithoutEarsDistance(const Vec3& p);
// Signed distances to the lip tubes alone (lip colour and the outer lip contour).
double lipDistance(const Vec3& p);

// What a skin point is, for colour and UV charts.
enum class SkinRegion { Skin, MouthInterior, SocketInterior, NostrilInterior };
SkinRegion skinRegion(const Vec3& p);

// Baked albedo (linear 0..1 RGB) of the outer skin at p: skin, lips, brows, hair.
Eigen::Vector3d skinColour(const Vec3& p);

// Target edge length of the adaptive mesh at p (fine at eyes, lips, nose, ears).
double targetEdgeLength(const Vec3& p);

}  // namespace content
