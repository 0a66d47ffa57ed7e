#pragma once
// The CPU reference deformer: MPEG-4 FAPs applied to a neutral face through its FDP.
//
// Model (reference mpeg4-fa.md §6, with the Xface bugs of §6.3/§9 not copied):
//   1. Translational FAPs form a linear basis. For every FDP item and influence, zone vertex i
//      gets a raised-cosine weight  w_i = coef·(1 + cos(π·d_i/dmax))  with d the Sph (3-D) or
//      WaveX/Y/Z (one-axis) distance to the control vertex; dmax = 0 (a one-vertex zone) gives
//      the control vertex 2·coef instead of 0/0. An item that carries its own weight profile
//      (fdp.h `weights`, made by zone_builder.h) uses w_i = 2·coef·weights_i instead, for every
//      influence type. Contributions of every item add (no 8-slot
//      limit). Column n−1 of `basis` is D_n = Σ w_i · direction_n · FAPU_n, so a frame is
//          p = neutral + Σ_n value_n · D_n          (values in FAPU counts)
//      Gain: in Standard mode (default) each item's weights for FAP n are divided by the control
//      vertex's raw weight 2·Σcoef (2·Σcoef·weights_control with a profile), so the feature
//      point moves exactly value × FAPU along the standard's positive direction; Xface mode
//      keeps the raw 2·coef gain.
//      FAPs 29/30 (pupil) displace radially in the eye's xy plane; FAP 47 (tongue roll) lifts the
//      tongue sides by lateral distance × angle (small-angle linearisation).
//   2. Eyeballs (FAPs 23–26, AU = 1e-5 rad): rotation R_y(yaw)·R_x(pitch) about each eye's
//      pivot, positive yaw turning the gaze to the face's left, positive pitch down; the pivot
//      follows the eye's thrust FAP (27/28).
//   3. Head (FAPs 48–50): R_y(yaw)·R_x(pitch)·R_z(roll) about FP 7.1; positive pitch nods down,
//      positive yaw turns to the face's left, positive roll tilts toward the right shoulder.
//   Rotations are blended per vertex: p' = p + w·(c + R(p − c) − p), w ∈ [0,1] (w = 1 for the
//   head above 7.1 and for separate eyeball meshes), so the GPU applies the same 3×4 matrices.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <bitset>
#include <string>
#include <vector>

#include "common/mesh.h"
#include "faps/fapu.h"
#include "faps/fdp.h"

namespace faps {

using th::MatX3d;
using th::MatX3i;

enum class GainMode { Standard, Xface };

struct RigOptions {
  GainMode gain = GainMode::Standard;
  // Alice / Standardize Me FDPs drive FAP 58 from 8.7 and FAP 59 from 8.8 (off by one, reference
  // §5.2 quirk 1). When set, those two influences are moved to FAPs 57 and 58.
  bool fixAliceOffByOne = true;
};

// A part that rotates rigidly (an eyeball): the vertices it moves, their blend weights, pivot.
struct RotatingPart {
  std::vector<int> vertices;
  std::vector<double> weights;  // same length as vertices, in (0,1]
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  bool separateMesh = false;  // a connected component of its own (rigid, w = 1)
};

// Rotations used by the reference and by the GPU path, in radians.
Eigen::Matrix3d eyeRotation(double yaw, double pitch);
Eigen::Matrix3d headRotation(double pitch, double yaw, double roll);

// Per-frame rigid transforms: p ↦ R·p + t for each part (derived from values and the rig).
struct FrameTransforms {
  Eigen::Matrix3d leftEyeR = Eigen::Matrix3d::Identity(), rightEyeR = Eigen::Matrix3d::Identity(),
                  headR = Eigen::Matrix3d::Identity();
  Eigen::Vector3d leftEyeT = Eigen::Vector3d::Zero(), rightEyeT = Eigen::Vector3d::Zero(),
                  headT = Eigen::Vector3d::Zero();
};

struct FaceRig {
  MatX3d neutral;         // #V×3 rest positions, model units
  Eigen::MatrixXd basis;  // (3·#V)×68; row 3i+c, column n−1: D_n (model units per FAP count)
  RotatingPart leftEye, rightEye;
  Eigen::Vector3d headPivot = Eigen::Vector3d::Zero();  // FP 7.1
  Eigen::VectorXd headWeight;                           // #V, in [0,1]
  Fapu fapu;
  // Ranges of motion (fdp.h FapRange), FAPU counts; ±infinity where the FDP sets none.
  std::array<double, kFapCount> minValue, maxValue;
  std::bitset<kFapCount> active;   // FAPs that move something on this face
  std::vector<std::string> notes;  // what was estimated, fixed or disabled while building

  int vertexCount() const { return static_cast<int>(neutral.rows()); }

  // The values clamped to the ranges of motion. deform() applies this itself; a caller that
  // feeds basis and transforms elsewhere (the GPU path, app::frameInput) passes limited(values)
  // to both. Within the ranges the deformation stays linear in the values.
  std::array<double, kFapCount> limited(const std::array<double, kFapCount>& values) const;
  // Rigid transforms for a frame of low-level values (FAP n at [n−1], FAPU counts).
  FrameTransforms transforms(const std::array<double, kFapCount>& values) const;
  // The reference deformation of limited(values): translations, then eye rotations, then head
  // rotation. `out` is resized to #V×3.
  void deform(const std::array<double, kFapCount>& values, MatX3d& out) const;
  // Translational part only: neutral + basis·values (values as given, not limited).
  void deformLinear(const std::array<double, kFapCount>& values, MatX3d& out) const;
};

// Builds the rig on a neutral mesh. `points` must hold the FPs that FAPU and pivots need
// (see fapu.h; 7.1 is estimated from the ear lobes 10.5/10.6 when absent). Throws
// th::InputError(source, 0, why, field), source naming the FDP, when the FDP does not fit the
// mesh (field: the item, e.g. `fdp[name=2.1]/indices`, or range) or 7.1 cannot be had.
FaceRig buildFaceRig(const MatX3d& V, const MatX3i& F, const Fdp& fdp, const FeaturePoints& points,
                     const Fapu& fapu, const std::string& source, const RigOptions& options = {});

// The positions of the FDP items' control vertices (name → V.row(index)).
FeaturePoints featurePointsFromFdp(const Fdp& fdp, const MatX3d& V);

}  // namespace faps
