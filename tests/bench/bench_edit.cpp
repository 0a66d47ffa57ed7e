// bench_edit: `talkinghead edit` while dragging a cage vertex (not a test; prints figures).
//   bench_edit [--frames N] [--size WxH] [--msaa 1|4] [--show head,fitted,cage] [--no-freeze]
// --show: the parts drawn (default: fitted,cage — the head hidden, as while judging a drag).
// --no-freeze: redraw the head every frame instead of reusing its layer (Renderer::setFrozenParts).
// Each frame = the drag's new cage columns (EditScene::cagePositions with a DragPreview, the
// CPU side of a mouse move) + setControlPoints + a full headless frame (deformation, normals,
// MSAA render, resolve, readback). The window path blits instead of reading back.
// Latency: frames between a drag event and a frame whose GPU positions show it (0: the very
// frame rendered after the event).
// Data: the seed generic (content/standardizeme/face.json) fitted to a shared head when
// ../shared exists, else the built-in face as both generic and head.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "edit_actions.h"
#include "edit_scene.h"
#include "edit_session.h"
#include "engine/renderer.h"
#include "face/face.h"
#include "face/fit_face.h"

namespace {
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
}  // namespace

int main(int argc, char** argv) {
  int frames = 120, width = 1280, height = 720, samples = 4;
  std::string show = "fitted,cage";
  bool freeze = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--no-freeze")) {
      freeze = false;
      continue;
    }
    if (i + 1 >= argc) break;
    if (!std::strcmp(argv[i], "--frames"))
      frames = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--size"))
      std::sscanf(argv[++i], "%dx%d", &width, &height);
    else if (!std::strcmp(argv[i], "--msaa"))
      samples = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--show"))
      show = argv[++i];
  }
  app::EditConfig c;
  const fs::path seed = fs::path(TH_SOURCE_DIR) / "content/standardizeme/face.json";
  const fs::path head = fs::path(TH_SHARED_DIR) / "data/heads/ict_neutral.obj";
  if (fs::exists(head) && fs::exists(seed)) {
    c.generic = seed;
    c.input = head;
    c.landmarks = fs::path(TH_SHARED_DIR) / "data/heads/ict_neutral.landmarks.json";
  } else {
    c.generic = face::defaultFacePath();
    const face::FaceManifest m = face::readFaceManifest(c.generic);
    c.input = m.mesh;
    c.landmarks = m.landmarks;
  }
  c.out = fs::temp_directory_path() / "bench_edit";
  c.cacheDir = face::defaultCacheDir();
  c.progress = true;
  const auto t0 = Clock::now();
  app::EditSession session(c);
  std::printf("generic %s: %ld vertices, cage %ld vertices; head %s: %ld vertices (setup %.1f s)\n",
              c.generic.string().c_str(), static_cast<long>(session.generic().mesh.V.rows()),
              static_cast<long>(session.binding().cage.V.rows()),
              c.input.filename().string().c_str(), static_cast<long>(session.head().V.rows()),
              ms(t0, Clock::now()) / 1e3);
  if (!session.hasFit()) {
    std::printf("the landmarks did not give a fit\n");
    return 1;
  }
  app::EditScene scene(session);
  app::EditView view;
  view.width = width;
  view.height = height;
  view.scene.head = show.find("head") != std::string::npos;
  view.scene.fitted = show.find("fitted") != std::string::npos;
  view.scene.cage = show.find("cage") != std::string::npos;
  engine::RendererOptions ro;
  ro.width = width;
  ro.height = height;
  ro.samples = samples;
  engine::Renderer renderer(ro);
  (void)scene.mesh(session, view.scene);  // the first call also builds the session's H_k rows
  auto t = Clock::now();
  const engine::DeformableMesh sceneMesh = scene.mesh(session, view.scene);
  const double buildMs = ms(t, Clock::now());
  renderer.setMesh(sceneMesh);
  renderer.setVisibleParts(app::EditScene::visibleParts(view.scene));
  if (freeze) renderer.setFrozenParts(app::EditScene::kStaticParts);
  renderer.setControlPoints(scene.cagePositions(session, view.scene));
  const double uploadMs = ms(t, Clock::now());
  std::printf(
      "device %s (%s), %dx%d, MSAA %d, showing %s; colour refresh after a commit %.1f ms (building "
      "the mesh %.1f ms, the rest setMesh)\n",
      renderer.device().name.c_str(), renderer.device().type.c_str(), width, height, samples,
      show.c_str(), uploadMs, buildMs);

  Eigen::Index j = 0;
  session.binding().H.colwise().maxCoeff().maxCoeff(&j);
  const engine::Camera camera = app::editCamera(scene, session, view);
  const engine::FrameInput frame;  // the edit scene has no basis: the cage columns carry it all
  std::vector<double> cpu, total;
  for (int f = 0; f < frames + 5; ++f) {
    const double phase = 2 * 3.14159265358979 * f / 60.0;
    const app::DragPreview drag{
        static_cast<int>(j),
        0.05 * session.headHeight() * Eigen::Vector3d(std::sin(phase), std::cos(phase), 0), false};
    const auto a = Clock::now();
    const std::vector<float> columns = scene.cagePositions(session, view.scene, drag);
    const auto b = Clock::now();
    renderer.setControlPoints(columns);
    renderer.render(frame, camera);
    const auto e = Clock::now();
    if (f >= 5) {  // warm-up
      cpu.push_back(ms(a, b));
      total.push_back(ms(a, e));
    }
  }
  std::sort(cpu.begin(), cpu.end());
  std::sort(total.begin(), total.end());
  double mean = 0;
  for (double x : total) mean += x / static_cast<double>(total.size());
  std::printf(
      "dragging, %d frames: frame median %.2f ms (%.1f fps), mean %.2f ms, p95 %.2f ms; of which "
      "the "
      "CPU cage columns median %.2f ms\n",
      frames, total[total.size() / 2], 1e3 / total[total.size() / 2], mean,
      total[std::min(total.size() - 1, total.size() * 95 / 100)], cpu[cpu.size() / 2]);

  // Latency: one drag event, then the next frame's deformed positions.
  const std::vector<float> still = renderer.deform(frame);
  const app::DragPreview drag{static_cast<int>(j),
                              Eigen::Vector3d(0, 0, 0.05 * session.headHeight()), false};
  renderer.setControlPoints(scene.cagePositions(session, view.scene, drag));
  const std::vector<float> next = renderer.deform(frame);
  double moved = 0;
  for (size_t i = 0; i < 3 * static_cast<size_t>(session.generic().mesh.V.rows()); ++i)
    moved = std::max(moved, static_cast<double>(std::abs(next[i] - still[i])));
  std::printf(
      "drag-to-frame latency: %s (max vertex motion in the first frame after the event %.4g)\n",
      moved > 0 ? "0 frames (the next frame shows it)" : "more than one frame", moved);
  return 0;
}
