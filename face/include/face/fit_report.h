#pragma once
// What one `talkinghead fit` did and measured, typed; report.json is its toJson(). Distances in
// model units, percentages of the input head's height (top of the head to 2.1,
// calibrate::headHeight); seconds of wall time.
#include <map>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>
#include "face/texture_transfer.h"

#include "calibrate/fit.h"
#include "calibrate/measure.h"
#include "face/part_containment.h"
#include "face/stray_geometry.h"
#include "faps/fapu.h"

namespace face {

// One feature point of the fit: the generic's landmark vertex, where the fit put it, against the
// input's landmark of the same name.
struct LandmarkError {
  std::string name;  // FDP name, e.g. "3.5"
  int vertex = -1;   // the generic's vertex
  std::string part;  // the generic part holding it ("skin", "left_eye", …; "skin" without parts)
  double distance = 0;  // |fitted vertex − input landmark|, model units
};

// Where a one-sided distance's largest sample lies on the fitted mesh.
struct MaxSample {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // the sample (OneSidedDistance::maxAt)
  int vertex = -1;              // the fitted vertex nearest to it (of the measured triangles)
  std::string nearestLandmark;  // the generic landmark whose fitted position is nearest to it
  double landmarkDistance = 0;  // from the sample to that landmark, model units
  bool onBorder = false;        // `vertex` is on an open border of the measured triangles
};

// One fitted mesh against the input head (a = fitted, b = input).
struct FitQuality {
  calibrate::HausdorffDistance distance;
  calibrate::ClosestPointSplit inputToFitted;  // b → a by where the closest fitted point lies
  double headHeight = 0;
  int invertedTriangles = 0;  // against the generic's own orientation
  double landmarkMaxPercentOfHeight = 0;
  std::vector<LandmarkError> landmarks;  // every input landmark the generic has a vertex for
  // The same distances over the generic's outer skin alone (face_parts.h): what a viewer sees,
  // without the caps, cavities and inner parts the input has no counterpart for. Equal to
  // `distance` for a generic that declares no parts.
  calibrate::HausdorffDistance outerSkin;
  MaxSample outerSkinMax;  // where outerSkin.ab.max lies
  // How the fitted neck meets the input's cut (calibrate/neck_cut.h); `measured` false for a
  // generic without a cap or an input without a cut.
  calibrate::NeckMeasure neck;
  std::vector<PartCrossings> crossings;  // inner parts against the fitted skin, at neutral
  double percentOfHeight(double d) const;
};

struct FitReport {
  std::string generic, input, landmarks;  // the manifest and files as given
  std::string topology;                   // where the cage topology came from
  StrayGeometry ignored;
  std::string cacheFile;  // empty: no cache
  calibrate::BindReport bind;
  calibrate::FitOptions options;
  calibrate::Cage genericCage;
  calibrate::FitResult fit;  // its record; the positions (V, deformed, paperV) left empty
  faps::Fapu fapu;           // measured on the fitted face
  nlohmann::json fapuNotes = nlohmann::json::array();
  std::map<std::string, double> timings;   // stage → seconds ("fit_total": all but measuring)
  std::optional<FitQuality> quality;       // absent with FitRequest::measure false
  std::optional<FitQuality> qualityPaper;  // refined with FitRequest::compare
  TextureTransferReport texture;           // the fitted face's colour (texture_transfer.h)

  // report.json's layout (README "fit").
  nlohmann::json toJson() const;
};

}  // namespace face
