#pragma once
// A face and its CPU reference rig (faps/face_rig.h) as a glTF 2.0 scene (`talkinghead export`).
//
// Scene (nodes):
//   0 "face"  the mesh node (root, no transform, skin 0): one mesh, one primitive per part of the
//             face (skin, left_eye, right_eye, upper_teeth, lower_teeth, tongue, … from the
//             manifest's "parts", else skin + eyes by the rig), each primitive's extras.part names
//             it (two parts of one name are an InputError naming the manifest's parts[k].name).
//             Vertices are split where a vertex has several UVs; the application-specific attribute
//             _TH_VERTEX (float SCALAR) gives each glTF vertex's index in the face's mesh, which
//             the FDP indexes.
//   1 "body"  the skeleton root (identity, static): carries the part of the neck the head
//             rotation blends out (FaceRig::headWeight < 1).
//   2 "head"  child of body, translation = the head-rotation centre (FP 7.1); FAPs 48–50 are its
//             rotation.
//   3,4 "leftEye", "rightEye"  children of head, translation = the eye centre − head centre; FAPs
//             23–26 are their rotations (27/28 move their translation with the pivot).
//   (5,6 "leftEyeNoHead", "rightEyeNoHead" children of body, only where an eye region has
//    vertices the head rotation does not fully carry.)
// Skinning reproduces the rig's blends exactly: the rig applies p₁ = p + w_e(E p − p), then
// p₂ = p₁ + w_h(H p₁ − p₁), which is linear-blend skinning with joint weights
// (1−w_h)(1−w_e) body, w_h(1−w_e) head, w_h·w_e eye (world = H·E), (1−w_h)·w_e eye-no-head.
// Morph targets are applied before skinning, as the rig applies translations before rotations.
//
// Morph target sets (names in mesh.extras.targetNames and every primitive's extras.targetNames,
// same targets, same order, on every primitive):
//   faps     "fapNN_<name>" per active non-rotational low-level FAP (translations, pupils 29/30,
//            tongue roll 47): target = D_n · ref_n with ref_n = the rig's upper range of motion
//            (FaceRig::maxValue) when finite and > 0, else 1000 FAPU counts; weight = value/ref_n,
//            so Σ weight·target = basis·values exactly. extras.mpeg4.fapTargets gives ref_n and
//            the weight limits min/ref, max/ref (null = none).
//   visemes  "mpeg4_viseme_NN_<phonemes>", the 15 MPEG-4 visemes (high_level.h tables).
//   oculus   the 15 Meta/OpenXR visemes named as Ready Player Me names them (viseme_sil …
//            viseme_U): the same MPEG-4 tables (the two sets list the same phoneme classes).
//   arkit    the 52 ARKit blendshapes (faps/arkit.h: FACS AU, FAPs and why per shape); eye-look
//            shapes as eyeball morphs (chord of the rotation, error in extras.mpeg4.eyeLook).
//   vrm      VRM 1.0 presets aa ih ou ee oh (visemes A:, I, U, e, Q), blink/blinkLeft/blinkRight
//            (ARKit eyeBlink rows), happy/angry/sad/surprised (expressions joy, anger,
//            sadness, surprise), relaxed (0.4·joy + 0.25·blink), lookUp/Down/Left/Right (eye
//            morphs, 25°/30°, Left = the face's own left), neutral (all zero).
//   A target is rig-space displacement at weight 1; `--drop-empty` leaves out all-zero ones.
//   Targets that touch few vertices of a primitive are sparse accessors.
//
// extras (schema "talkinghead-gltf" version 1):
//   asset.extras  {format, version, units ("cm", or "model units" when the manifest says none),
//                  face (name), sets [..]}
//   scenes[0].extras.mpeg4 {
//     fapu {IRISD0, ES0, ENS0, MNS0, MW0 (model units), AU (rad)},
//     featurePoints [{name, vertex (face-mesh index), position [x,y,z]}],
//     vertexCount, fdpXml (the face's xfdp, faps/fdp.h), landmarks ({landmarks: [{name, vertex}]}),
//     zones [{featurePoint, vertices (count), faps [n…]}],
//     headPivot [x,y,z], leftEyePivot, rightEyePivot,
//     fapTargets [{target, fap, name, reference, minWeight, maxWeight}],
//     eyeLook {yawDeg, pitchDeg, maxAngleErrorDeg, maxShortening},
//     targetSets {name: [targetNames…]}}
//   animations[0].extras {source (stream file), fps, frames, maskedPolicy}
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "common/gltf_writer.h"
#include "face/face.h"
#include "faps/face_rig.h"
#include "faps/fap_table.h"

namespace app {

enum class TargetSet { Faps, Visemes, Oculus, Arkit, Vrm };

// "faps,visemes,…" → sets in the order given (duplicates dropped). InputError naming `option`
// for an unknown or empty name.
std::vector<TargetSet> parseTargetSets(const std::string& list, const std::string& option);
std::string targetSetName(TargetSet set);

struct MorphTarget {
  std::string name;
  std::string set;       // "faps", "visemes", …
  th::MatX3d delta;      // #V×3 displacement of the face's vertices at weight 1, model units
  int fap = 0;           // faps set: the FAP number
  double reference = 0;  // faps set: FAPU counts at weight 1
};

// The targets of the chosen sets in set order. Throws InputError when two names collide.
std::vector<MorphTarget> buildMorphTargets(const faps::FaceRig& rig,
                                           const std::vector<TargetSet>& sets, bool dropEmpty);
// The names in target order (mesh.extras.targetNames): glTF consumers find a target by its name
// (three.js morphTargetDictionary), so a name used twice is an InputError naming both sets.
std::vector<std::string> targetNames(const std::vector<MorphTarget>& targets);

struct GltfExportOptions {
  std::vector<TargetSet> sets{TargetSet::Faps};
  bool normals = false;
  bool texture = true;
  bool dropEmpty = false;
  // KHR_mesh_quantization: positions and position targets as int16 on one grid
  // p = o + s·q (o the centre of the face's box, s = max(half extent, largest target)/32767, the
  // affine folded into the inverse bind matrices), normals and normal targets int16 normalized,
  // UVs uint16 normalized, weights uint8 normalized. Error ≤ s/2 per coordinate and target.
  bool quantize = false;
};

// A stream to bake: per frame the low-level values (faps::lowLevelValues, not yet limited).
struct BakedStream {
  std::string source;
  double fps = 25;
  std::string maskedPolicy = "hold";
  std::vector<std::array<double, faps::kFapCount>> frames;
};

// Target weights that reproduce the rig's translational part for the values (limited as
// FaceRig::deform does): value/ref on the faps targets, 0 elsewhere.
std::vector<double> fapTargetWeights(const faps::FaceRig& rig,
                                     const std::vector<MorphTarget>& targets,
                                     const std::array<double, faps::kFapCount>& values);

// Builds the document. Throws InputError when the face's texture is not a PNG.
th::GltfBuilder buildFaceGltf(const face::Face& face, const faps::FaceRig& rig,
                              const GltfExportOptions& options, const BakedStream* stream);

}  // namespace app
