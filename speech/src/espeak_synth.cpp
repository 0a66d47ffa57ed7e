#include "speech/espeak_synth.h"

#include <espeak-ng/speak_lib.h>

#include <algorithm>
#include <cstring>
#include <mutex>

#include "common/error.h"
#include "speech/viseme_map.h"

namespace speech {

namespace {

std::mutex g_mutex;  // espeak-ng is one global synthesiser
int g_sampleRate = 0;

void initialise() {
  if (g_sampleRate > 0) return;
  const int rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr,
                                     espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT);
  if (rate <= 0)
    throw th::EnvironmentError(
        "espeak-ng could not start (its data is missing? Debian: apt-get install espeak-ng-data)");
  g_sampleRate = rate;
}

struct Event {
  enum Kind { Phoneme, Word } kind;
  int ms = 0;
  std::string name;                  // phoneme
  int textPosition = 0, length = 0;  // word, in characters (1-based position)
};

struct Collector {
  std::vector<Event> events;
  const std::function<void(const int16_t*, size_t)>* sink = nullptr;
  const std::function<void(double)>* progress = nullptr;
  double textChars = 1;
  int64_t samples = 0;
  std::exception_ptr error;
};

extern "C" int onSynth(short* wav, int count, espeak_EVENT* ev) {
  auto* c = static_cast<Collector*>(ev->user_data);
  if (c->error) return 1;  // stop
  try {
    if (wav && count > 0) {
      (*c->sink)(reinterpret_cast<const int16_t*>(wav), static_cast<size_t>(count));
      c->samples += count;
    }
    for (; ev->type != espeakEVENT_LIST_TERMINATED; ++ev) {
      if (ev->type == espeakEVENT_PHONEME) {
        const size_t n = strnlen(ev->id.string, sizeof ev->id.string);
        c->events.push_back({Event::Phoneme, ev->audio_position, std::string(ev->id.string, n)});
      } else if (ev->type == espeakEVENT_WORD) {
        c->events.push_back({Event::Word, ev->audio_position, {}, ev->text_position, ev->length});
        if (*c->progress) (*c->progress)(std::min(1.0, ev->text_position / c->textChars));
      }
    }
  } catch (...) {
    c->error = std::current_exception();
    return 1;
  }
  return 0;
}

int editDistance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diag = row[0];
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1,
                         diag + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::vector<VoiceInfo> listVoicesLocked() {
  initialise();
  std::vector<VoiceInfo> out;
  for (const espeak_VOICE** v = espeak_ListVoices(nullptr); v && *v; ++v) {
    VoiceInfo info;
    info.name = (*v)->name ? (*v)->name : "";
    info.identifier = (*v)->identifier ? (*v)->identifier : "";
    if ((*v)->languages && (*v)->languages[0])
      info.language = (*v)->languages + 1;  // skip priority
    out.push_back(std::move(info));
  }
  return out;
}

// Byte offsets of each code point (and one past the end), for espeak's character positions.
std::vector<size_t> codePointOffsets(std::string_view text) {
  std::vector<size_t> offsets;
  for (size_t i = 0; i < text.size(); ++i)
    if ((static_cast<unsigned char>(text[i]) & 0xc0) != 0x80) offsets.push_back(i);
  offsets.push_back(text.size());
  return offsets;
}

// Primary stress ('), per word, from espeak-ng's own dictionary and rules. The whole text in
// context first (function words are unstressed there, not when alone); where its word groups do
// not line up with the spoken words (numbers, abbreviations), word by word.
std::vector<bool> stressOfWords(const std::string& text, const std::vector<Word>& words) {
  std::vector<bool> groups;
  const void* p = text.c_str();
  while (p) {
    const char* phonemes = espeak_TextToPhonemes(&p, espeakCHARS_UTF8, 0);
    if (!phonemes) break;
    for (const char* c = phonemes; *c;) {
      while (*c == ' ') ++c;
      if (!*c) break;
      bool stressed = false;
      for (; *c && *c != ' '; ++c) stressed |= *c == '\'';
      groups.push_back(stressed);
    }
  }
  if (groups.size() == words.size()) return groups;
  std::vector<bool> out;
  for (const Word& w : words) {
    const void* q = w.text.c_str();
    const char* phonemes = espeak_TextToPhonemes(&q, espeakCHARS_UTF8, 0);
    out.push_back(phonemes && std::strchr(phonemes, '\'') != nullptr);
  }
  return out;
}

}  // namespace

size_t invalidUtf8Offset(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    const int n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (n == 0 || (n == 2 && c < 0xc2) || i + n > s.size()) return i;
    for (int k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(s[i + k]) >> 6) != 2) return i;
    i += static_cast<size_t>(n);
  }
  return std::string_view::npos;
}

int sampleRate() {
  std::lock_guard lock(g_mutex);
  initialise();
  return g_sampleRate;
}

std::vector<VoiceInfo> listVoices() {
  std::lock_guard lock(g_mutex);
  return listVoicesLocked();
}

SynthResult synthesize(std::string_view text, const SynthOptions& options,
                       const std::function<void(const int16_t*, size_t)>& sink) {
  if (const size_t bad = invalidUtf8Offset(text); bad != std::string_view::npos)
    throw th::InputError(options.textName, 0,
                         "not UTF-8 text: invalid byte sequence at byte " + std::to_string(bad));
  if (options.rate < espeakRATE_MINIMUM || options.rate > espeakRATE_MAXIMUM)
    throw th::InputError("--rate", 0, "must be within 80..450 words per minute");
  if (options.pitch < 0 || options.pitch > 100)
    throw th::InputError("--pitch", 0, "must be within 0..100");
  std::lock_guard lock(g_mutex);
  initialise();
  if (espeak_SetVoiceByName(options.voice.c_str()) != EE_OK) {
    std::vector<std::pair<int, std::string>> scored;
    for (const VoiceInfo& v : listVoicesLocked()) {
      const int d =
          std::min({editDistance(options.voice, v.language), editDistance(options.voice, v.name),
                    editDistance(options.voice, v.identifier)});
      scored.push_back({d, v.language + " (" + v.name + ")"});
    }
    std::sort(scored.begin(), scored.end());
    std::string close;
    for (size_t i = 0; i < std::min<size_t>(5, scored.size()); ++i)
      close += (i ? ", " : "") + scored[i].second;
    throw th::InputError("--voice", 0,
                         "unknown voice '" + options.voice + "'; close matches: " + close +
                             " (talkinghead say --list-voices lists all)");
  }
  espeak_SetParameter(espeakRATE, options.rate, 0);
  espeak_SetParameter(espeakPITCH, options.pitch, 0);
  espeak_SetSynthCallback(onSynth);

  Collector c;
  c.sink = &sink;
  c.progress = &options.progress;
  const std::vector<size_t> offsets = codePointOffsets(text);
  c.textChars = std::max<double>(1.0, static_cast<double>(offsets.size() - 1));
  const std::string copy(text);  // espeak wants a terminated buffer
  const espeak_ERROR r = espeak_Synth(copy.c_str(), copy.size() + 1, 0, POS_CHARACTER, 0,
                                      espeakCHARS_UTF8, nullptr, &c);
  espeak_Synchronize();
  if (c.error) std::rethrow_exception(c.error);
  if (r != EE_OK)
    throw th::EnvironmentError("espeak-ng failed to synthesise (error " + std::to_string(r) + ")");

  SynthResult out;
  out.sampleRate = g_sampleRate;
  out.sampleCount = c.samples;
  Utterance& u = out.utterance;
  u.duration = static_cast<double>(c.samples) / g_sampleRate;
  int word = -1;
  for (size_t i = 0; i < c.events.size(); ++i) {
    const Event& e = c.events[i];
    if (e.kind == Event::Word) {
      const size_t a = static_cast<size_t>(std::max(0, e.textPosition - 1));
      const size_t b = std::min(offsets.size() - 1, a + static_cast<size_t>(std::max(0, e.length)));
      Word w;
      w.text = a < offsets.size() - 1 ? copy.substr(offsets[a], offsets[b] - offsets[a]) : "";
      w.start = e.ms / 1000.0;
      u.words.push_back(std::move(w));
      word = static_cast<int>(u.words.size()) - 1;
      continue;
    }
    if (isModifier(e.name)) continue;  // no articulation of its own: the phoneme before goes on
    TimedPhoneme p;
    p.symbol = e.name;
    p.start = std::min(u.duration, e.ms / 1000.0);
    const auto vc = visemeForPhoneme(p.symbol);
    // A symbol no table knows (a new espeak-ng voice): a neutral consonant, so speech goes on.
    p.viseme = vc ? vc->viseme : 0;
    p.kind = vc ? vc->kind : PhonemeClass::Consonant;
    if (p.kind == PhonemeClass::Silence) word = -1;
    p.word = word;
    if (!u.phonemes.empty()) u.phonemes.back().end = p.start;
    u.phonemes.push_back(std::move(p));
  }
  if (!u.phonemes.empty()) u.phonemes.back().end = u.duration;
  // Zero-length entries (two events at one time) show nothing.
  std::erase_if(u.phonemes, [](const TimedPhoneme& p) { return p.end <= p.start; });
  const bool spoke = std::any_of(u.phonemes.begin(), u.phonemes.end(), [](const TimedPhoneme& p) {
    return p.kind != PhonemeClass::Silence;
  });
  if (!spoke)
    throw th::InputError(options.textName, 0, "nothing to say: the text has no speakable words");
  const std::vector<bool> stress = stressOfWords(copy, u.words);
  for (size_t i = 0; i < u.words.size(); ++i) u.words[i].stressed = stress[i];
  for (TimedPhoneme& p : u.phonemes)
    if (p.word >= 0) p.stressed = u.words[static_cast<size_t>(p.word)].stressed;
  validate(u, options.textName);
  return out;
}

}  // namespace speech
