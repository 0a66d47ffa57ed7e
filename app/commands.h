#pragma once
// Subcommand registry of the `talkinghead` executable. Each cmd_*.cpp defines one command family
// and registers it with a file-scope `CommandRegistrar`; main() builds the CLI from the registry.
// (The cmd_*.cpp files are compiled straight into the executable so no registrar is dropped.)
#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace app {

using CommandFactory = std::function<void(CLI::App&)>;

struct CommandEntry {
  int order;  // position in --help
  CommandFactory add;
};

std::vector<CommandEntry>& commandRegistry();

struct CommandRegistrar {
  CommandRegistrar(int order, CommandFactory add) {
    commandRegistry().push_back({order, std::move(add)});
  }
};

}  // namespace app
