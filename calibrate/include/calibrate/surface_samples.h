#pragma once
// Deterministic, area-weighted point samples of a triangle mesh with their face normals: the
// data points of the rigid and non-rigid alignments (head_frame.h, nonrigid_icp.h), so their
// cost does not grow with a dense mesh's vertex count.
#include <Eigen/Core>
#include <vector>

#include "common/mesh.h"

namespace calibrate {

struct SurfaceSamples {
  th::MatX3d P;           // #S×3 points on the surface (model units)
  th::MatX3d N;           // #S×3 unit face normals (counter-clockwise seen from outside)
  std::vector<int> face;  // the face each sample lies on
};

// `count` samples, area-weighted, the same for the same input (a fixed low-discrepancy
// sequence, no global RNG). Only faces whose `faceMask` entry is true are sampled when the
// mask is given (#F entries). Degenerate faces are never sampled; an empty or zero-area mesh
// gives no samples.
SurfaceSamples sampleSurface(const th::MatX3d& V, const th::MatX3i& F, int count,
                             const std::vector<bool>* faceMask = nullptr);

// Unit normal of face f (zero for a degenerate face).
Eigen::Vector3d faceNormal(const th::MatX3d& V, const th::MatX3i& F, int f);

}  // namespace calibrate
