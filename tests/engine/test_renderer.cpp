// Headless engine tests on the synthetic mesh (no ../shared needed): GPU deformation equals
// the DeformableMesh contract computed on the CPU, golden images, zero validation messages.
#include <gtest/gtest.h>

#include "common/error.h"

#include <algorithm>
#include <cmath>

#include "engine/camera.h"
#include "engine_test_support.h"
#include "synthetic_mesh.h"

namespace {

using th::test::cpuDeform;
using th::test::syntheticFrame;
using th::test::syntheticMesh;

double maxError(const std::vector<float>& gpu, const std::vector<double>& cpu) {
  EXPECT_EQ(gpu.size(), cpu.size());
  double e = 0;
  for (size_t i = 0; i < std::min(gpu.size(), cpu.size()); ++i)
    e = std::max(e, std::abs(gpu[i] - cpu[i]));
  return e;
}

engine::Box sphereBox() {
  return {{-1, -1, -1}, {1, 1, 1}};
}

TEST(EngineRenderer, GpuDeformationMatchesTheContract) {
  TH_MAKE_RENDERER(r);
  const engine::DeformableMesh mesh = syntheticMesh();
  r->setMesh(mesh);
  for (int which = 0; which < 3; ++which) {
    const engine::FrameInput f = syntheticFrame(which);
    const double e = maxError(r->deform(f), cpuDeform(mesh, f));
    EXPECT_LT(e, 1e-5 * 2.0) << "frame " << which;  // head height 2
  }
  // The frames really move vertices (otherwise the comparison above proves nothing).
  const auto moved = cpuDeform(mesh, syntheticFrame(1));
  double largest = 0;
  for (size_t i = 0; i < moved.size(); ++i)
    largest = std::max(largest, std::abs(moved[i] - mesh.rest[i]));
  EXPECT_GT(largest, 0.1);
  EXPECT_EQ(r->validationMessageCount(), 0);
}

TEST(EngineRenderer, ControlMapReproducesRestAndFollowsTheControlPoints) {
  TH_MAKE_RENDERER(r);
  engine::DeformableMesh mesh = syntheticMesh(8, 12);
  // Control points: the 8 corners of [-1,1]^3 with trilinear weights (linear precision).
  std::vector<float> cage;
  for (int c = 0; c < 8; ++c)
    cage.insert(cage.end(), {c & 1 ? 1.f : -1.f, c & 2 ? 1.f : -1.f, c & 4 ? 1.f : -1.f});
  mesh.controlPointCount = 8;
  mesh.controlMap.offsets.push_back(0);
  for (int i = 0; i < mesh.vertexCount(); ++i) {
    const float t[3] = {(mesh.rest[3 * i] + 1) / 2, (mesh.rest[3 * i + 1] + 1) / 2,
                        (mesh.rest[3 * i + 2] + 1) / 2};
    for (uint32_t c = 0; c < 8; ++c) {
      const float w =
          (c & 1 ? t[0] : 1 - t[0]) * (c & 2 ? t[1] : 1 - t[1]) * (c & 4 ? t[2] : 1 - t[2]);
      if (w == 0.0f) continue;
      mesh.controlMap.columns.push_back(c);
      mesh.controlMap.values.push_back(w);
    }
    mesh.controlMap.offsets.push_back(static_cast<uint32_t>(mesh.controlMap.columns.size()));
  }
  r->setMesh(mesh);
  r->setControlPoints(cage);
  const engine::FrameInput neutral;
  std::vector<double> rest(mesh.rest.begin(), mesh.rest.end());
  EXPECT_LT(maxError(r->deform(neutral), rest), 1e-5);
  std::vector<float> moved = cage;
  moved[0] -= 0.5f;
  moved[7 * 3 + 1] += 0.7f;
  r->setControlPoints(moved);
  EXPECT_LT(maxError(r->deform(syntheticFrame(2)), cpuDeform(mesh, syntheticFrame(2), &moved)),
            2e-5);
  EXPECT_THROW(r->setControlPoints({1.0f, 2.0f}), std::logic_error);
  EXPECT_EQ(r->validationMessageCount(), 0);
}

TEST(EngineRenderer, RejectsInconsistentMeshes) {
  TH_MAKE_RENDERER(r);
  engine::DeformableMesh bad = syntheticMesh(4, 6);
  bad.triangles.push_back(1u << 30);
  bad.triangles.push_back(0);
  bad.triangles.push_back(0);
  EXPECT_THROW(r->setMesh(bad), std::logic_error);
  bad = syntheticMesh(4, 6);
  bad.basis.pop_back();
  EXPECT_THROW(r->setMesh(bad), std::logic_error);
  bad = syntheticMesh(4, 6);
  bad.skinBone[0] = 5;  // only 2 bones
  EXPECT_THROW(r->setMesh(bad), std::logic_error);
}

TEST(EngineRenderer, RenderingIsDeterministicAndShowsTheMesh) {
  TH_MAKE_RENDERER(r, 128, 96);
  r->setMesh(syntheticMesh());
  const engine::Camera cam = engine::orbitCamera(sphereBox(), 0, 0, 128.0f / 96.0f);
  const engine::RgbaImage a = r->render(syntheticFrame(1), cam);
  const engine::RgbaImage b = r->render(syntheticFrame(1), cam);
  ASSERT_EQ(a.width, 128);
  ASSERT_EQ(a.height, 96);
  EXPECT_EQ(a.pixels, b.pixels);
  // The corner is background, the centre is the lit mesh.
  const auto px = [&](int x, int y, int c) {
    return int(a.pixels[(static_cast<size_t>(y) * 128 + x) * 4 + c]);
  };
  EXPECT_NEAR(px(0, 0, 0), std::lround(0.16 * 255), 2);
  EXPECT_GT(px(64, 48, 0), px(0, 0, 0) + 40);
  const engine::RgbaImage c = r->render(syntheticFrame(2), cam);
  EXPECT_NE(a.pixels, c.pixels);
  EXPECT_EQ(r->validationMessageCount(), 0);
}

// Two frames in flight (submit/collect, double-buffered readback) give exactly the images of
// one-at-a-time rendering, in submission order, with zero validation messages; misuse is a
// logic_error, not a hang.
TEST(EngineRenderer, PipelinedFramesEqualOneAtATime) {
  TH_MAKE_RENDERER(r, 96, 80);
  r->setMesh(syntheticMesh());
  const engine::Camera cam = engine::orbitCamera(sphereBox(), 20, 10, 96.0f / 80.0f);
  std::vector<std::vector<uint8_t>> single;
  for (int f = 0; f < 6; ++f) single.push_back(r->render(syntheticFrame(f), cam).pixels);
  EXPECT_NE(single[1], single[4]);
  std::vector<std::vector<uint8_t>> piped;
  r->submit(syntheticFrame(0), cam);
  for (int f = 0; f < 6; ++f) {
    if (f + 1 < 6) r->submit(syntheticFrame(f + 1), cam);
    EXPECT_EQ(r->framesInFlight(), f + 1 < 6 ? 2 : 1);
    piped.push_back(r->collect().pixels);
  }
  for (int f = 0; f < 6; ++f)
    EXPECT_EQ(piped[static_cast<size_t>(f)], single[static_cast<size_t>(f)]) << f;
  EXPECT_THROW(r->collect(), std::logic_error);
  r->submit(syntheticFrame(0), cam);
  r->submit(syntheticFrame(1), cam);
  EXPECT_THROW(r->submit(syntheticFrame(2), cam), std::logic_error);
  EXPECT_THROW(r->render(syntheticFrame(2), cam), std::logic_error);
  EXPECT_EQ(r->collect().pixels, single[0]);
  EXPECT_EQ(r->collect().pixels, single[1]);
  EXPECT_EQ(r->validationMessageCount(), 0);
}

TEST(EngineRenderer, ResizeChangesTheImage) {
  TH_MAKE_RENDERER(r, 64, 64);
  r->setMesh(syntheticMesh(6, 8));
  r->resize(100, 40);
  const engine::RgbaImage& img = r->render({}, engine::orbitCamera(sphereBox(), 0, 0, 2.5f));
  EXPECT_EQ(img.width, 100);
  EXPECT_EQ(img.height, 40);
  EXPECT_THROW(r->resize(0, 10), std::logic_error);
  EXPECT_EQ(r->validationMessageCount(), 0);
}

// Parts: hiding draws only the rest; a frozen part's layer is reused (not redrawn) while the
// camera stays, and the reused frame equals a full redraw when the promise holds.
void checkPartsAndFrozenLayer(int samples) {
  TH_MAKE_RENDERER(r, 96, 96, samples);
  engine::DeformableMesh mesh = syntheticMesh();
  const auto half = static_cast<uint32_t>(mesh.triangleCount() / 2);
  mesh.parts = {{0, half}, {half, static_cast<uint32_t>(mesh.triangleCount()) - half}};
  r->setMesh(mesh);
  const engine::Camera cam = engine::orbitCamera(sphereBox(), 30, 10, 1.0f);
  const engine::FrameInput still = syntheticFrame(0), moved = syntheticFrame(1);
  const engine::RgbaImage full = r->render(still, cam), fullMoved = r->render(moved, cam);
  ASSERT_GT(engine::compareImages(full, fullMoved, 8).fractionAbove, 0.01);  // the frames differ

  r->setVisibleParts(0u);
  const engine::RgbaImage none = r->render(still, cam);
  EXPECT_EQ(engine::compareImages(none, r->render(still, cam), 0).maxChannelDiff, 0);
  for (size_t i = 0; i < none.pixels.size(); i += 4)
    ASSERT_NEAR(none.pixels[i], std::lround(0.16 * 255), 1)
        << "pixel " << i / 4 << " is not background";
  r->setVisibleParts(0b01u);
  const engine::RgbaImage firstHalf = r->render(still, cam);
  EXPECT_GT(engine::compareImages(firstHalf, full, 8).fractionAbove, 0.01);
  EXPECT_GT(engine::compareImages(firstHalf, none, 8).fractionAbove, 0.01);
  r->setVisibleParts(~0u);

  r->setFrozenParts(0b10u);
  const engine::RgbaImage captured = r->render(still, cam), reused = r->render(still, cam);
  EXPECT_LE(engine::compareImages(captured, full, 2).fractionAbove, 0.001);
  EXPECT_LE(engine::compareImages(reused, full, 2).fractionAbove, 0.001);
  // Breaking the promise shows the layer is really reused: part 1 stays where it was.
  const engine::RgbaImage stale = r->render(moved, cam);
  EXPECT_GT(engine::compareImages(stale, fullMoved, 8).fractionAbove, 0.005);
  r->invalidateFrozenParts();
  EXPECT_LE(engine::compareImages(r->render(moved, cam), fullMoved, 2).fractionAbove, 0.001);
  // Another camera redraws the layer.
  const engine::Camera other = engine::orbitCamera(sphereBox(), -40, 0, 1.0f);
  const engine::RgbaImage frozenOther = r->render(moved, other);
  r->setFrozenParts(0u);
  EXPECT_LE(engine::compareImages(frozenOther, r->render(moved, other), 2).fractionAbove, 0.001);
  EXPECT_EQ(r->validationMessageCount(), 0);
}

TEST(EngineRenderer, PartsHideAndFrozenLayerMatchesAFullRedrawMsaa1) {
  checkPartsAndFrozenLayer(1);
}
TEST(EngineRenderer, PartsHideAndFrozenLayerMatchesAFullRedrawMsaa4) {
  checkPartsAndFrozenLayer(4);
}

TEST(EngineRenderer, RejectsOverlappingParts) {
  TH_MAKE_RENDERER(r);
  engine::DeformableMesh mesh = syntheticMesh(4, 6);
  mesh.parts = {{0, 10}, {5, 3}};
  EXPECT_THROW(r->setMesh(mesh), std::logic_error);
  mesh.parts = {{0, static_cast<uint32_t>(mesh.triangleCount()) + 1}};
  EXPECT_THROW(r->setMesh(mesh), std::logic_error);
}

TEST(EngineGolden, SyntheticNeutralFront) {
  TH_MAKE_RENDERER(r);
  r->setMesh(syntheticMesh());
  th::test::expectMatchesGolden(
      r->render(syntheticFrame(0),
                engine::presetCamera(engine::CameraPreset::Front, sphereBox(), 1, 0, 1)),
      "synthetic_neutral_front");
  EXPECT_EQ(r->validationMessageCount(), 0);
}

TEST(EngineGolden, SyntheticFramesThreeQuarterAndProfile) {
  TH_MAKE_RENDERER(r);
  r->setMesh(syntheticMesh());
  th::test::expectMatchesGolden(
      r->render(syntheticFrame(1),
                engine::presetCamera(engine::CameraPreset::ThreeQuarter, sphereBox(), 1, 0, 1)),
      "synthetic_frame1_three_quarter");
  th::test::expectMatchesGolden(
      r->render(syntheticFrame(2),
                engine::presetCamera(engine::CameraPreset::Profile, sphereBox(), 1, 0, 1)),
      "synthetic_frame2_profile");
  EXPECT_EQ(r->validationMessageCount(), 0);
}

TEST(EngineImage, CompareFindsDifferencesAndSizeMismatch) {
  engine::RgbaImage a{4, 2, std::vector<uint8_t>(32, 100)}, b = a;
  b.pixels[5] = 130;  // pixel 1, green
  const engine::ImageDiff d = engine::compareImages(a, b, 10);
  EXPECT_EQ(d.maxChannelDiff, 30);
  EXPECT_DOUBLE_EQ(d.fractionAbove, 1.0 / 8.0);
  EXPECT_EQ(d.diff.pixels[5], 120);
  EXPECT_TRUE(engine::compareImages(a, engine::RgbaImage{2, 2, std::vector<uint8_t>(16, 0)}, 10)
                  .sizeMismatch);
}

TEST(EngineImage, PngRoundTripAndDownscale) {
  const auto dir = th::test::freshTempDir("engine_png");
  engine::RgbaImage a{5, 3, {}};
  for (int i = 0; i < 60; ++i) a.pixels.push_back(static_cast<uint8_t>(i * 4));
  engine::writePng(dir / "a.png", a);
  const engine::RgbaImage b = engine::readPng(dir / "a.png");
  EXPECT_EQ(b.width, 5);
  EXPECT_EQ(b.pixels, a.pixels);
  EXPECT_THROW(engine::readPng(dir / "missing.png"), th::InputError);
  engine::RgbaImage big{8, 4, std::vector<uint8_t>(128, 200)};
  engine::downscaleToFit(big, 2);
  EXPECT_EQ(big.width, 2);
  EXPECT_EQ(big.height, 1);
  EXPECT_EQ(big.pixels[0], 200);
}

TEST(EngineCamera, FramesTheBoxAndOrbits) {
  const engine::Box box{{-1, 0, -1}, {1, 2, 1}};
  const engine::Camera front = engine::orbitCamera(box, 0, 0, 1);
  EXPECT_NEAR(front.position[0], 0, 1e-5);
  EXPECT_GT(front.position[2], 2);  // in front of the +z face
  EXPECT_NEAR(front.position[1], 1, 1e-5);
  const engine::Camera profile = engine::presetCamera(engine::CameraPreset::Profile, box, 1, 0, 1);
  EXPECT_GT(profile.position[0], 2);
  EXPECT_NEAR(profile.position[2], 0, 1e-4);
  // Every box corner projects inside the view.
  for (int c = 0; c < 8; ++c) {
    const float p[4] = {box.min[0] + 2.0f * (c & 1), box.min[1] + 2.0f * ((c >> 1) & 1),
                        box.min[2] + 2.0f * ((c >> 2) & 1), 1};
    float clip[4] = {0, 0, 0, 0};
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) clip[r] += front.viewProj[static_cast<size_t>(k * 4 + r)] * p[k];
    EXPECT_LT(std::abs(clip[0] / clip[3]), 1.0f);
    EXPECT_LT(std::abs(clip[1] / clip[3]), 1.0f);
    EXPECT_GT(clip[2] / clip[3], 0.0f);
    EXPECT_LT(clip[2] / clip[3], 1.0f);
  }
  const engine::Camera half = engine::presetCamera(engine::CameraPreset::Orbit, box, 1, 50, 100);
  EXPECT_LT(half.position[2], 0);  // behind after half a turn
  try {
    engine::parseCameraPreset("top", "--camera");
    FAIL() << "'top' parsed";
  } catch (const th::InputError& e) {
    EXPECT_EQ(e.file(), "--camera");
  }
}

}  // namespace
