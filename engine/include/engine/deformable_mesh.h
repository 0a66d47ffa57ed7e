#pragma once
// What the engine draws: a triangle mesh whose vertex positions are, every frame,
//
//   base  = H·C'                  (optional control map, H sparse #V×#C, control points C'
//                                  #C×3, live)
//         | rest                  (when there is no control map)
//   p     = base + B·c            (linear basis B: 3·#V × K, coefficients c: K per frame)
//   p    += w_s·(R_s·p + t_s − p) for each rigid slot s of the vertex, in slot order
//
// with R_s, t_s the 3×4 transform of the slot's bone for that frame. Normals are recomputed
// from the deformed positions (area-weighted). The engine knows nothing about what the basis
// or the bones mean; the app fills them (e.g. from faps::FaceRig).
//
// All arrays are row-major, float, model units; vertex order is the caller's and is kept.
#include <array>
#include <cstdint>
#include <vector>

namespace engine {

enum class Material : uint32_t { Skin = 0, Eye = 1, Mouth = 2 };

constexpr int kMaxBones = 16;          // per mesh (shaders/include/layout.glsl)
constexpr int kMaxCoefficients = 256;  // K
constexpr int kSkinSlots = 4;          // rigid slots per vertex

// A row-major sparse matrix (CSR): row r holds columns col[offsets[r] .. offsets[r+1]).
struct SparseRows {
  std::vector<uint32_t> offsets;  // rows + 1
  std::vector<uint32_t> columns;
  std::vector<float> values;
};

// A run of triangles the renderer can show, hide or freeze as a unit (Renderer::setVisibleParts).
struct MeshPart {
  uint32_t firstTriangle = 0, triangleCount = 0;
  uint32_t firstLine = 0, lineCount = 0;  // into DeformableMesh::lines
};
constexpr int kMaxParts = 32;

struct DeformableMesh {
  std::vector<float> rest;          // #V×3
  std::vector<uint32_t> triangles;  // #F×3 vertex indices, counter-clockwise from outside
  // Texture coordinates per triangle corner (#F×3×2, v up as in OBJ); empty: no texture coords.
  std::vector<float> cornerUv;
  std::vector<uint32_t> material;  // #V (Material), empty: all skin

  // Linear basis, dense column-major by coefficient: basis[(k·#V + i)·3 + c] is the
  // displacement of vertex i, axis c, per unit of coefficient k. Size 3·#V·K (K =
  // coefficientCount). Zero entries are dropped on upload, so the GPU pass costs what the basis
  // actually moves.
  std::vector<float> basis;
  int coefficientCount = 0;

  // Rigid slots: skinBone[i·4 + s] (−1 = unused) and skinWeight[i·4 + s]. Empty: no bones.
  std::vector<int32_t> skinBone;
  std::vector<float> skinWeight;
  int boneCount = 0;

  // Optional linear map H from control points to base positions (#V rows, controlPointCount
  // columns; e.g. harmonic coordinates of a cage); empty offsets: no map.
  SparseRows controlMap;
  int controlPointCount = 0;

  // Optional RGBA8 texture, rows top to bottom.
  int textureWidth = 0, textureHeight = 0;
  std::vector<uint8_t> texture;

  // Optional line overlay: #L×2 vertex indices, drawn 1 pixel wide in lineColor (RGBA, 0..1),
  // depth-tested, unlit.
  std::vector<uint32_t> lines;
  std::array<float, 4> lineColor{1, 1, 1, 1};

  // Parts in triangle (and line) order, non-overlapping, at most kMaxParts; empty: one part, all
  // triangles.
  std::vector<MeshPart> parts;

  int vertexCount() const { return static_cast<int>(rest.size() / 3); }
  int triangleCount() const { return static_cast<int>(triangles.size() / 3); }
  // Throws std::logic_error naming the first inconsistent array (Renderer::setMesh's
  // precondition; the face readers have validated what the arrays are built from).
  void validate() const;
};

// A rigid transform p ↦ R·p + t, stored as the 3×4 row-major matrix [R | t].
struct Bone {
  float m[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
};

// What changes from frame to frame.
struct FrameInput {
  std::vector<float> coefficients;  // K (fewer: the rest are 0)
  std::vector<Bone> bones;          // boneCount (fewer: identity)
};

}  // namespace engine
