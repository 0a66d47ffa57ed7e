#pragma once
// Control cages for the generic and the input head (Tóth & Kunkli §4.4–4.6). One
// implementation builds both, so cage vertex i of the generic corresponds to cage vertex i of
// the input:
//   1. base cage: the 56 landmarks + the 8 bounding-box points 12.1–12.8 (64 vertices, in
//      baseCageNames() order) with a fixed 124-triangle topology;
//   2. uniform scaling about the base cage's centroid by 1.01, 1.11, 1.21, … until every mesh
//      vertex is strictly inside (generalized winding number > ½, which copes with open scans);
//   3. `levels` midpoint subdivisions (each triangle → 4, original vertices unmoved, each edge
//      midpoint created once in face order), 64 → 250 → 994 vertices for two levels;
//   4. distance reduction along the ray from the centroid through each vertex: the outermost
//      surface hit; the generic cage then gets the smallest common offset δ ≥ 0 along the rays
//      that keeps the whole generic strictly inside (the largest common reduction), the input
//      cage stays on the surface;
//   5. the ear rule: vertices dominated by the ear points 10.1/10.5 (10.2/10.6) take x = the
//      mesh's bounding-box x extreme on that side (+δ outward for the generic);
//   rays that miss (holes at the neck, eyes, mouth) retry in widening cones and fall back to
//   the bounding-box exit; triangles that fold (turn their back to the centroid though the
//   subdivided base cage faced it) are repaired by radius smoothing. All are counted in Cage.
// Units: model units of the mesh; all matrices row-major (th::MatX3d).
#include <Eigen/Core>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "calibrate/landmarks.h"
#include "common/mesh.h"

namespace calibrate {

constexpr int kBaseCageVertexCount = 64;
constexpr int kBaseCageFaceCount = 124;  // 2·64 − 4: closed, genus 0

// The 56 landmark names, then 12.1, 12.2, 12.5, 12.3, 12.4, 12.6, 12.7, 12.8 (the add-on's order).
std::span<const std::string_view> baseCageNames();

// 64×3 base cage vertices: the landmarks, then the auxiliary points from the bounding box of
// meshV (cage_topology.json `auxiliary_formula`): 12.1 = (x11.2, ymax, z11.2),
// 12.2 = (x11.3, ymax, z11.3), 12.3 = (x5.1, ymin, z5.1), 12.4 = (x5.2, ymin, z5.2),
// 12.5 = (x10.1, ymax, zmin), 12.6 = (x10.2, ymax, zmin), 12.7 = (x10.1, ymin, zmin),
// 12.8 = (x10.2, ymin, zmin).
th::MatX3d baseCagePoints(const Landmarks& landmarks, const th::MatX3d& meshV);

struct CageTopology {
  th::MatX3i F;        // 124×3 indices into the 64 base vertices, outward-wound
  std::string origin;  // "derived: ..." or the file it was read from
};

// The project's own topology: the base points projected onto a sphere about their centroid,
// convex hull, outward-wound. Deterministic; every triangle faces away from the centroid for
// the points it was derived from. Throws th::InputError naming `source` (the landmarks the base
// points came from) when the points are too few, coplanar or the hull misses one.
CageTopology deriveCageTopology(const th::MatX3d& basePoints, const std::string& source);

// Reads the seed's cage_topology.json (`faces`: 124 triangles over 64 vertices). InputError on
// a malformed, open or non-manifold face list.
CageTopology readCageTopology(const std::filesystem::path& path);

// Throws th::InputError(source, 0, why, field) unless F is a closed, edge-manifold, genus-0
// triangulation of vertexCount vertices.
void validateClosedSurface(const th::MatX3i& F, int vertexCount, const std::string& source,
                           const std::string& field);

// How many triangles of a appear in b (as the same vertex triple, any rotation).
int countSharedTriangles(const th::MatX3i& a, const th::MatX3i& b);

struct Subdivision {
  th::MatX3i F;       // 4^levels · #F triangles
  Eigen::MatrixXd S;  // #V'×#V: subdivided vertices = S · base vertices (rows are convex weights)
};
Subdivision subdivideMidpoint(const th::MatX3i& F, int vertexCount, int levels);

enum class CageTarget {
  EncloseModel,  // generic: surface hit + the smallest common offset keeping the model inside
  OnSurface,     // input: the surface hit itself
};

struct CageOptions {
  int subdivisionLevels = 2;
  double firstScale = 1.01, scaleStep = 0.1;
  int maxScaleSteps = 100;
  double earWeight = 0.5;     // base-weight share of 10.1+10.5 (or 10.2+10.6) for the ear rule
  int offsetBisections = 14;  // generic: bisection steps for δ
  double minOffsetFraction =
      0.002;  // generic: δ ≥ this × bounding-box diagonal ("strictly inside")
  int foldRepairIterations = 100;
  double surfaceOffset = 0;  // input (OnSurface): a fixed offset along the rays, model units
};

struct Cage {
  th::MatX3d V;     // #V×3 final cage
  th::MatX3i F;     // #F×3, outward
  th::MatX3d base;  // 64×3 unscaled base cage
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double scale = 1;         // step 2
  double offset = 0;        // step 4 (generic), model units
  int rayMisses = 0;        // rays that hit nothing in their own direction
  int missesRecovered = 0;  // of those, found a hit in a small cone around the ray
  int earVertices = 0;
  int foldedTriangles = 0;      // folded after reduction, before repair
  int foldsRemaining = 0;       // after repair (the cage is still built; reported)
  int baseFoldedTriangles = 0;  // base triangles facing the centroid (star-shape violations)
  std::vector<std::string> notes;
};

// Builds the cage of `mesh` from its landmarks. Throws th::InputError (file = meshName) when the
// mesh cannot be enclosed or the base cage is degenerate.
Cage buildCage(const th::Mesh& mesh, const Landmarks& landmarks, const CageTopology& topology,
               CageTarget target, const CageOptions& options = {},
               const std::string& meshName = "mesh");

// Triangles whose tetrahedron with `center` has non-positive volume (face the center).
int countFacingTriangles(const th::MatX3d& V, const th::MatX3i& F, const Eigen::Vector3d& center);

// Signed volume enclosed by a closed triangle mesh (positive when outward-wound).
double signedVolume(const th::MatX3d& V, const th::MatX3i& F);

}  // namespace calibrate
