// .fap text reader/writer and mask resolution. Grammar: reference mpeg4-fa.md §4, including the
// "robust reader" rules (§4 end) that cover Xface, Greta and VREng files.
#include "faps/fap_stream.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/text_lines.h"

namespace faps {
namespace {

using th::InputError;

constexpr double kMaxMagnitude = 1e7;  // far beyond any real stream (max seen: 56298 AU)
constexpr double kMinFps = 0.1, kMaxFps = 1000;

bool isSkippable(std::string_view text) {
  std::string_view t = th::trim(text);
  return t.empty() || t.front() == '#';
}

double parseValue(std::string_view tok, const std::string& file, int line, int fap,
                  const FapReadOptions& options) {
  auto v = th::parseFiniteDouble(tok);
  const std::string what =
      fap > 0 ? "FAP " + std::to_string(fap) + " (" + std::string(fapInfo(fap).name) + ")"
              : std::string("value");
  if (!v)
    throw InputError(file, line, "value '" + std::string(tok) + "' is not a finite number", what);
  if (std::abs(*v) > kMaxMagnitude)
    throw InputError(file, line, "value " + std::string(tok) + " is implausibly large", what);
  if (!options.allowFractional && *v != std::floor(*v))
    throw InputError(file, line,
                     "value " + std::string(tok) +
                         " is not an integer (FAP values are integer FAPU counts; "
                         "use --allow-fractional to accept it)",
                     what);
  return *v;
}

int parseField(std::string_view tok, const std::string& file, int line, const char* field, int lo,
               int hi) {
  auto v = th::parseInteger(tok);
  if (!v || *v < lo || *v > hi)
    throw InputError(file, line,
                     "'" + std::string(tok) + "' is not an integer in " + std::to_string(lo) +
                         ".." + std::to_string(hi),
                     field);
  return static_cast<int>(*v);
}

}  // namespace

int FapStream::frameSpan() const {
  if (frames.empty()) return 0;
  return frames.back().frameNumber - frames.front().frameNumber + 1;
}

std::bitset<kFapCount> FapStream::fapsUsed() const {
  std::bitset<kFapCount> used;
  for (const FapFrame& f : frames) used |= f.mask;
  return used;
}

FapStream parseFap(std::string_view text, const std::string& file, const FapReadOptions& options) {
  const std::vector<th::TextLine> lines = th::splitLines(text);
  size_t li = 0;
  auto nextContentLine = [&]() -> const th::TextLine* {
    while (li < lines.size() && isSkippable(lines[li].text)) ++li;
    return li < lines.size() ? &lines[li++] : nullptr;
  };

  FapStream stream;
  const th::TextLine* header = nextContentLine();
  if (!header) throw InputError(file, 0, "empty file: no FAP header");
  {
    auto tok = th::splitTokens(header->text);
    if (tok.size() < 3)
      throw InputError(file, header->number,
                       "header must be 'VERSION NAME FPS NFRAMES', got " +
                           std::to_string(tok.size()) + " tokens");
    const auto version = th::parseFiniteDouble(tok[0]);
    if (!version)
      throw InputError(file, header->number,
                       "version '" + std::string(tok[0]) + "' is not a number", "VERSION");
    // The FAP file versions in use are 2.0 and 2.1 (Xface, Greta, VREng); anything else is a
    // format this reader does not know, not a variant to guess at.
    if (std::fabs(*version - 2.0) > 1e-9 && std::fabs(*version - 2.1) > 1e-9)
      throw InputError(file, header->number,
                       "unsupported FAP file version '" + std::string(tok[0]) +
                           "' (this reader knows 2.0 and 2.1)",
                       "VERSION");
    stream.version = std::string(tok[0]);
    auto fps = th::parseFiniteDouble(tok[tok.size() - 2]);
    if (!fps)
      throw InputError(file, header->number,
                       "frame rate '" + std::string(tok[tok.size() - 2]) + "' is not a number",
                       "FPS");
    // 0.1 fps (10 s a frame) to 1000 fps: a frame rate outside that is a broken header, and
    // 1e-300 would make the stream last 1e302 s.
    if (!(*fps >= kMinFps && *fps <= kMaxFps))
      throw InputError(
          file, header->number,
          "frame rate '" + std::string(tok[tok.size() - 2]) + "' is outside 0.1..1000 fps", "FPS");
    stream.fps = *fps;
    auto count = th::parseInteger(tok[tok.size() - 1]);
    if (!count || *count < 0 || *count > 100000000)
      throw InputError(file, header->number,
                       "frame count '" + std::string(tok[tok.size() - 1]) + "' is not a count",
                       "NFRAMES");
    stream.declaredFrameCount = static_cast<int>(*count);
    // The name is everything between the version and the fps, spaces included (Greta).
    if (tok.size() > 3) {
      const char* begin = tok[1].data();
      const char* end = tok[tok.size() - 3].data() + tok[tok.size() - 3].size();
      stream.name = std::string(begin, end);
    } else {
      stream.name.clear();
    }
  }

  while (const th::TextLine* maskLine = nextContentLine()) {
    FapFrame frame;
    frame.sourceLine = maskLine->number;
    auto mtok = th::splitTokens(maskLine->text);
    if (mtok.size() != 68 && mtok.size() != 69)
      throw InputError(
          file, maskLine->number,
          "mask line has " + std::to_string(mtok.size()) + " tokens; expected 68 (or 69)");
    if (stream.frames.empty()) stream.maskTokens = static_cast<int>(mtok.size());
    for (size_t k = 0; k < mtok.size(); ++k) {
      if (mtok[k] != "0" && mtok[k] != "1")
        throw InputError(file, maskLine->number,
                         "mask token " + std::to_string(k + 1) + " is '" + std::string(mtok[k]) +
                             "', expected 0 or 1");
      if (k < 68 && mtok[k] == "1") frame.mask.set(k);
    }
    const th::TextLine* valueLine = nextContentLine();
    if (!valueLine)
      throw InputError(file, maskLine->number,
                       "truncated file: mask line has no value line after it");
    auto vtok = th::splitTokens(valueLine->text);
    const int line = valueLine->number;
    if (vtok.empty()) throw InputError(file, line, "empty value line");
    auto fno = th::parseInteger(vtok[0]);
    if (!fno || *fno < 0 || *fno > 100000000)
      throw InputError(file, line,
                       "frame number '" + std::string(vtok[0]) + "' is not a non-negative integer");
    frame.frameNumber = static_cast<int>(*fno);
    if (!stream.frames.empty() && frame.frameNumber <= stream.frames.back().frameNumber)
      throw InputError(file, line,
                       "frame number " + std::to_string(frame.frameNumber) +
                           " does not increase (previous " +
                           std::to_string(stream.frames.back().frameNumber) + ")");

    // Arity of FAP 1 / FAP 2: prefer the 4/6-value form when it fits exactly, else 1/1.
    const bool v1 = frame.mask[0], v2 = frame.mask[1];
    const size_t low = (frame.mask >> 2).count();
    const size_t have = vtok.size() - 1;
    const size_t wide = low + (v1 ? 4 : 0) + (v2 ? 6 : 0);
    const size_t narrow = low + (v1 ? 1 : 0) + (v2 ? 1 : 0);
    bool compact = false;
    if (have == wide) {
      compact = false;
    } else if (have == narrow) {
      compact = true;
    } else {
      std::string expect = std::to_string(wide);
      if (narrow != wide) expect += " (or " + std::to_string(narrow) + " with one-value FAP 1/2)";
      throw InputError(file, line,
                       "value line has " + std::to_string(have) + " values for " +
                           std::to_string(frame.mask.count()) + " masked FAPs; expected " + expect);
    }
    frame.compactHighLevel = compact && (v1 || v2);
    size_t t = 1;
    if (v1) {
      if (compact) {
        frame.viseme.select1 = parseField(vtok[t++], file, line, "viseme_select1", 0, 14);
        frame.viseme.select2 = 0;
        frame.viseme.blend = 63;
      } else {
        frame.viseme.select1 = parseField(vtok[t++], file, line, "viseme_select1", 0, 14);
        frame.viseme.select2 = parseField(vtok[t++], file, line, "viseme_select2", 0, 14);
        frame.viseme.blend = parseField(vtok[t++], file, line, "viseme_blend", 0, 63);
        frame.viseme.define = parseField(vtok[t++], file, line, "viseme_def", 0, 1);
      }
    }
    if (v2) {
      if (compact) {
        frame.expression.select1 = parseField(vtok[t++], file, line, "expression_select1", 0, 6);
        frame.expression.intensity1 = 63;
      } else {
        frame.expression.select1 = parseField(vtok[t++], file, line, "expression_select1", 0, 6);
        frame.expression.intensity1 =
            parseField(vtok[t++], file, line, "expression_intensity1", 0, 63);
        frame.expression.select2 = parseField(vtok[t++], file, line, "expression_select2", 0, 6);
        frame.expression.intensity2 =
            parseField(vtok[t++], file, line, "expression_intensity2", 0, 63);
        frame.expression.initFace = parseField(vtok[t++], file, line, "init_face", 0, 1);
        frame.expression.define = parseField(vtok[t++], file, line, "expression_def", 0, 1);
      }
    }
    for (int n = 3; n <= kFapCount; ++n)
      if (frame.mask[n - 1]) frame.values[n - 1] = parseValue(vtok[t++], file, line, n, options);
    stream.frames.push_back(frame);
  }

  if (!options.allowFrameCountMismatch &&
      static_cast<int>(stream.frames.size()) != stream.declaredFrameCount)
    throw InputError(file, header->number,
                     "header declares " + std::to_string(stream.declaredFrameCount) +
                         " frames but the file has " + std::to_string(stream.frames.size()) +
                         " (truncated?)",
                     "NFRAMES");
  return stream;
}

FapStream readFap(const std::filesystem::path& path, const FapReadOptions& options) {
  return parseFap(th::readWholeFile(path), path.string(), options);
}

namespace {
void appendNumber(std::string& out, double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    out += std::to_string(static_cast<long long>(v));
  } else {
    char buf[32];
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
    (void)ec;
    out.append(buf, p);
  }
}
}  // namespace

std::string formatFapHeader(const FapStream& s, size_t frameCount) {
  std::string out;
  out += s.version;
  out += ' ';
  out += s.name.empty() ? std::string("talkinghead") : s.name;
  out += ' ';
  appendNumber(out, s.fps);
  out += ' ';
  out += std::to_string(frameCount);
  out += '\n';
  return out;
}

void appendFapFrame(std::string& out, const FapFrame& f, int maskTokens) {
  for (int k = 0; k < maskTokens; ++k) {
    if (k) out += ' ';
    out += (k < kFapCount && f.mask[k]) ? '1' : '0';
  }
  out += '\n';
  out += std::to_string(f.frameNumber);
  if (f.mask[0]) {
    const Viseme& v = f.viseme;
    if (f.compactHighLevel)
      out += " " + std::to_string(v.select1);
    else
      out += " " + std::to_string(v.select1) + " " + std::to_string(v.select2) + " " +
             std::to_string(v.blend) + " " + std::to_string(v.define);
  }
  if (f.mask[1]) {
    const Expression& e = f.expression;
    if (f.compactHighLevel)
      out += " " + std::to_string(e.select1);
    else
      out += " " + std::to_string(e.select1) + " " + std::to_string(e.intensity1) + " " +
             std::to_string(e.select2) + " " + std::to_string(e.intensity2) + " " +
             std::to_string(e.initFace) + " " + std::to_string(e.define);
  }
  for (int n = 3; n <= kFapCount; ++n)
    if (f.mask[n - 1]) {
      out += ' ';
      appendNumber(out, f.values[n - 1]);
    }
  out += '\n';
}

std::string formatFap(const FapStream& s) {
  std::string out = formatFapHeader(s, s.frames.size());
  for (const FapFrame& f : s.frames) appendFapFrame(out, f, s.maskTokens);
  return out;
}

void writeFap(const std::filesystem::path& path, const FapStream& stream) {
  th::writeFileAtomically(path, formatFap(stream));
}

std::vector<ResolvedFrame> resolveFrames(const FapStream& stream, const ResolveOptions& options) {
  std::vector<ResolvedFrame> out;
  const int span = stream.frameSpan();
  if (span <= 0) return out;
  out.resize(static_cast<size_t>(span));
  const int first = stream.firstFrameNumber();
  ResolvedFrame current;
  size_t next = 0;
  for (int i = 0; i < span; ++i) {
    if (options.maskPolicy == MaskPolicy::Zero) current = ResolvedFrame{};
    if (next < stream.frames.size() && stream.frames[next].frameNumber == first + i) {
      const FapFrame& f = stream.frames[next++];
      for (int n = 3; n <= kFapCount; ++n)
        if (f.mask[n - 1]) current.values[n - 1] = f.values[n - 1];
      if (f.mask[0]) {
        current.hasViseme = true;
        current.viseme = f.viseme;
      }
      if (f.mask[1]) {
        current.hasExpression = true;
        current.expression = f.expression;
      }
    }
    out[static_cast<size_t>(i)] = current;
  }
  if (options.lipCoupling) {
    // Fill a lip FAP the stream never sends from its partner on the other contour (§6.6).
    static constexpr std::pair<int, int> kBoth[] = {{4, 51},  {5, 52},  {8, 55}, {9, 56},
                                                    {10, 57}, {11, 58}, {6, 53}, {7, 54}};
    static constexpr std::pair<int, int> kInnerToOuter[] = {{12, 59}, {13, 60}};
    const auto used = stream.fapsUsed();
    auto couple = [&](int from, int to) {
      if (used[from - 1] && !used[to - 1])
        for (ResolvedFrame& r : out) r.values[to - 1] = r.values[from - 1];
    };
    for (auto [a, b] : kBoth) {
      couple(a, b);
      couple(b, a);
    }
    for (auto [a, b] : kInnerToOuter) couple(a, b);
  }
  return out;
}

}  // namespace faps
