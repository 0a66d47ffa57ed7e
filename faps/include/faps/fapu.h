#pragma once
// FAPU: facial animation parameter units (ISO/IEC 14496-2 C.2, reference mpeg4-fa.md §3),
// measured on the face's own neutral feature points. Header values in an FDP are only
// reported (see FdpHeaderFapu), never trusted: they are hand-picked and wrong for any
// calibrated head.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "faps/fap_table.h"

namespace faps {

// Feature point name → neutral position (model units).
using FeaturePoints = std::map<std::string, Eigen::Vector3d>;

// Reference distances X0 (model units) and their units X0/1024; AU is fixed at 1e-5 rad.
struct Fapu {
  double IRISD0 = 0, ES0 = 0, ENS0 = 0, MNS0 = 0, MW0 = 0;
  // Value of one FAP unit count for `unit`: X0/1024 (model units), or 1e-5 (radians) for AU.
  double unitValue(FapUnit unit) const;
};

struct FapuReport {
  // One line per distance: which points were used, or which fallback/estimate applied.
  std::vector<std::string> notes;
};

// Measures the five distances as the standard defines them:
//   IRISD0 = |3.1.y − 3.3.y| (mean with |3.2.y − 3.4.y| when both eyes are present)
//   ES0    = |3.5.x − 3.6.x|
//   ENS0   = |3.5.y − 9.15.y|  (mean of both eyes' y when 3.6 is present)
//   MNS0   = |9.15.y − 2.2.y|
//   MW0    = |8.3.x − 8.4.x|
// 9.15 must be in `points` (see estimateSubnasale for meshes that lack it). Throws
// th::InputError(source, 0, why, field) with the missing point or the zero distance as field.
Fapu measureFapu(const FeaturePoints& points, const std::string& source,
                 FapuReport* report = nullptr);

// Estimates 9.15 (bottom middle edge of the nose, the subnasale) when a face has no such
// point: on the mid-sagittal strip between the nose tip 9.3 and the upper-lip point 8.1, the
// vertex of deepest concavity relative to the chord 9.3–8.1. V is #V×3.
// Returns false when too few vertices lie in that strip.
bool estimateSubnasale(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>& V,
    const FeaturePoints& points, Eigen::Vector3d* out);

}  // namespace faps
