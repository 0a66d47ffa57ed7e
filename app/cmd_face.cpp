// `talkinghead face info --model FACE [--json]`: what a face folder holds and how it will be
// animated — mesh size, feature points, FAPU measured on the face next to the FDP header's
// values (reported only), the FAPs that act on it, and every estimate or fix the rig made.
#include <iostream>
#include <memory>

#include "commands.h"
#include "common/json_file.h"
#include "face/face.h"
#include "play_options.h"

namespace app {
namespace {

struct FaceInfoArgs {
  std::string model;
  bool json = false;
  PlayOptions play;
};

void registerFaceCommands(CLI::App& cli) {
  auto a = std::make_shared<FaceInfoArgs>();  // owned by the callback
  CLI::App* face = cli.add_subcommand("face", "Inspect face folders");
  face->require_subcommand(1);
  CLI::App* info =
      face->add_subcommand("info", "Mesh, feature points, FAPU and active FAPs of a face");
  info->add_option("--model", a->model, "face folder (or its face.json)")->required();
  info->add_flag("--json", a->json, "machine-readable output");
  addPlayOptions(*info, a->play);
  info->callback([a] {
    const face::Face f = face::loadFace(a->model);
    const faps::FaceRig rig = face::buildRig(f, a->play.rig);
    nlohmann::json j;
    j["name"] = f.manifest.name;
    j["mesh"] = {{"file", f.manifest.mesh.string()},
                 {"vertices", f.mesh.vertexCount()},
                 {"triangles", f.mesh.faceCount()},
                 {"uv", f.mesh.hasUV()}};
    j["fdp_items"] = f.fdp.items.size();
    j["feature_points"] = f.points.size();
    j["fapu_measured"] = {{"IRISD0", f.fapu.IRISD0},
                          {"ES0", f.fapu.ES0},
                          {"ENS0", f.fapu.ENS0},
                          {"MNS0", f.fapu.MNS0},
                          {"MW0", f.fapu.MW0}};
    if (f.fdp.headerFapu)
      j["fapu_fdp_header"] = {{"IRISD0", f.fdp.headerFapu->IRISD0},
                              {"ES0", f.fdp.headerFapu->ES0},
                              {"ENS0", f.fdp.headerFapu->ENS0},
                              {"MNS0", f.fdp.headerFapu->MNS0},
                              {"MW0", f.fdp.headerFapu->MW0}};
    nlohmann::json active = nlohmann::json::array(), inactive = nlohmann::json::array();
    for (int n = 3; n <= faps::kFapCount; ++n) (rig.active[n - 1] ? active : inactive).push_back(n);
    j["active_faps"] = active;
    j["inactive_faps"] = inactive;
    nlohmann::json notes = f.fapuReport.notes;
    for (const std::string& n : rig.notes) notes.push_back(n);
    j["notes"] = notes;
    if (a->json) {
      std::cout << th::dumpJson(j) << "\n";
      return;
    }
    std::cout << f.manifest.name << ": " << f.mesh.vertexCount() << " vertices, "
              << f.mesh.faceCount() << " triangles, " << f.fdp.items.size() << " FDP items, "
              << active.size() << " of 66 low-level FAPs active\n";
    std::cout << "FAPU (measured): IRISD0 " << f.fapu.IRISD0 << ", ES0 " << f.fapu.ES0 << ", ENS0 "
              << f.fapu.ENS0 << ", MNS0 " << f.fapu.MNS0 << ", MW0 " << f.fapu.MW0 << "\n";
    if (f.fdp.headerFapu)
      std::cout << "FAPU (FDP header, not used): IRISD0 " << f.fdp.headerFapu->IRISD0 << ", ES0 "
                << f.fdp.headerFapu->ES0 << ", ENS0 " << f.fdp.headerFapu->ENS0 << ", MNS0 "
                << f.fdp.headerFapu->MNS0 << ", MW0 " << f.fdp.headerFapu->MW0 << "\n";
    std::cout << "inactive FAPs:";
    for (const auto& n : inactive) std::cout << " " << n.get<int>();
    std::cout << "\n";
    for (const auto& n : notes) std::cout << "  - " << n.get<std::string>() << "\n";
  });
}

const CommandRegistrar kRegistrar(5, registerFaceCommands);
}  // namespace

}  // namespace app
