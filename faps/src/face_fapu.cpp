#include "faps/face_fapu.h"

#include <stdexcept>

#include "common/error.h"
#include "faps/face_rig.h"

namespace faps {

FaceFapu measureFaceFapu(const th::MatX3d& V, const Fdp& fdp, FeaturePoints marked,
                         const std::string& source) {
  FaceFapu out;
  out.points = std::move(marked);
  for (const auto& [name, p] : featurePointsFromFdp(fdp, V)) out.points[name] = p;
  if (!out.points.count("9.15")) {
    Eigen::Vector3d sn;
    if (estimateSubnasale(V, out.points, &sn)) {
      out.points["9.15"] = sn;
      out.report.notes.push_back("9.15 (subnasale) estimated from the mid-sagittal profile");
    }
  }
  try {
    out.fapu = measureFapu(out.points, &out.report);
  } catch (const std::invalid_argument& e) {
    throw th::InputError(source, 0, std::string("cannot measure FAPU: ") + e.what());
  }
  return out;
}

}  // namespace faps
