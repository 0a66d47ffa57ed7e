// The built-in default face on the GPU (no ../shared needed): golden images of the neutral face
// and of two frames of the project's demo stream (a viseme of the greeting, and the smile
// with a blink and a head turn), and GPU deformation == the CPU reference rig on every frame of
// the demo stream and, when ../shared is present, of every shared stream.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "engine_face.h"
#include "engine_test_support.h"
#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"

namespace {

namespace fs = std::filesystem;

struct LoadedFace {
  face::Face face;
  faps::FaceRig rig;
  engine::Box box;
};

const LoadedFace& defaultFace() {
  static const LoadedFace f = [] {
    face::Face face = face::loadFace(face::defaultFacePath());
    faps::FaceRig rig = face::buildRig(face);
    const engine::Box box = app::faceBox(rig);
    return LoadedFace{std::move(face), std::move(rig), box};
  }();
  return f;
}

std::vector<std::array<double, faps::kFapCount>> demoFrames() {
  const auto resolved =
      faps::resolveFrames(faps::readFap(th::test::sourceDir() / "content/faps/demo.fap"));
  std::vector<std::array<double, faps::kFapCount>> out;
  for (const auto& f : resolved) out.push_back(faps::lowLevelValues(f));
  return out;
}

#define TH_REQUIRE_DEFAULT_FACE()                         \
  if (!fs::exists(face::defaultFacePath() / "face.json")) \
  GTEST_SKIP() << "no built-in face at " << face::defaultFacePath() << " (TH_WITH_CONTENT=OFF?)"

engine::Camera camera(engine::CameraPreset preset, int width, int height) {
  return engine::presetCamera(preset, defaultFace().box,
                              static_cast<float>(width) / static_cast<float>(height), 0, 1);
}

TEST(EngineGolden, DefaultFaceNeutralAndTwoDemoFrames) {
  TH_REQUIRE_DEFAULT_FACE();
  const LoadedFace& f = defaultFace();
  TH_MAKE_RENDERER(r, 256, 256);
  r->setMesh(app::toDeformableMesh(f.face, f.rig));
  const auto frames = demoFrames();
  ASSERT_EQ(frames.size(), 150u);
  const std::array<double, faps::kFapCount> neutral{};
  th::test::expectMatchesGolden(
      r->render(app::frameInput(f.rig, neutral), camera(engine::CameraPreset::Front, 256, 256)),
      "default_face_neutral_front");
  // Frame 20: a viseme of the greeting, brows up. Frame 110: the smile, head turned.
  th::test::expectMatchesGolden(r->render(app::frameInput(f.rig, frames[20]),
                                          camera(engine::CameraPreset::ThreeQuarter, 256, 256)),
                                "default_face_demo20_three_quarter");
  th::test::expectMatchesGolden(
      r->render(app::frameInput(f.rig, frames[110]), camera(engine::CameraPreset::Front, 256, 256)),
      "default_face_demo110_front");
  EXPECT_EQ(r->validationMessageCount(), 0);
}

// Every frame of `streams` deformed on the GPU and by the CPU rig; returns the worst difference
// relative to the head height.
double worstGpuCpuDifference(
    engine::Renderer& r, const faps::FaceRig& rig, double headHeight,
    const std::vector<std::vector<std::array<double, faps::kFapCount>>>& streams,
    double& worstMotion) {
  double worst = 0;
  th::MatX3d cpu;
  for (const auto& frames : streams)
    for (const auto& values : frames) {
      rig.deform(values, cpu);
      const std::vector<float> gpu = r.deform(app::frameInput(rig, values));
      if (gpu.size() != static_cast<size_t>(cpu.size())) return INFINITY;
      for (int v = 0; v < cpu.rows(); ++v)
        for (int c = 0; c < 3; ++c) {
          worst = std::max(worst, std::abs(gpu[3 * static_cast<size_t>(v) + c] - cpu(v, c)));
          worstMotion = std::max(worstMotion, std::abs(cpu(v, c) - rig.neutral(v, c)));
        }
    }
  return worst / headHeight;
}

TEST(EngineFace, DefaultFaceGpuMatchesCpuReferenceOnEveryFrame) {
  TH_REQUIRE_DEFAULT_FACE();
  const LoadedFace& f = defaultFace();
  const double headHeight = f.box.max[1] - f.box.min[1];
  ASSERT_GT(headHeight, 0);
  app::EngineFaceOptions eo;
  eo.loadTexture = false;
  TH_MAKE_RENDERER(r, 64, 64);
  r->setMesh(app::toDeformableMesh(f.face, f.rig, eo));

  std::vector<std::vector<std::array<double, faps::kFapCount>>> streams{demoFrames()};
  const fs::path shared = th::test::sharedData("faps");
  if (fs::is_directory(shared)) {
    faps::FapReadOptions ro;
    ro.allowFractional = true;
    ro.allowFrameCountMismatch = true;
    std::vector<fs::path> paths;
    for (const auto& e : fs::directory_iterator(shared))
      if (e.path().extension() == ".fap") paths.push_back(e.path());
    std::sort(paths.begin(), paths.end());
    for (const fs::path& p : paths) {
      std::vector<std::array<double, faps::kFapCount>> frames;
      for (const auto& fr : faps::resolveFrames(faps::readFap(p, ro)))
        frames.push_back(faps::lowLevelValues(fr));
      streams.push_back(std::move(frames));
    }
  } else {
    std::cout << "[ SKIPPED  ] the shared streams (no ../shared): demo stream only\n";
  }
  double worstMotion = 0;
  const double worst = worstGpuCpuDifference(*r, f.rig, headHeight, streams, worstMotion);
  std::cout << streams.size() << " streams: max |GPU − CPU| / head height = " << worst << "\n";
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(worstMotion, 1e-3 * headHeight);  // the streams move the face: the test can fail
  EXPECT_EQ(r->validationMessageCount(), 0);
}

}  // namespace
