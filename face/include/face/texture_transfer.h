#pragma once
// The fitted face's own texture: bakes the input head's colour (texture or vertex
// colours, common/mesh_colour.h) into the generic's UV layout on the fitted positions
// (calibrate/texture_bake.h). Which faces take colour: the generic's largest connected
// component, its skin (eyeballs, teeth and tongue are separate components and keep the
// generic's texture); of the skin, texels whose surface point lies within kCoverage of the
// head height from the input (the mouth bag and a neck the scan lacks keep the generic's).
#include <nlohmann/json.hpp>

#include "calibrate/texture_bake.h"
#include "common/mesh_colour.h"
#include "face/face.h"

namespace face {

// A texel is coloured from the input when its point on the fitted surface is within this
// fraction of the head height of the input surface (the fit's skin is within ~1 % of it).
constexpr double kCoverage = 0.015;

// report.json "texture": where the fitted face's colour came from.
struct TextureTransferReport {
  bool baked = false;          // false: the generic's texture, for `why`
  std::string source, why;     // e.g. "map_Kd skin.jpg"; "the input carries no colour"
  int size = 0;                // the baked texture's side
  int skinTexels = 0;          // texels of the skin's atlas
  double coveredFraction = 0;  // of those, coloured from the input
  std::string rule;            // which texels take the input's colour
  nlohmann::json toJson() const;
};

struct TransferredTexture {
  th::Rgba8Image image;
  TextureTransferReport report;
};

// Preconditions: generic.mesh.hasUV(); fittedV is #generic V × 3; the colour was checked with
// calibrate::checkColourSource. headHeight > 0 in model units.
TransferredTexture transferTexture(const Face& generic, const th::MatX3d& fittedV,
                                   const th::Mesh& input, const th::MeshColour& colour,
                                   double headHeight, int size);

}  // namespace face
