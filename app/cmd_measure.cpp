// `talkinghead measure A.obj B.obj [--json]`: one-sided A→B and B→A distances and the
// two-sided Hausdorff distance, sampled like MeshLab's Hausdorff filter (calibrate/measure.h),
// also as % of A's head height (top of head to 2.1 with --landmarks, else A's bounding-box
// height, or --height).
#include <iostream>
#include <memory>

#include "calibrate/fit.h"
#include "calibrate/measure.h"
#include "cli_checks.h"
#include "commands.h"
#include "common/error.h"
#include "common/gltf_io.h"
#include "common/json_file.h"
#include "common/obj_io.h"
#include "face/measure_json.h"

namespace app {
namespace {

struct MeasureArgs {
  std::string a, b, landmarks;  // the meshes A and B, A's landmarks
  bool json = false, noEdges = false, noFaces = false;
  long long samples = 0;
  double height = 0;
};

void registerMeasureCommand(CLI::App& cli) {
  CLI::App* cmd = cli.add_subcommand(
      "measure", "Surface distances between two meshes (MeshLab-style Hausdorff)");
  auto m = std::make_shared<MeasureArgs>();  // owned by the callback
  cmd->add_option("A", m->a, "first mesh (OBJ, glTF or GLB)")->required();
  cmd->add_option("B", m->b, "second mesh (OBJ, glTF or GLB)")->required();
  cmd->add_flag("--json", m->json, "machine-readable output");
  cmd->add_option("--samples", m->samples,
                  "edge and face samples each (default: the sampled mesh's vertex count)")
      ->check(FiniteRange(0, 1e9));
  cmd->add_flag("--no-edges", m->noEdges, "do not sample edges");
  cmd->add_flag("--no-faces", m->noFaces, "do not sample faces");
  cmd->add_option("--landmarks", m->landmarks, "A's landmarks: percentages of top of head to 2.1");
  cmd->add_option("--height", m->height, "reference height for the percentages (model units of A)")
      ->check(FiniteRange(0, 1e12));
  cmd->callback([m] {
    const th::Mesh A = th::readMesh(m->a), B = th::readMesh(m->b);
    if (m->samples < 0) throw th::InputError("--samples", 0, "must be ≥ 0");
    calibrate::SamplingOptions o;
    o.samples = m->samples;
    o.edges = !m->noEdges;
    o.faces = !m->noFaces;
    double h = m->height;
    std::string source = "--height";
    if (h <= 0 && !m->landmarks.empty()) {
      h = calibrate::headHeight(A.V, calibrate::readLandmarks(m->landmarks, A));
      source = "top of head to 2.1 (" + m->landmarks + ")";
    }
    if (h <= 0) {
      h = th::boundingBox(A.V).extent().y();
      source = "bounding-box height of A";
    }
    const calibrate::HausdorffDistance d = calibrate::hausdorffDistance(A, B, o);
    nlohmann::json j = face::measureJson(d, h, source);
    j["a"] = m->a;
    j["b"] = m->b;
    if (m->json) {
      std::cout << th::dumpJson(j) << "\n";
      return;
    }
    auto line = [&](const char* name, const calibrate::OneSidedDistance& s) {
      std::cout << name << ": samples " << s.samples << "  min " << s.min << "  max " << s.max
                << " (" << 100 * s.max / h << "%)  mean " << s.mean << " (" << 100 * s.mean / h
                << "%)  rms " << s.rms << "\n";
    };
    line("A→B", d.ab);
    line("B→A", d.ba);
    std::cout << "Hausdorff: " << d.hausdorff << " (" << 100 * d.hausdorff / h << "% of " << source
              << " " << h << ")\n";
  });
}

const CommandRegistrar kRegistrar(60, registerMeasureCommand);
}  // namespace

}  // namespace app
