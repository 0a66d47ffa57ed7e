#pragma once
#include <string>

#include "calibrate/landmarks.h"
#include "common/mesh.h"

namespace face {

// Geometry of an input head that fitFace leaves out: vertices no triangle uses, and
// connected components none of whose vertices lies within half the landmarks' bounding-box
// diagonal of that box (and that hold under half the triangles): their triangles are removed
// and the unused vertices moved onto a surface vertex, so every vertex index stays valid.
// th::InputError when a landmark sits on such a vertex.
struct StrayGeometry {
  int unreferencedVertices = 0;  // after the far components' triangles are removed
  int farComponents = 0, farTriangles = 0;
};
StrayGeometry ignoreStrayGeometry(th::Mesh& mesh, const calibrate::Landmarks& landmarks,
                                  const std::string& landmarksFile);

}  // namespace face
