#pragma once
// Texture transfer from a coloured input head onto the fitted face's own UV layout ("the
// head's own texture"): for every texel of the target's UV atlas, the point it covers on
// the fitted surface is projected to the closest point of the input surface, and the input's
// colour there (bilinear in its texture, or interpolated vertex colours) becomes the texel's.
// Texels the input cannot colour — outside the faces chosen to take colour (eyeballs, teeth,
// mouth interior), or whose surface point lies farther than `maxDistance` from the input — keep
// the fallback (the generic's own texture), blended across the border over `blendTexels`; the
// atlas' seams are dilated so that bilinear filtering never reads an unbaked texel.
//
// Shapes and units: meshes as th::Mesh (V #V×3 model units, F #F×3, UV #UV×2 in [0, 1] with v
// up as in OBJ, FUV #F×3; the source's UVs wrap outside [0, 1]); images row-major, top row first
// (as PNG), 4 bytes per texel (RGBA). Everything is GPU-free and deterministic (the same bytes for
// the same inputs).
#include <cstdint>
#include <string>
#include <vector>

#include "common/image_file.h"
#include "common/mesh.h"

namespace calibrate {

using Rgba8Image = th::Rgba8Image;

// Where the input's colour comes from: a texture through the mesh's UVs, or one colour per
// vertex (#V×3 in [0, 1]); exactly one of the two.
struct ColourSource {
  const th::Mesh* mesh = nullptr;
  const Rgba8Image* texture = nullptr;        // with mesh->UV / FUV
  const th::MatX3d* vertexColours = nullptr;  // #mesh->V × 3
};

struct BakeOptions {
  int size = 2048;          // the baked texture is size × size
  double maxDistance = 0;   // model units; > 0 required (e.g. 1 % of the head height)
  int dilateTexels = 8;     // how far colour is pushed past the atlas' islands
  double blendTexels = 12;  // width of the blend into the fallback at the coverage border
};

struct BakeResult {
  Rgba8Image image;
  int texelsInAtlas = 0;  // texels inside some target face that takes colour
  int texelsCovered = 0;  // of those, coloured from the input
  double coveredFraction() const {
    return texelsInAtlas > 0 ? static_cast<double>(texelsCovered) / texelsInAtlas : 0.0;
  }
};

// Preconditions: target.hasUV(); takesColour has one entry per target face; the source is
// valid (checkColourSource); fallback has a positive size (it is resampled to options.size).
BakeResult bakeTexture(const th::Mesh& target, const std::vector<bool>& takesColour,
                       const ColourSource& source, const Rgba8Image& fallback,
                       const BakeOptions& options);

// Throws th::InputError(file, 0, why, field) when the source cannot be baked from: no UVs on
// some face, a UV that is not finite or beyond ±1e4 (UVs outside [0, 1] wrap, as the REPEAT
// sampler of glTF and the engine does), an empty texture or one larger than 16384², vertex
// colours of the wrong count or outside [0, 1].
void checkColourSource(const ColourSource& source, const std::string& file);

// Colour fidelity between two images of equal size over the texels where mask is non-zero
// (RGB only): PSNR in dB (infinity when equal) and the mean SSIM of 8×8 windows (luma, the
// constants of Wang et al. 2004) whose texels are all masked.
struct ImageFidelity {
  double psnr = 0;
  double ssim = 0;
  int texels = 0;
};
ImageFidelity compareMasked(const Rgba8Image& a, const Rgba8Image& b,
                            const std::vector<std::uint8_t>& mask);

}  // namespace calibrate
