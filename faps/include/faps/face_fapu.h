#pragma once
// A face's FAPU (reference mpeg4-fa.md §3) from what is marked on it, the one path shared by a
// loaded face, a fitted face and the zone builder: the marked points (e.g. the cage landmarks),
// then the FDP items' control vertices (which win where both name a point), then 9.15 from
// estimateSubnasale when still absent, then measureFapu.
#include <optional>
#include <string>

#include "common/mesh.h"
#include "faps/fapu.h"
#include "faps/fdp.h"

namespace faps {

struct FaceFapu {
  FeaturePoints points;  // marked, FDP control vertices, the 9.15 estimate
  Fapu fapu;
  FapuReport report;  // the 9.15 estimate's note first (when made), then measureFapu's
};

// The 9.15 step on its own, for the zone builder (which puts it on the nearest vertex): the
// estimateSubnasale point when `points` lacks 9.15, nullopt when it has one or no estimate is
// possible. V: #V×3.
std::optional<Eigen::Vector3d> missingSubnasale(const th::MatX3d& V, const FeaturePoints& points);

// V: #V×3, the positions the FDP's indices refer to. Throws th::InputError naming `source` when
// a point the FAPU needs is missing or a distance is zero (measureFapu).
FaceFapu measureFaceFapu(const th::MatX3d& V, const Fdp& fdp, FeaturePoints marked,
                         const std::string& source);

}  // namespace faps
