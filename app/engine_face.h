#pragma once
// The bridge from a face and its CPU reference rig (faps::FaceRig) to the engine's generic
// deformable mesh: the 68 FAP displacement fields become the linear basis (FAPU folded in,
// double → float), the two eyes and the head become bones 0, 1, 2 with per-vertex slots in
// the reference's order (left eye, right eye, head), so the GPU reproduces FaceRig::deform.
#include <array>
#include <cstdint>
#include <vector>

#include "engine/camera.h"
#include "engine/deformable_mesh.h"
#include "face/face.h"
#include "faps/face_rig.h"

namespace app {

struct EngineFaceOptions {
  bool loadTexture = true;
  int maxTextureSide = 2048;  // larger textures are box-filtered down (memory, upload time)
};

// Builds the mesh: rest = rig.neutral, corner UVs from the OBJ, materials (separate eyeball
// meshes → Eye, other small components → Mouth, rest → Skin). Throws th::InputError when the
// face's texture cannot be read.
engine::DeformableMesh toDeformableMesh(const face::Face& face, const faps::FaceRig& rig,
                                        const EngineFaceOptions& options = {});

// Coefficients (68 values in FAPU counts, clamped to the rig's ranges of motion as
// FaceRig::deform does) and the three bones of one frame.
engine::FrameInput frameInput(const faps::FaceRig& rig,
                              const std::array<double, faps::kFapCount>& values);

// The neutral face's bounding box (cameras frame it) and its height (y extent).
engine::Box faceBox(const faps::FaceRig& rig);

}  // namespace app
