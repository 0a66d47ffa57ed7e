#pragma once
// glTF 2.0 triangle meshes (.gltf with embedded or side-car buffers, .glb) read into one th::Mesh,
// so a head exported from Blender, MakeHuman or a scanner's glTF path can be fitted and measured
// like an OBJ. Geometry, plus on request the base colour image: other material properties,
// skins and animations are ignored.
//
// What is read (glTF 2.0 §3.7 meshes, §3.5 node hierarchy, §3.6 accessors):
//   - every primitive of every mesh instanced by the default scene's nodes (scene 0 when none is
//     marked default; every root node when there are no scenes; every mesh once, untransformed,
//     when there are no nodes), in traversal order, each placed by its node's world transform;
//   - TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN primitives (strips and fans triangulated);
//     POINTS and LINES primitives are skipped and counted;
//   - POSITION (float VEC3), indices (unsigned byte, short or int; non-indexed primitives too),
//     TEXCOORD_0 (float or normalized unsigned byte/short VEC2), flipped to OBJ's bottom-up v
//     (v = 1 − v_glTF) so the same texture maps the same way. UVs are kept only when every
//     triangle primitive has them (then FUV = F).
// Vertex order: each primitive's accessor order, primitives appended one after another, so
// landmarks and FDP indices for a glTF head refer to that order.
//
// Errors throw InputError naming the file and the glTF field (accessors[3], nodes[2].children,
// ...): malformed JSON or GLB chunks, accessors past their buffer, sparse accessors, indices out
// of range, non-finite positions, node cycles, no triangles at all. Degenerate triangles
// (repeated corner) are dropped and counted.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "common/mesh.h"

namespace th {

struct GltfReadStats {
  int primitivesRead = 0;
  int primitivesSkipped = 0;  // POINTS / LINES / LINE_LOOP / LINE_STRIP
  int degenerateFacesDropped = 0;
  bool uvsDropped = false;  // some triangle primitive had no TEXCOORD_0
};

// baseColourImage (optional): set to the encoded bytes (PNG or JPEG, not decoded here) of the
// image every triangle primitive's material names as pbrMetallicRoughness.baseColorTexture
// with TEXCOORD_0; left empty when none has one. Primitives that disagree (some textured, some
// not, or two images) are an InputError naming the material: one texture cannot colour them.
Mesh readGltf(const std::filesystem::path& path, GltfReadStats* stats = nullptr,
              std::string* baseColourImage = nullptr);
// Parses a .glb (by its "glTF" magic) or .gltf text held in memory; `name` is used in errors and
// `baseDir` resolves relative buffer URIs (empty: only data: URIs and GLB chunks are readable).
Mesh parseGltf(std::string_view bytes, const std::string& name,
               const std::filesystem::path& baseDir = {}, GltfReadStats* stats = nullptr,
               std::string* baseColourImage = nullptr);

// A mesh file by its extension: .obj (obj_io.h), .gltf or .glb (case-insensitive); any other
// extension is an InputError.
Mesh readMesh(const std::filesystem::path& path);

}  // namespace th
