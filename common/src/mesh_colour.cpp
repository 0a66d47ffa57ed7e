#include "common/mesh_colour.h"

#include <algorithm>
#include <cctype>

#include "common/error.h"
#include "common/gltf_io.h"
#include "common/obj_io.h"

namespace th {

Mesh readMeshWithColour(const std::filesystem::path& path, MeshColour* colour) {
  *colour = MeshColour{};
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (ext == ".gltf" || ext == ".glb") {
    std::string image;
    Mesh mesh = readGltf(path, nullptr, &image);
    if (!image.empty()) {
      colour->texture = decodeImage(image, path.string() + ": baseColorTexture");
      colour->origin = "baseColorTexture of " + path.filename().string();
    }
    return mesh;
  }
  if (ext != ".obj") return readMesh(path);  // its error names the extension
  ObjReadStats stats;
  Mesh mesh = readObj(path, &stats, &colour->vertexColours);
  if (colour->vertexColours.rows() > 0) {
    colour->origin = "vertex colours of " + path.filename().string();
    return mesh;
  }
  const std::filesystem::path map = diffuseMapOf(path, mesh);
  if (map.empty()) return mesh;
  if (stats.facesWithTexCoords != mesh.F.rows())
    throw InputError(path.string(), 0,
                     "a texture (" + map.filename().string() +
                         ") but texture coordinates on only " +
                         std::to_string(stats.facesWithTexCoords) + " of " +
                         std::to_string(mesh.F.rows()) + " faces",
                     "f");
  colour->texture = readImageFile(map);
  colour->origin = "map_Kd " + map.filename().string();
  return mesh;
}

}  // namespace th
