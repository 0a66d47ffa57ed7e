// libFuzzer target: the landmarks reader parses or throws th::InputError; what it returns is the
// 56 points in canonical order, each on the mesh.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "calibrate/landmarks.h"
#include "common/error.h"
#include "common/point_triangle.h"

namespace {
// An 8×8 grid of unit squares' corners in z = 0 (vertex i at (i mod 8, i div 8, 0)), as in
// tests/fuzz/corpus/landmarks/grid56.json.
th::Mesh gridMesh() {
  th::Mesh m;
  m.V.resize(64, 3);
  for (int i = 0; i < 64; ++i) m.V.row(i) << i % 8, i / 8, 0;
  m.F.resize(98, 3);
  int f = 0;
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 7; ++x) {
      const int a = y * 8 + x;
      m.F.row(f++) << a, a + 1, a + 9;
      m.F.row(f++) << a, a + 9, a + 8;
    }
  return m;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const th::Mesh mesh = gridMesh();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const calibrate::Landmarks l = calibrate::parseLandmarks(text, "fuzz.json", mesh);
    if (l.points.size() != calibrate::kLandmarkCount) std::abort();
    const auto names = calibrate::requiredLandmarkNames();
    for (size_t i = 0; i < l.points.size(); ++i) {
      const calibrate::Landmark& p = l.points[i];
      if (p.name != names[i] || p.vertex < -1 || p.vertex >= mesh.vertexCount() ||
          !p.position.allFinite())
        std::abort();
      if (th::distanceToMesh(mesh.V, mesh.F, p.position) > 0.02 * std::sqrt(98.0))
        std::abort();  // the reader's own off-surface bound is 1 % of the diagonal (≈ 9.9)
    }
  } catch (const th::InputError&) {
  }
  return 0;
}
