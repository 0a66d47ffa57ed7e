#pragma once
// Zones of influence by rule: makes a complete FDP (reference mpeg4-fa.md §5–§6) for any
// triangle mesh whose feature points are known, so any head can be promoted to a generic.
//
// Rule, per FAP-driven feature point (table in zone_builder.cpp). Every zone carries its own
// per-vertex weights (fdp.h `weights`): weight = fall-off × masks, where
//   fall-off = a raised cosine of the geodesic distance to the point (Dijkstra over mesh edges,
//          so zones never jump across a mouth slit, an eye aperture or into another part),
//          (1 + cos(π·d/R))/2, with R a multiple of the face's own FAPU distance that fits the
//          feature (MW0 for lips, IRISD0 for lids, ES0 for brows, cheeks, nose and ears); it is
//          flat at d = R, so the zone's edge does not shear;
//   masks = smooth geodesic Voronoi blends between opposing point sets: an upper-lip zone fades
//          out where vertices are nearer the lower-lip points than the upper-lip points (and
//          vice versa), an upper lid stays above the eye's corner line and nearer the lid than
//          the brow, a cheek or the nose stays off the lips; each blend is a smoothstep of the
//          difference of the two geodesic distances over a band (capped so the point keeps
//          weight 1 and the opposing points get 0), so neighbouring zones sum to 1 across the
//          split instead of tearing along a seam. Inner (2.x) and outer (8.x) lip zones share
//          the red of the lip: the inner mask falls from 1 on the inner contour to 0 on the
//          outer one and the outer mask rises in step. Brow and cheek zones fade out over the
//          lids by their fall-off alone;
//   lips = lip items fall off with the distance to the nearest lip point (one radius for all)
//          times their share of the mouth: mid-lip points an inverse-squared-distance share
//          among their contour's five points (summing to 1 along the lip), corners the linear
//          split d_other/(d_own + d_other) between the two corners; mid-lip weights get a few
//          edge-averaging steps;
//   parts = the jaw item (2.1) also carries the lower-teeth part (the component of 9.9/9.11)
//          and the tongue (component of 6.x) at full weight; tongue FAPs act on the tongue
//          component only (6.3/6.4 blend its left and right halves); pupil dilation acts on the
//          iris region of a separate eyeball;
//   influence = one RaisedCosInfluenceSph of weight 0.5 per FAP (the rig replaces the raised
//          cosine by the weights, so Standard and Xface gain both move the point by
//          value × FAPU).
// Ranges of motion (fdp.h FapRange) bound the FAPs where streams ask for more than the face has
// room for (jaw thrust, chin, lower lip and corners down, inner brows): each bound is a fraction
// of a distance between two of the mesh's points, so it scales with the head.
// Eyeball rotation and thrust (23–28) and head rotation (48–50) are rigid motions the rig
// derives from 3.5/3.6 and 7.1; they have no zones. Points the mesh lacks are reported in
// `notes` and their FAPs left without an item.
#include <map>
#include <string>
#include <vector>

#include "common/mesh.h"
#include "faps/fdp.h"

namespace faps {

// Feature point name → 0-based vertex index.
using FeaturePointVertices = std::map<std::string, int>;

struct ZoneBuildReport {
  std::vector<std::string> notes;  // missing points, FAPs without zones, zone sizes
};

// Builds the FDP. `source` names the feature-point input in errors. Throws th::InputError for a
// non-manifold mesh (naming an offending edge), a feature point that is not an MPEG-4 name, a
// vertex index outside the mesh, or a missing point that the FAPU needs (3.1 3.3 3.5 3.6 9.15
// 2.2 8.3 8.4 — the error names it). 9.15 alone may be absent: it is then estimated from the
// mid-line profile (estimateSubnasale) and the estimate is reported in `notes`. `meshName` goes
// into each item's `affects`.
Fdp buildFdp(const th::Mesh& mesh, const FeaturePointVertices& points, const std::string& meshName,
             const std::string& source, ZoneBuildReport* report = nullptr);

// Reads feature points from JSON: {"landmarks"|"feature_points": [{"name", "vertex"?,
// "position"?}, ...]}. A position without a vertex is snapped to the nearest vertex; farther than
// `maxOffSurface` (fraction of the bounding-box diagonal) from the surface is an error naming the
// point, as are unknown names, duplicates, bad indices and vertex/position disagreement.
// Names 12.x (Standardize Me's bounding-box points) are skipped.
FeaturePointVertices readFeaturePointVertices(const std::string& path, const th::Mesh& mesh,
                                              double maxOffSurface = 0.01);

}  // namespace faps
