#pragma once
// Surface-to-surface distances as MeshLab's "Hausdorff Distance" filter computes them
// (filter_sampling, with vertex, edge and face sampling on): points sampled on A — every
// vertex, `samples` points spread uniformly along A's edges by length, and `samples` Monte-Carlo
// points on A's faces by area — each at its exact distance to B's surface (point–triangle
// distance through a BVH, no distance cap). Min, max, mean and RMS are over all samples.
#include <cstdint>

#include "common/mesh.h"

namespace calibrate {

struct SamplingOptions {
  bool vertices = true, edges = true, faces = true;
  long long samples = 0;   // per edge/face sampler; 0 → A's vertex count (MeshLab's default)
  std::uint64_t seed = 1;  // face sampling is random but reproducible
};

struct OneSidedDistance {
  long long samples = 0;
  double min = 0, max = 0, mean = 0, rms = 0;  // model units
};

struct HausdorffDistance {
  OneSidedDistance ab, ba;  // A→B: samples on A, distance to B
  double hausdorff = 0;     // max(ab.max, ba.max)
};

OneSidedDistance oneSidedDistance(const th::Mesh& A, const th::Mesh& B,
                                  const SamplingOptions& options = {});
HausdorffDistance hausdorffDistance(const th::Mesh& A, const th::Mesh& B,
                                    const SamplingOptions& options = {});

}  // namespace calibrate
