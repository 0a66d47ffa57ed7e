#include "face/texture_transfer.h"

#include "common/error.h"

namespace face {

TransferredTexture transferTexture(const Face& generic, const th::MatX3d& fittedV,
                                   const th::Mesh& input, const th::MeshColour& colour,
                                   double headHeight, int size) {
  th::Mesh target = generic.mesh;
  target.V = fittedV;
  int components = 0;
  const std::vector<int> label =
      th::connectedComponents(target.vertexCount(), target.F, &components);
  std::vector<bool> takes(static_cast<size_t>(target.F.rows()));
  for (Eigen::Index f = 0; f < target.F.rows(); ++f)
    takes[static_cast<size_t>(f)] = label[static_cast<size_t>(target.F(f, 0))] == 0;
  // The generic's own texture is the fallback; without one, a neutral mid grey.
  th::Rgba8Image fallback{1, 1, {128, 128, 128, 255}};
  if (generic.manifest.texture) fallback = th::readImageFile(*generic.manifest.texture);
  calibrate::BakeOptions o;
  o.size = size;
  o.maxDistance = kCoverage * headHeight;
  o.blendTexels = std::max(2.0, size / 170.0);  // 12 texels at 2048²
  o.dilateTexels = std::max(2, size / 256);
  const calibrate::ColourSource source{
      &input, colour.texture.width > 0 ? &colour.texture : nullptr,
      colour.vertexColours.rows() > 0 ? &colour.vertexColours : nullptr};
  calibrate::BakeResult baked = calibrate::bakeTexture(target, takes, source, fallback, o);
  TransferredTexture out;
  out.image = std::move(baked.image);
  out.report.baked = true;
  out.report.source = colour.origin;
  out.report.size = size;
  out.report.skinTexels = baked.texelsInAtlas;
  out.report.coveredFraction = baked.coveredFraction();
  out.report.rule =
      "the generic's largest component (its skin) takes the input's colour where its surface lies "
      "within " +
      std::to_string(kCoverage * 100).substr(0, 3) +
      " % of the head height of the input; the rest (eyeballs, teeth, tongue, mouth bag, "
      "uncovered neck) keeps the generic's texture, blended over " +
      std::to_string(static_cast<int>(o.blendTexels)) + " texels";
  return out;
}

nlohmann::json TextureTransferReport::toJson() const {
  if (!baked) return {{"source", "the generic's texture"}, {"why", why}};
  return {{"source", source},
          {"size", size},
          {"skin_texels", skinTexels},
          {"covered_fraction", coveredFraction},
          {"rule", rule}};
}

}  // namespace face
