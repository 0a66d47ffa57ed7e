#pragma once
// Wavefront OBJ reading and writing with the vertex order kept (the FDP indexes vertices by
// their `v` line order, reference §5.1).
//
// Reader: `v` (extra w or colour components ignored), `vt`, `f` with v, v/vt, v//vn, v/vt/vn and
// negative (relative) indices; polygons are fan-triangulated; `vn`, `o`, `g`, `s`, `l`, `p`
// and unknown statements are ignored. Errors (bad numbers, NaN/inf, indices out of range,
// faces with < 3 corners, a file with no faces) throw InputError with file and line.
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
};

Mesh readObj(const std::filesystem::path& path, ObjReadStats* stats = nullptr);
// Parses OBJ text; `name` is used in error messages.
Mesh parseObj(std::string_view text, const std::string& name, ObjReadStats* stats = nullptr);

// Writes V, F and, when present, UV/FUV; optional per-vertex normals (#V×3) as `vn` with
// v/vt/vn face corners. Written atomically.
void writeObj(const std::filesystem::path& path, const Mesh& mesh, const MatX3d* normals = nullptr,
              const std::string& header = {});
std::string formatObj(const Mesh& mesh, const MatX3d* normals = nullptr,
                      const std::string& header = {});

}  // namespace th
