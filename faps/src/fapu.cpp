#include "faps/fapu.h"

#include <cmath>

#include "common/error.h"

namespace faps {
namespace {
const Eigen::Vector3d& need(const FeaturePoints& p, const std::string& name, const char* forWhat,
                            const std::string& source) {
  auto it = p.find(name);
  if (it == p.end())
    throw th::InputError(source, 0,
                         "cannot measure FAPU: feature point " + name + " is needed to measure " +
                             forWhat + " but the face does not define it",
                         name);
  return it->second;
}
bool has(const FeaturePoints& p, const char* name) {
  return p.count(name) != 0;
}
}  // namespace

double Fapu::unitValue(FapUnit unit) const {
  switch (unit) {
    case FapUnit::IRISD:
      return IRISD0 / 1024.0;
    case FapUnit::ES:
      return ES0 / 1024.0;
    case FapUnit::ENS:
      return ENS0 / 1024.0;
    case FapUnit::MNS:
      return MNS0 / 1024.0;
    case FapUnit::MW:
      return MW0 / 1024.0;
    case FapUnit::AU:
      return 1e-5;
    case FapUnit::None:
      return 0.0;
  }
  return 0.0;
}

Fapu measureFapu(const FeaturePoints& p, const std::string& source, FapuReport* report) {
  Fapu f;
  auto note = [&](const std::string& s) {
    if (report) report->notes.push_back(s);
  };
  {
    const double left =
        std::abs(need(p, "3.1", "IRISD0", source).y() - need(p, "3.3", "IRISD0", source).y());
    if (has(p, "3.2") && has(p, "3.4")) {
      const double right = std::abs(p.at("3.2").y() - p.at("3.4").y());
      f.IRISD0 = 0.5 * (left + right);
      note("IRISD0 = mean(|3.1.y-3.3.y|, |3.2.y-3.4.y|)");
    } else {
      f.IRISD0 = left;
      note("IRISD0 = |3.1.y-3.3.y| (right eye points absent)");
    }
  }
  const Eigen::Vector3d& l = need(p, "3.5", "ES0 and ENS0", source);
  const Eigen::Vector3d& r = need(p, "3.6", "ES0 and ENS0", source);
  f.ES0 = std::abs(l.x() - r.x());
  note("ES0 = |3.5.x-3.6.x|");
  const Eigen::Vector3d& sn = need(p, "9.15", "ENS0 and MNS0", source);
  f.ENS0 = std::abs(0.5 * (l.y() + r.y()) - sn.y());
  note("ENS0 = |mean(3.5.y,3.6.y)-9.15.y|");
  f.MNS0 = std::abs(sn.y() - need(p, "2.2", "MNS0", source).y());
  note("MNS0 = |9.15.y-2.2.y|");
  f.MW0 = std::abs(need(p, "8.3", "MW0", source).x() - need(p, "8.4", "MW0", source).x());
  note("MW0 = |8.3.x-8.4.x|");
  const std::pair<const char*, double> all[] = {
      {"IRISD0", f.IRISD0}, {"ES0", f.ES0}, {"ENS0", f.ENS0}, {"MNS0", f.MNS0}, {"MW0", f.MW0}};
  for (auto [name, v] : all)
    if (!(v > 0) || !std::isfinite(v))
      throw th::InputError(source, 0,
                           std::string("cannot measure FAPU: ") + name + " measures " +
                               std::to_string(v) + ": the feature points defining it coincide",
                           name);
  return f;
}

bool estimateSubnasale(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>& V,
    const FeaturePoints& p, Eigen::Vector3d* out) {
  auto tip = p.find("9.3"), lip = p.find("8.1");
  if (tip == p.end() || lip == p.end()) return false;
  const Eigen::Vector3d a = tip->second, b = lip->second;
  const double height = a.y() - b.y();
  if (!(height > 0)) return false;
  const double halfWidth = 0.08 * height + 1e-9;  // mid-sagittal strip
  const double midX = 0.5 * (a.x() + b.x());
  // Profile in the (z, y) plane; the chord runs from tip to lip. Deepest = farthest behind it.
  const Eigen::Vector2d A(a.z(), a.y()), B(b.z(), b.y());
  const Eigen::Vector2d d = (B - A).normalized();
  const Eigen::Vector2d normalBack(d.y(), -d.x());  // points to −z side for a downward chord
  double best = -1;
  int count = 0;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const double x = V(i, 0), y = V(i, 1), z = V(i, 2);
    if (std::abs(x - midX) > halfWidth || y >= a.y() || y <= b.y()) continue;
    // Only the front surface: within the z range spanned near the face.
    if (z < std::min(a.z(), b.z()) - height) continue;
    const Eigen::Vector2d q(z, y);
    const double depth = (q - A).dot(normalBack);
    ++count;
    if (depth > best) {
      best = depth;
      *out = Eigen::Vector3d(midX, y, z);
    }
  }
  return count >= 3;
}

}  // namespace faps
