#pragma once
// Places the MPEG-4 feature points (reference mpeg4-fa.md §1) and the Standardize Me eye-contour
// points 3.92–3.99 on the generated head, by rule from the sculpt's controls: extremal vertices
// of a part (nose tip, chin boss, ear top), lid and lip margins (the vertex nearest the slit or
// the aperture), and front rays onto the skin for the points on the face's surface.
#include <map>
#include <string>
#include <vector>

#include "common/mesh.h"

namespace content {

enum PartId {
  kSkin = 0,
  kLeftEye,
  kRightEye,
  kUpperTeeth,
  kLowerTeeth,
  kTongue,
  kSpineMarker,
  kPartCount
};

struct PlacedPoints {
  std::map<std::string, int> vertex;          // name → vertex index in the combined mesh
  std::map<std::string, std::string> absent;  // name → why the point does not exist here
};

PlacedPoints placeFeaturePoints(const th::Mesh& mesh, const std::vector<int>& partOfVertex);

}  // namespace content
