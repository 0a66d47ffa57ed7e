// talkinghead: MPEG-4 facial animation player with built-in face-model calibration.
// Data flow: head → landmarks → cage → weights → fitted face + FDP → FAP stream → deformation →
// frames. Each subcommand lives in its own cmd_*.cpp and registers itself (commands.h).
#include <algorithm>
#include <iostream>

#include "batch.h"
#include "commands.h"
#include "common/error.h"
#include "interrupt.h"

namespace app {
std::vector<CommandEntry>& commandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}
}  // namespace app

int main(int argc, char** argv) {
  CLI::App cli{"talkinghead — MPEG-4 facial animation player with built-in face calibration"};
  cli.require_subcommand(1);
  cli.set_version_flag("--version", "talkinghead 0.1.0");
  auto& registry = app::commandRegistry();
  std::stable_sort(
      registry.begin(), registry.end(),
      [](const app::CommandEntry& a, const app::CommandEntry& b) { return a.order < b.order; });
  for (const app::CommandEntry& entry : registry) entry.add(cli);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e);
  } catch (const app::BatchFailed& e) {
    return e.code();
  } catch (const app::Interrupted& e) {
    std::cerr << "talkinghead: " << e.what() << "\n";
    return 128 + e.signal();
  } catch (const th::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const th::EnvironmentError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
