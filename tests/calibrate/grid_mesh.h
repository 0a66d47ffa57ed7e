#pragma once
// A square grid mesh for the calibration tests: (n+1)×(n+1) vertices spanning size × size in the
// xy plane at height z, row-major from the origin, two triangles per cell facing +z.
#include "common/mesh.h"

namespace th::test {

inline th::Mesh gridMesh(int n, double size, double z = 0) {
  th::Mesh m;
  m.V.resize((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.V.row(j * (n + 1) + i) << size * i / n, size * j / n, z;
  m.F.resize(2 * n * n, 3);
  int f = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      m.F.row(f++) << a, b, d;
      m.F.row(f++) << a, d, c;
    }
  return m;
}

}  // namespace th::test
