// `talkinghead measure A.obj B.obj [--json]`: one-sided A→B and B→A distances and the
// two-sided Hausdorff distance, sampled like MeshLab's Hausdorff filter (calibrate/measure.h),
// also as % of A's head height (top of head to 2.1 with --landmarks, else A's bounding-box
// height, or --height).
#include <iostream>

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

void registerMeasureCommand(CLI::App& cli) {
  CLI::App* cmd = cli.add_subcommand(
      "measure", "Surface distances between two meshes (MeshLab-style Hausdorff)");
  static std::string a, b, landmarks;
  static bool json = false, noEdges = false, noFaces = false;
  static long long samples = 0;
  static double height = 0;
  cmd->add_option("A", a, "first mesh (OBJ, glTF or GLB)")->required();
  cmd->add_option("B", b, "second mesh (OBJ, glTF or GLB)")->required();
  cmd->add_flag("--json", json, "machine-readable output");
  cmd->add_option("--samples", samples,
                  "edge and face samples each (default: the sampled mesh's vertex count)")
      ->check(FiniteRange(0, 1e9));
  cmd->add_flag("--no-edges", noEdges, "do not sample edges");
  cmd->add_flag("--no-faces", noFaces, "do not sample faces");
  cmd->add_option("--landmarks", landmarks, "A's landmarks: percentages of top of head to 2.1");
  cmd->add_option("--height", height, "reference height for the percentages (model units of A)")
      ->check(FiniteRange(0, 1e12));
  cmd->callback([] {
    const th::Mesh A = th::readMesh(a), B = th::readMesh(b);
    if (samples < 0) throw th::InputError("--samples", 0, "must be ≥ 0");
    calibrate::SamplingOptions o;
    o.samples = samples;
    o.edges = !noEdges;
    o.faces = !noFaces;
    double h = height;
    std::string source = "--height";
    if (h <= 0 && !landmarks.empty()) {
      h = calibrate::headHeight(A.V, calibrate::readLandmarks(landmarks, A));
      source = "top of head to 2.1 (" + landmarks + ")";
    }
    if (h <= 0) {
      h = th::boundingBox(A.V).extent().y();
      source = "bounding-box height of A";
    }
    const calibrate::HausdorffDistance d = calibrate::hausdorffDistance(A, B, o);
    nlohmann::json j = face::measureJson(d, h, source);
    j["a"] = a;
    j["b"] = b;
    if (json) {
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
