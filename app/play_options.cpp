#include "play_options.h"

#include <map>

namespace app {

void addPlayOptions(CLI::App& cmd, PlayOptions& o) {
  static const std::map<std::string, faps::MaskPolicy> kMask = {{"hold", faps::MaskPolicy::Hold},
                                                                {"zero", faps::MaskPolicy::Zero}};
  static const std::map<std::string, faps::GainMode> kGain = {
      {"standard", faps::GainMode::Standard}, {"xface", faps::GainMode::Xface}};
  cmd.add_option("--masked", o.resolve.maskPolicy,
                 "masked-out FAPs: hold their last value (default) or return to zero (Xface)")
      ->transform(CLI::CheckedTransformer(kMask, CLI::ignore_case));
  cmd.add_option("--gain", o.rig.gain,
                 "zone gain: standard (FP moves value×FAPU, default) or xface (2·coef)")
      ->transform(CLI::CheckedTransformer(kGain, CLI::ignore_case));
  cmd.add_flag("!--no-lip-coupling", o.resolve.lipCoupling,
               "do not fill unsent inner/outer lip FAPs from their partners");
  cmd.add_flag("!--keep-alice-off-by-one", o.rig.fixAliceOffByOne,
               "keep the Alice/Standardize Me 8.7/8.8 FAP off-by-one (Xface parity)");
  cmd.add_flag("--allow-fractional", o.read.allowFractional, "accept non-integer FAP values");
  cmd.add_flag("--allow-frame-count-mismatch", o.read.allowFrameCountMismatch,
               "accept a header frame count that disagrees with the frames");
}

}  // namespace app
