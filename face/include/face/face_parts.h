#pragma once
// What each vertex of a face is: the manifest's "parts" (contiguous vertex ranges, each of one
// kind) and "regions" (vertex lists inside the skin that are not outer skin). face.json:
//   "parts": [ {"name": "skin", "kind": "skin", "first_vertex": 0, "vertex_count": 10727},
//              {"name": "left_eye", "kind": "eyeball", "first_vertex": 10727, ...}, ... ],
//   "regions": [ {"name": "neck_cap", "kind": "cap", "vertices": [12, 57, ...]},
//                {"name": "mouth", "kind": "cavity", "vertices": [...]}, ... ]
// Part kinds: skin, eyeball, teeth, tongue, marker (a helper vertex set, e.g. FP 7.1's). Region
// kinds: cap (closes a cut, e.g. the neck) and cavity (mouth bag, nostrils, eye sockets). The
// parts, when given, cover every vertex in order; region vertices lie in skin parts; a face
// without parts (the seed's generic, a scan made a face) is all outer skin.
//
// Why: a fit is judged on the skin a viewer sees, and interior parts are placed and checked
// against it (issue "the fitted face": outer-skin metrics, eyes seated, cavities inside).
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/mesh.h"

namespace face {

enum class PartKind { Skin, Eyeball, Teeth, Tongue, Marker };
enum class VertexKind : std::uint8_t { OuterSkin, Cap, Cavity, Eyeball, Teeth, Tongue, Marker };

struct FacePart {
  std::string name;
  PartKind kind = PartKind::Skin;
  int firstVertex = 0, vertexCount = 0;
};

struct SkinRegion {
  std::string name;
  VertexKind kind = VertexKind::Cavity;  // Cap or Cavity
  std::vector<int> vertices;             // 0-based, ascending, inside a skin part
};

struct FaceParts {
  std::vector<FacePart> parts;
  std::vector<SkinRegion> regions;
  bool empty() const { return parts.empty() && regions.empty(); }
};

const char* kindName(PartKind kind);
const char* kindName(VertexKind kind);

// The manifest's "parts" and "regions" (both optional); th::InputError naming `file` and the
// field (e.g. "parts[2].kind") for a malformed entry. Ranges are checked against the mesh by
// checkFaceParts, once the mesh is read.
FaceParts parseFaceParts(const nlohmann::json& manifest, const std::string& file);
// Adds "parts" and "regions" to a manifest document (nothing when `parts` is empty).
void writeFaceParts(nlohmann::json& manifest, const FaceParts& parts);

// Parts cover 0..vertexCount−1 in order without gaps; region vertices are in range, ascending,
// in skin parts and in one region at most. th::InputError naming `file` and the field.
void checkFaceParts(const FaceParts& parts, int vertexCount, const std::string& file);

// The parts of a mesh found from its feature points (what `fdp build --face` writes): the
// connected component that holds FP 3.5 is the left eyeball, 3.6 the right, 9.8/9.10 the upper
// teeth, 9.9/9.11 the lower teeth, 6.1–6.4 the tongue, 7.1 a marker; every other vertex is skin.
// A tagged component that is the largest one (the points lie on the head's own surface) stays
// skin. `parts` is empty, and `notes` says why, when a tagged component is not one contiguous
// vertex range (vertex order is kept, so it cannot become a part) or holds points of two kinds.
// Regions (caps, cavities) cannot be told from feature points and are never derived.
struct DerivedParts {
  FaceParts parts;
  std::vector<std::string> notes;
};
DerivedParts partsFromFeaturePoints(const th::Mesh& mesh,
                                    const std::map<std::string, int>& featurePointVertex);

// One kind per vertex (#V); all OuterSkin when `parts` is empty. Precondition: checkFaceParts.
std::vector<VertexKind> vertexKinds(const FaceParts& parts, int vertexCount);

// Per vertex (#V): whether it is cavity wall (what calibrate::fitGeneric may move to seat the
// inner parts); empty when no vertex is.
std::vector<bool> cavityMask(const FaceParts& parts, int vertexCount);
// Per vertex (#V): whether it is in a cap region (the neck cap: what calibrate::fitGeneric's
// neck stage makes close the input's cut, calibrate/neck_cut.h); empty when no vertex is.
std::vector<bool> capMask(const FaceParts& parts, int vertexCount);

// The triangles of `mesh` whose three vertices are all of `kind`, as a mesh of just the vertices
// they use (in their order; surface sampling counts every vertex, so none unused is kept).
th::Mesh trianglesOfKind(const th::Mesh& mesh, const std::vector<VertexKind>& kinds,
                         VertexKind kind);

}  // namespace face
