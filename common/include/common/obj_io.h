#pragma once
// Wavefront OBJ reading and writing with the vertex order kept (the FDP indexes vertices by
// their `v` line order, reference §5.1).
//
// Reader: `v` (a w component ignored; r g b colour components kept on request), `vt`, `f` with v,
// v/vt, v//vn, v/vt/vn and negative (relative) indices; polygons are fan-triangulated; `vn`, `o`,
// `g`, `s`, `l`, `p` and unknown statements are ignored. Errors (bad numbers, NaN/inf, indices out
// of range, faces with < 3 corners, a file with no faces) throw InputError with file and line.
// Degenerate faces (repeated corner) are dropped and counted in ObjReadStats.
#include <filesystem>
#include <string>
#include <string_view>

#include "common/mesh.h"

namespace th {

// The largest coordinate magnitude a mesh reader accepts (OBJ `v`, glTF positions after their
// node transforms, landmark positions): far beyond any head in any unit (a head in nanometres
// is ~3e8), small enough that squared distances, areas and volumes stay finite (1e24, 1e36),
// so a hostile 1e300 is refused where it is read instead of turning into inf or NaN later.
constexpr double kMaxCoordinate = 1e12;

struct ObjReadStats {
  int polygonsTriangulated = 0;
  int degenerateFacesDropped = 0;
  int unreferencedVertices = 0;
  int facesWithTexCoords = 0;  // triangles whose three corners name a `vt`
};

// vertexColours (optional): set to #V×3 from `v x y z r g b` lines when every vertex has its
// three colour components (as written: [0, 1] by the usual convention), else left empty.
Mesh readObj(const std::filesystem::path& path, ObjReadStats* stats = nullptr,
             MatX3d* vertexColours = nullptr);
// Parses OBJ text; `name` is used in error messages.
Mesh parseObj(std::string_view text, const std::string& name, ObjReadStats* stats = nullptr,
              MatX3d* vertexColours = nullptr);

// The diffuse colour map of the mesh's material: `mtllib` (relative to the OBJ's folder) read
// for the `map_Kd` of the material `usemtl` names (or the library's first one with a map when
// the OBJ names none); the map's path is relative to the MTL's folder, options before it
// (-s, -o, -bm …) skipped. An empty path when the OBJ names no library or the material has no
// map. InputError (the MTL's file and line) for a library or map outside the OBJ's folder, a
// missing library or a map statement without a file name.
std::filesystem::path diffuseMapOf(const std::filesystem::path& objPath, const Mesh& mesh);

// Writes V, F and, when present, UV/FUV; optional per-vertex normals (#V×3) as `vn` with
// v/vt/vn face corners. Written atomically.
void writeObj(const std::filesystem::path& path, const Mesh& mesh, const MatX3d* normals = nullptr,
              const std::string& header = {});
std::string formatObj(const Mesh& mesh, const MatX3d* normals = nullptr,
                      const std::string& header = {});

}  // namespace th
