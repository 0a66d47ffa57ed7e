#include "speech/phonemes.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/text_lines.h"
#include "speech/viseme_map.h"

namespace speech {

namespace {
constexpr size_t kMaxPhonemeFile = 64u << 20;  // 64 MiB of text: hours of speech
constexpr double kMaxSeconds = 24 * 3600.0;

std::string readCapped(const std::filesystem::path& path) {
  return th::readWholeFile(path, kMaxPhonemeFile);
}
}  // namespace

void classify(TimedPhoneme& p, const std::string& file, int line) {
  const auto vc = visemeForPhoneme(p.symbol);
  if (!vc)
    throw th::InputError(
        file, line,
        "unknown phoneme '" + p.symbol + "' (espeak-ng, SAMPA or IPA symbols; see viseme_map.h)");
  p.viseme = vc->viseme;
  p.kind = vc->kind;
}

void validate(const Utterance& u, const std::string& file) {
  if (!std::isfinite(u.duration) || u.duration <= 0 || u.duration > kMaxSeconds)
    throw th::InputError(file, 0, "duration must be within (0, 24 h]", "duration");
  double last = 0;
  for (size_t i = 0; i < u.phonemes.size(); ++i) {
    const TimedPhoneme& p = u.phonemes[i];
    const std::string field = "phonemes[" + std::to_string(i) + "]";
    if (!std::isfinite(p.start) || !std::isfinite(p.end) || p.start < 0 || p.end < p.start)
      throw th::InputError(file, 0, "start/end must be finite with 0 ≤ start ≤ end", field);
    if (p.start + 1e-9 < last)
      throw th::InputError(file, 0, "overlaps or precedes the phoneme before it", field);
    if (p.viseme < 0 || p.viseme > 14) throw th::InputError(file, 0, "viseme must be 0..14", field);
    last = p.end;
  }
  if (last > u.duration + 1e-6)
    throw th::InputError(file, 0, "phonemes run past the duration", "duration");
}

Utterance readPho(const std::filesystem::path& path) {
  const std::string text = readCapped(path);
  const std::string file = path.string();
  Utterance u;
  double t = 0;
  for (const th::TextLine& line : th::splitLines(text)) {
    std::string_view body = line.text;
    if (const size_t c = body.find(';'); c != std::string_view::npos) body = body.substr(0, c);
    const auto tokens = th::splitTokens(body);
    if (tokens.empty()) continue;
    if (tokens.size() < 2)
      throw th::InputError(file, line.number, "expected PHONEME DURATION_MS [POS% PITCH]...");
    if ((tokens.size() - 2) % 2 != 0)
      throw th::InputError(file, line.number, "pitch points come in pairs (position%, Hz)");
    const auto ms = th::parseFiniteDouble(tokens[1]);
    if (!ms || *ms < 0 || *ms > 60000)
      throw th::InputError(file, line.number,
                           "duration must be a number of milliseconds in [0, 60000], got '" +
                               std::string(tokens[1]) + "'");
    for (size_t k = 2; k < tokens.size(); ++k)
      if (!th::parseFiniteDouble(tokens[k]))
        throw th::InputError(file, line.number,
                             "pitch point '" + std::string(tokens[k]) + "' is not a number");
    TimedPhoneme p;
    p.symbol = std::string(tokens[0]);
    p.start = t;
    p.end = t + *ms / 1000.0;
    classify(p, file, line.number);
    t = p.end;
    if (t > kMaxSeconds) throw th::InputError(file, line.number, "longer than 24 h");
    u.phonemes.push_back(std::move(p));
  }
  if (u.phonemes.empty()) throw th::InputError(file, 0, "no phonemes");
  u.duration = t;
  validate(u, file);
  return u;
}

Utterance readPhonemesJson(const std::filesystem::path& path) {
  const std::string file = path.string();
  const nlohmann::json j = th::parseJson(readCapped(path), file);
  if (!j.is_object()) throw th::InputError(file, 0, "expected a JSON object");
  Utterance u;
  u.duration = th::requireNumber(th::requireField(j, "duration", file, ""), file, "duration");
  const nlohmann::json& list = th::requireField(j, "phonemes", file, "");
  if (!list.is_array()) throw th::InputError(file, 0, "expected an array", "phonemes");
  std::string lastWord;
  long long lastIndex = -1;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string field = "phonemes[" + std::to_string(i) + "]";
    const nlohmann::json& e = list[i];
    if (!e.is_object()) throw th::InputError(file, 0, "expected an object", field);
    TimedPhoneme p;
    p.symbol =
        th::requireString(th::requireField(e, "phoneme", file, field), file, field + ".phoneme");
    p.start = th::requireNumber(th::requireField(e, "start", file, field), file, field + ".start");
    p.end = th::requireNumber(th::requireField(e, "end", file, field), file, field + ".end");
    classify(p, file, 0);
    // Words: by "word_index" where given (what phonemesJson writes), else a change of "word".
    const std::string w =
        e.contains("word") && e["word"].is_string() ? e["word"].get<std::string>() : "";
    long long index = -1;
    if (e.contains("word_index"))
      index = th::requireInteger(e["word_index"], file, field + ".word_index");
    if (!w.empty()) {
      const bool next = index >= 0 ? index != lastIndex : w != lastWord;
      if (next) u.words.push_back({w, p.start, e.value("stressed", false)});
      p.word = static_cast<int>(u.words.size()) - 1;
      p.stressed = u.words.back().stressed;
    }
    lastWord = w;
    lastIndex = index;
    u.phonemes.push_back(std::move(p));
  }
  if (u.phonemes.empty()) throw th::InputError(file, 0, "no phonemes", "phonemes");
  validate(u, file);
  return u;
}

void writePhonemesJson(std::ostream& out, const Utterance& u) {
  // One small object at a time: memory stays with the phoneme list, whatever the speech's length.
  // Words come from the user's text: invalid UTF-8 is replaced, never a crash.
  const auto dump = [](const nlohmann::json& j) {
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  };
  out << "{\n  \"format\": \"talkinghead-phonemes\",\n  \"version\": 1,\n  \"duration\": "
      << dump(u.duration) << ",\n  \"phonemes\": [";
  for (size_t i = 0; i < u.phonemes.size(); ++i) {
    const TimedPhoneme& p = u.phonemes[i];
    nlohmann::json e = {{"phoneme", p.symbol},
                        {"start", std::round(p.start * 1e6) / 1e6},
                        {"end", std::round(p.end * 1e6) / 1e6},
                        {"viseme", p.viseme}};
    const bool hasWord = p.word >= 0 && p.word < static_cast<int>(u.words.size());
    e["word"] = hasWord ? u.words[static_cast<size_t>(p.word)].text : std::string();
    e["word_index"] = hasWord ? p.word : -1;
    if (hasWord) e["stressed"] = p.stressed;
    out << (i ? ",\n    " : "\n    ") << dump(e);
  }
  out << "\n  ]\n}\n";
}

std::string phonemesJson(const Utterance& u) {
  std::ostringstream out;
  writePhonemesJson(out, u);
  return out.str();
}

}  // namespace speech
