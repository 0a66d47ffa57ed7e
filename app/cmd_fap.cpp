// `talkinghead fap info FILE [--json]`: what a FAP stream holds.
#include <cmath>
#include <iostream>
#include <memory>

#include "faps/demo_stream.h"

#include "cli_checks.h"
#include "commands.h"
#include "common/json_file.h"
#include "faps/fap_stream.h"

namespace app {
namespace {

nlohmann::json describe(const faps::FapStream& s, const std::string& file) {
  nlohmann::json j;
  j["file"] = file;
  j["version"] = s.version;
  j["name"] = s.name;
  j["fps"] = s.fps;
  j["declared_frames"] = s.declaredFrameCount;
  j["frames"] = s.frames.size();
  j["first_frame_number"] = s.firstFrameNumber();
  j["last_frame_number"] = s.frames.empty() ? 0 : s.frames.back().frameNumber;
  j["frame_span"] = s.frameSpan();
  j["duration_s"] = s.durationSeconds();
  j["mask_tokens"] = s.maskTokens;
  const auto used = s.fapsUsed();
  nlohmann::json numbers = nlohmann::json::array(), names = nlohmann::json::array();
  for (int n = 1; n <= faps::kFapCount; ++n)
    if (used[n - 1]) {
      numbers.push_back(n);
      names.push_back(faps::fapInfo(n).name);
    }
  j["faps_used"] = numbers;
  j["fap_names"] = names;
  j["fap_count"] = numbers.size();
  bool compact = false;
  for (const auto& f : s.frames) compact |= f.compactHighLevel;
  j["high_level_form"] = (used[0] || used[1]) ? (compact ? "one-value" : "multi-value") : "none";
  return j;
}

}  // namespace

namespace {
struct FapArgs {
  std::string file;
  bool json = false;
  faps::FapReadOptions options;
  std::string demoOut;
  double demoSeconds = 6.0, demoFps = 25.0;
};

void registerFapCommands(CLI::App& cli) {
  auto a = std::make_shared<FapArgs>();  // owned by the callback
  CLI::App* fap = cli.add_subcommand("fap", "Inspect MPEG-4 FAP streams");
  fap->require_subcommand(1);
  CLI::App* info =
      fap->add_subcommand("info", "Print a .fap stream's header, frame count and FAPs used");
  info->add_option("FILE", a->file, "the .fap file")->required();
  info->add_flag("--json", a->json, "machine-readable output");
  info->add_flag("--allow-fractional", a->options.allowFractional, "accept non-integer FAP values");
  info->add_flag("--allow-frame-count-mismatch", a->options.allowFrameCountMismatch,
                 "accept a header frame count that disagrees with the frames");
  info->callback([a] {
    const faps::FapStream s = faps::readFap(a->file, a->options);
    const nlohmann::json j = describe(s, a->file);
    if (a->json) {
      std::cout << th::dumpJson(j) << "\n";
      return;
    }
    std::cout << a->file << ": version " << s.version << ", \"" << s.name << "\", " << s.fps
              << " fps, " << s.frames.size() << " frames (" << j["duration_s"].get<double>()
              << " s), " << j["fap_count"].get<int>() << " FAPs used:";
    for (const auto& n : j["faps_used"]) std::cout << " " << n.get<int>();
    std::cout << "\n";
  });

  CLI::App* demo = fap->add_subcommand("demo", "Write the built-in demonstration FAP stream");
  demo->add_option("--out", a->demoOut, "output .fap file")->required();
  demo->add_option("--seconds", a->demoSeconds, "duration")->check(FiniteRange(0.1, 600.0));
  demo->add_option("--fps", a->demoFps, "frame rate")->check(FiniteRange(1.0, 240.0));
  demo->callback([a] {
    faps::writeFap(a->demoOut, faps::demoStream(a->demoSeconds, a->demoFps));
    std::cout << "wrote " << a->demoOut << "\n";
  });
}

const CommandRegistrar kRegistrar(10, registerFapCommands);
}  // namespace

}  // namespace app
