// talkinghead: MPEG-4 facial animation player with built-in face-model calibration.
// Data flow: head → landmarks → cage → weights → fitted face + FDP → FAP stream → deformation →
// frames. Each subcommand lives in its own cmd_*.cpp and registers itself (commands.h).
//
// One error contract (README "Errors and outputs"): every exception that leaves a command is
// caught here, once, and mapped to an exit status with one "error: …" line:
//   0 success; 1 a scripted edit action failed, or an internal error (a bug: reported as such);
//   2 bad input: th::InputError, a command-line usage error, a JSON error from an input;
//   3 the environment: th::EnvironmentError, out of memory, a file-system error on output.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <new>
#include <nlohmann/json.hpp>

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

namespace {
constexpr int kExitInput = 2, kExitEnvironment = 3, kExitInternal = 1;

int fail(int status, const std::string& message) {
  std::cerr << "error: " << message << "\n";
  return status;
}
}  // namespace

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
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own status (edit: 1 when a scripted action failed)
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with status 0; a usage error is bad input.
    const int status = cli.exit(e);
    return status == 0 ? 0 : kExitInput;
  } catch (const app::BatchFailed& e) {
    return e.code();
  } catch (const app::Interrupted& e) {
    std::cerr << "talkinghead: " << e.what() << "\n";
    return 128 + e.signal();
  } catch (const th::InputError& e) {
    return fail(kExitInput, e.what());
  } catch (const th::EnvironmentError& e) {
    return fail(kExitEnvironment, e.what());
  } catch (const std::bad_alloc&) {
    return fail(kExitEnvironment, "out of memory (the input is too large for this machine)");
  } catch (const std::filesystem::filesystem_error& e) {
    std::string where = e.path1().string();
    if (!e.path2().empty()) where += " → " + e.path2().string();
    return fail(kExitEnvironment,
                (where.empty() ? std::string() : where + ": ") + e.code().message());
  } catch (const nlohmann::json::exception& e) {
    return fail(kExitInput, std::string("invalid JSON data: ") + e.what());
  } catch (const std::exception& e) {
    return fail(kExitInternal, std::string("internal error: ") + e.what());
  } catch (...) {
    return fail(kExitInternal, "internal error: unknown exception");
  }
  return 0;
}
