// GPU deformation == the CPU reference deformer (faps::FaceRig::deform) on the seed face, on
// every frame of every shared FAP stream, within 1e-5 of the head height (skipped without
// ../shared).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "engine_face.h"
#include "engine_test_support.h"
#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"
#include "seed_face.h"

namespace {

namespace fs = std::filesystem;

TEST(EngineFace, GpuMatchesCpuReferenceOnEverySharedStream) {
  TH_REQUIRE_SHARED(sm, "standardizeme");
  TH_REQUIRE_SHARED(fapDir, "faps");
  const face::Face face = face::loadFace(th::test::writeSeedFaceFolder("engine_face_eq", sm));
  const faps::FaceRig rig = face::buildRig(face);
  app::EngineFaceOptions eo;
  eo.loadTexture = false;
  const engine::DeformableMesh mesh = app::toDeformableMesh(face, rig, eo);
  const engine::Box box = app::faceBox(rig);
  const double headHeight = box.max[1] - box.min[1];
  ASSERT_GT(headHeight, 0);
  TH_MAKE_RENDERER(r, 64, 64);
  r->setMesh(mesh);

  std::vector<fs::path> streams;
  for (const auto& e : fs::directory_iterator(fapDir))
    if (e.path().extension() == ".fap") streams.push_back(e.path());
  std::sort(streams.begin(), streams.end());
  ASSERT_GE(streams.size(), 3u);
  faps::FapReadOptions ro;
  ro.allowFractional = true;
  ro.allowFrameCountMismatch = true;
  int frames = 0;
  double worstMotion = 0;
  th::MatX3d cpu;
  for (const fs::path& path : streams) {
    const auto resolved = faps::resolveFrames(faps::readFap(path, ro));
    double worst = 0;
    for (size_t i = 0; i < resolved.size(); ++i) {
      const auto values = faps::lowLevelValues(resolved[i]);
      rig.deform(values, cpu);
      const std::vector<float> gpu = r->deform(app::frameInput(rig, values));
      ASSERT_EQ(gpu.size(), static_cast<size_t>(cpu.size()));
      for (int v = 0; v < cpu.rows(); ++v)
        for (int c = 0; c < 3; ++c) {
          worst = std::max(worst, std::abs(gpu[3 * static_cast<size_t>(v) + c] - cpu(v, c)));
          worstMotion = std::max(worstMotion, std::abs(cpu(v, c) - rig.neutral(v, c)));
        }
      ++frames;
    }
    std::cout << path.filename().string() << ": " << resolved.size()
              << " frames, max |GPU − CPU| / head height = " << worst / headHeight << "\n";
    EXPECT_LT(worst, 1e-5 * headHeight) << path.filename() << ": max |GPU − CPU| = " << worst;
  }
  EXPECT_GT(frames, 100);
  EXPECT_GT(worstMotion, 1e-3 * headHeight);  // the streams move the face: the test can fail
  EXPECT_EQ(r->validationMessageCount(), 0);
}

}  // namespace
