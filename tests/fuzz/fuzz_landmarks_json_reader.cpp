// libFuzzer target: the one landmarks JSON reader (common/landmarks_json.h), in both of its
// forms (the 56 cage landmarks, the FDP builder's feature_points), and calibrate's partial
// reader on top of it. Each parses or throws th::InputError; what comes back keeps the
// reader's promises.
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>

#include "calibrate/landmarks.h"
#include "common/error.h"
#include "common/landmarks_json.h"
#include "grid_mesh.h"

namespace {
void checkMarked(const std::vector<th::MarkedPoint>& points, int vertexCount) {
  std::set<std::string> names;
  for (const th::MarkedPoint& p : points) {
    if (!names.insert(p.name).second || p.name.rfind("12.", 0) == 0) std::abort();
    if (p.vertex < -1 || p.vertex >= vertexCount) std::abort();
    if (p.vertex < 0 && !p.position) std::abort();
    if (p.position && !p.position->allFinite()) std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // An 8×8 grid of unit squares' corners in z = 0, as in fuzz_landmarks_reader.cpp.
  static const th::Mesh mesh = th::test::gridMesh(7, 7);
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    checkMarked(th::parseLandmarksJson(text, "fuzz.json", mesh.vertexCount()), mesh.vertexCount());
  } catch (const th::InputError&) {
  }
  try {
    th::LandmarksFormat format;
    format.featurePointsKey = true;
    format.refuseName = [](const std::string& n) -> std::string {
      return n.size() > 5 ? "is too long" : "";
    };
    const std::vector<th::MarkedPoint> points =
        th::parseLandmarksJson(text, "fuzz.json", mesh.vertexCount(), format);
    checkMarked(points, mesh.vertexCount());
    for (const th::MarkedPoint& p : points)
      if (p.name.size() > 5) std::abort();
  } catch (const th::InputError&) {
  }
  try {
    const auto slots = calibrate::parsePartialLandmarks(text, "fuzz.json", mesh);
    const auto names = calibrate::requiredLandmarkNames();
    if (slots.size() != names.size()) std::abort();
    for (size_t i = 0; i < slots.size(); ++i)
      if (slots[i] && (slots[i]->name != names[i] || !slots[i]->position.allFinite() ||
                       slots[i]->vertex >= mesh.vertexCount()))
        std::abort();
  } catch (const th::InputError&) {
  }
  return 0;
}
