// The README's main job on a fresh clone: the default face is the generic that `fit` uses, the
// fitted face loads and every low-level FAP acts on it. Plus a shared head, when present.
#include <gtest/gtest.h>

#include <cstdlib>

#include "face/face.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;

// One binding cache for both fits (same generic); written atomically by fit, so parallel ctest
// runs are safe.
std::string cacheDir() {
  return (th::test::binaryDir() / "test_tmp" / "default_face_fit_cache").string();
}

int run(const std::string& cmd) {
  return std::system((cmd + " > /dev/null 2>&1").c_str());
}

void expectAnimatable(const fs::path& folder) {
  const face::Face fitted = face::loadFace(folder);
  const faps::FaceRig rig = face::buildRig(fitted);
  for (int n = 3; n <= 68; ++n) EXPECT_TRUE(rig.active[static_cast<size_t>(n - 1)]) << "FAP " << n;
  const face::Face generic = face::loadFace(TH_DEFAULT_FACE_DIR);
  EXPECT_EQ(fitted.mesh.vertexCount(), generic.mesh.vertexCount());
  EXPECT_EQ(fitted.fdp.items.size(), generic.fdp.items.size());
}

TEST(DefaultFaceFit, FitsAWarpedPersonWithTheBuiltInGenericByDefault) {
  const fs::path dir = th::test::freshTempDir("default_face_fit_warp");
  const std::string th = TH_TALKINGHEAD_EXE;
  ASSERT_EQ(
      run(th + " warp --model " + TH_DEFAULT_FACE_DIR + " --out " + (dir / "person").string()), 0);
  // No --generic: the built-in face.
  ASSERT_EQ(run(th + " fit --input " + (dir / "person/head.obj").string() + " --landmarks " +
                (dir / "person/head.landmarks.json").string() + " --out " +
                (dir / "fitted").string() + " --cache-dir " + cacheDir() + " --no-measure --quiet"),
            0);
  expectAnimatable(dir / "fitted");
}

TEST(DefaultFaceFit, FitsASharedHead) {
  TH_REQUIRE_SHARED(obj, "heads/makehuman_base.obj");
  TH_REQUIRE_SHARED(lm, "heads/makehuman_base.landmarks.json");
  const fs::path dir = th::test::freshTempDir("default_face_fit_makehuman");
  ASSERT_EQ(run(std::string(TH_TALKINGHEAD_EXE) + " fit --generic " + TH_DEFAULT_FACE_DIR +
                " --input " + obj.string() + " --landmarks " + lm.string() + " --out " +
                (dir / "fitted").string() + " --cache-dir " + cacheDir() + " --no-measure --quiet"),
            0);
  expectAnimatable(dir / "fitted");
}

}  // namespace
