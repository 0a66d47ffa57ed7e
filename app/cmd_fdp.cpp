// `talkinghead fdp build --mesh M --landmarks L --out F.fdp`: zones of influence by rule
// (faps/zone_builder.h) for any mesh with feature points, so any head can become a generic.
#include <iostream>
#include <memory>

#include "commands.h"
#include "common/error.h"
#include "common/obj_io.h"
#include "faps/fdp.h"
#include "faps/zone_builder.h"

namespace app {
namespace {

struct FdpBuildArgs {
  std::string mesh, landmarks, out;
  bool verbose = false;
};

void registerFdpCommands(CLI::App& cli) {
  CLI::App* fdp = cli.add_subcommand("fdp", "Facial definition parameters (zones of influence)");
  fdp->require_subcommand(1);
  CLI::App* build =
      fdp->add_subcommand("build", "Make an FDP for a mesh from its feature points, by rule");
  auto a = std::make_shared<FdpBuildArgs>();  // owned by the callback
  build->add_option("--mesh", a->mesh, "the neutral mesh (OBJ; vertex order is kept)")->required();
  build
      ->add_option("--landmarks", a->landmarks,
                   "feature points JSON: {\"landmarks\"|\"feature_points\": [{\"name\", \"vertex\" "
                   "and/or \"position\"}]}")
      ->required();
  build->add_option("--out", a->out, "the FDP to write (xfdp)")->required();
  build->add_flag("--verbose", a->verbose, "print every zone");
  build->callback([a] {
    const th::Mesh m = th::readObj(a->mesh);
    const faps::FeaturePointVertices points = faps::readFeaturePointVertices(a->landmarks, m);
    faps::ZoneBuildReport report;
    const std::string meshName = std::filesystem::path(a->mesh).filename().string();
    const faps::Fdp result = faps::buildFdp(m, points, meshName, a->landmarks, &report);
    faps::writeFdp(a->out, result);
    int zones = 0;
    for (const faps::FdpItem& item : result.items) zones += !item.influences.empty();
    std::cout << "wrote " << a->out << ": " << result.items.size() << " feature points, " << zones
              << " with zones of influence\n";
    for (const std::string& n : report.notes)
      if (a->verbose || n.find("absent") != std::string::npos ||
          n.find("no zone") != std::string::npos)
        std::cout << "  " << n << "\n";
  });
}

const CommandRegistrar kRegistrar(25, registerFdpCommands);
}  // namespace

}  // namespace app
