#pragma once
// A head mesh with the colour it carries, for texture transfer onto a fitted face: an OBJ's
// per-vertex colours (`v x y z r g b`) or its material's diffuse map (`mtllib` → `map_Kd`, PNG
// or JPEG), a glTF/GLB's base colour texture (TEXCOORD_0). Vertex colours win over a map when an
// OBJ has both (a scan's colours are its own; a map may be a placeholder).
#include <filesystem>
#include <string>

#include "common/image_file.h"
#include "common/mesh.h"

namespace th {

struct MeshColour {
  Rgba8Image texture;    // non-empty: colour through the mesh's UV / FUV
  MatX3d vertexColours;  // non-empty: #V×3, as the file wrote them
  std::string origin;    // what it came from, for reports ("map_Kd skin.jpg", "vertex colours")
  bool empty() const { return texture.width == 0 && vertexColours.rows() == 0; }
};

// readMesh (by extension) plus the colour; `colour` is left empty for a mesh without any.
// InputError naming the file (and line or field) for an unreadable, undecodable, 0×0 or
// oversized image, a map outside the head's folder, or a texture on only some faces.
Mesh readMeshWithColour(const std::filesystem::path& path, MeshColour* colour);

}  // namespace th
