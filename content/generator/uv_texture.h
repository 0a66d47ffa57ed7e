#pragma once
// UVs and the baked skin texture of the generic head.
// Atlas (texture v up): skin in a cylindrical chart around the vertical axis through the head
// (v ∈ [0.25, 1]; seam at the back of the head, seam faces get their own UV corners); the
// ears in planar side charts, the eyeballs in two planar discs and flat swatches for teeth, tongue
// and the mouth/socket/nostril interiors in the bottom strip. Colours are baked per texel from the
// sculpt's 3-D colour function, so painting follows the surface rather than the chart.
#include <string>
#include <vector>

#include "common/mesh.h"

namespace content {

struct Texture {
  int size = 0;
  std::vector<unsigned char> rgb;  // size × size × 3, row 0 at the top (v = 1)
};

// Fills mesh.UV / mesh.FUV and returns the baked texture.
Texture assignUvAndBake(th::Mesh& mesh, const std::vector<int>& partOfVertex, int size);

void writePng(const std::string& path, const Texture& texture);

}  // namespace content
