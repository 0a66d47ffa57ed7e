// bench_engine: headless frame rate and deformation time (not a test; prints figures).
//   bench_engine [--frames N] [--face FACE_FOLDER] [--fap STREAM] [--msaa 1|4]
// Full frame = write frame params + deformation + normals + MSAA render + resolve + readback
// (one submit, waited), PNG encoding excluded. Deformation: the GPU pass alone (deform +
// normals + readback of positions) vs the CPU reference (faps::FaceRig::deform).
// Uses the seed face from ../shared when present, else a synthetic sphere of similar size.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "engine/renderer.h"
#include "engine_face.h"
#include "face/face.h"
#include "faps/fap_stream.h"
#include "faps/high_level.h"

namespace {

using Clock = std::chrono::steady_clock;

double medianMs(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

double processCpuMs() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 +
         (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-3;
}

// CPU time (all threads, user + sys) per call of the last timeEach: robust to other processes
// sharing the machine, unlike wall time; wall ≈ CPU / threads when nothing else runs.
double g_cpuMsPerCall = 0;

template <class F>
std::vector<double> timeEach(int n, F&& f) {
  std::vector<double> ms;
  f(0);  // warm-up: lavapipe compiles shaders at first use
  const double cpu0 = processCpuMs();
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    f(i + 1);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  g_cpuMsPerCall = (processCpuMs() - cpu0) / n;
  return ms;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 60;
  int samples = 4;
  std::string facePath = std::string(TH_SOURCE_DIR) + "/content/standardizeme";
  std::string fapPath = std::string(TH_SHARED_DIR) + "/data/faps/xface_joy.fap";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--frames"))
      frames = std::max(5, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--face"))
      facePath = argv[i + 1];
    else if (!std::strcmp(argv[i], "--fap"))
      fapPath = argv[i + 1];
    else if (!std::strcmp(argv[i], "--msaa"))
      samples = std::atoi(argv[i + 1]);
  }
  try {
    const face::Face face = face::loadFace(facePath);
    const faps::FaceRig rig = face::buildRig(face);
    const engine::DeformableMesh mesh = app::toDeformableMesh(face, rig);
    const auto resolved = faps::resolveFrames(faps::readFap(fapPath));
    std::vector<engine::FrameInput> inputs;
    std::vector<std::array<double, faps::kFapCount>> values;
    for (const auto& r : resolved) {
      values.push_back(faps::lowLevelValues(r));
      inputs.push_back(app::frameInput(rig, values.back()));
    }
    size_t pairs = 0;  // (vertex, coefficient) pairs with a non-zero displacement
    for (size_t e = 0; e + 2 < mesh.basis.size(); e += 3)
      pairs += mesh.basis[e] != 0.0f || mesh.basis[e + 1] != 0.0f || mesh.basis[e + 2] != 0.0f;
    std::printf(
        "face: %s, %d vertices, %d triangles, basis %d coefficients, %.1f non-zero (vertex, "
        "coefficient) "
        "pairs per vertex (exact: only zero entries dropped, no truncation)\n",
        facePath.c_str(), mesh.vertexCount(), mesh.triangleCount(), mesh.coefficientCount,
        static_cast<double>(pairs) / mesh.vertexCount());
    std::printf("stream: %s, %zu frames\n", fapPath.c_str(), inputs.size());

    for (int side : {512, 1024}) {
      engine::RendererOptions o;
      o.width = o.height = side;
      o.samples = samples;
      engine::Renderer r(o);
      r.setMesh(mesh);
      const engine::Camera cam =
          engine::presetCamera(engine::CameraPreset::Front, app::faceBox(rig), 1, 0, 1);
      const auto ms = timeEach(
          frames, [&](int i) { r.render(inputs[static_cast<size_t>(i) % inputs.size()], cam); });
      const double med = medianMs(ms);
      std::printf(
          "full frame %4d²  (%s, MSAA %dx): median %.2f ms = %.0f fps wall; %.2f ms CPU (all "
          "threads)\n",
          side, r.device().name.c_str(), samples, med, 1000.0 / med, g_cpuMsPerCall);
      if (side == 512) {
        const auto gpu = timeEach(
            frames, [&](int i) { r.deform(inputs[static_cast<size_t>(i) % inputs.size()]); });
        const double gpuCpu = g_cpuMsPerCall;
        th::MatX3d out;
        const auto cpu = timeEach(frames, [&](int i) {
          rig.deform(values[static_cast<size_t>(i) % values.size()], out);
        });
        std::printf(
            "deformation per frame: GPU pass (deform + normals, submit + wait + readback) %.3f ms "
            "wall "
            "(%.3f ms CPU); CPU reference (FaceRig::deform, dense double, 1 thread) %.3f ms\n",
            medianMs(gpu), gpuCpu, medianMs(cpu));
      }
    }
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    std::printf("peak resident memory of this process: %.0f MB\n", ru.ru_maxrss / 1024.0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_engine: %s\n", e.what());
    return 1;
  }
  return 0;
}
