#include "faps/face_fapu.h"

#include "faps/face_rig.h"

namespace faps {

std::optional<Eigen::Vector3d> missingSubnasale(const th::MatX3d& V, const FeaturePoints& points) {
  if (points.count("9.15")) return std::nullopt;
  Eigen::Vector3d sn;
  if (!estimateSubnasale(V, points, &sn)) return std::nullopt;
  return sn;
}

FaceFapu measureFaceFapu(const th::MatX3d& V, const Fdp& fdp, FeaturePoints marked,
                         const std::string& source) {
  FaceFapu out;
  out.points = std::move(marked);
  for (const auto& [name, p] : featurePointsFromFdp(fdp, V)) out.points[name] = p;
  if (const auto sn = missingSubnasale(V, out.points)) {
    out.points["9.15"] = *sn;
    out.report.notes.push_back("9.15 (subnasale) estimated from the mid-sagittal profile");
  }
  out.fapu = measureFapu(out.points, source, &out.report);
  return out;
}

}  // namespace faps
