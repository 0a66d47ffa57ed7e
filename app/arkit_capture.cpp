#include "arkit_capture.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/text_lines.h"

namespace app {

namespace {

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

std::vector<std::string_view> splitCsv(std::string_view line) {
  std::vector<std::string_view> cells;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    cells.push_back(th::trim(line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

// Seconds from "12.5" or "HH:MM:SS:FF[.sss]".
std::optional<double> parseTimecode(std::string_view s, double rate) {
  if (s.find(':') == std::string_view::npos) return th::parseFiniteDouble(s);
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t c = s.find(':', start);
    parts.push_back(
        s.substr(start, c == std::string_view::npos ? std::string_view::npos : c - start));
    if (c == std::string_view::npos) break;
    start = c + 1;
  }
  if (parts.size() != 4) return std::nullopt;
  const auto h = th::parseInteger(parts[0]), m = th::parseInteger(parts[1]),
             sec = th::parseInteger(parts[2]);
  const auto f = th::parseFiniteDouble(parts[3]);
  if (!h || !m || !sec || !f || *h < 0 || *m < 0 || *m > 59 || *sec < 0 || *sec > 59 || *f < 0 ||
      *f >= rate + 1)
    return std::nullopt;
  return static_cast<double>(*h * 3600 + *m * 60 + *sec) + *f / rate;
}

double clampWeight(double w, const std::string& name, int line, const std::string& column) {
  if (w < -0.01 || w > 1.01)
    throw th::InputError(name, line, "blendshape weight " + std::to_string(w) + " outside [0, 1]",
                         column);
  return std::clamp(w, 0.0, 1.0);
}

void checkTime(ArkitCapture& c, double t, const std::string& name, int line,
               const std::string& column) {
  if (!c.times.empty() && !(t > c.times.back()))
    throw th::InputError(name, line,
                         "timecode " + std::to_string(t) + " s is not after the previous row's " +
                             std::to_string(c.times.back()) + " s",
                         column);
  c.times.push_back(t);
}

ArkitCapture parseCsv(const std::string& text, const std::string& name, double rate) {
  const auto lines = th::splitLines(text);
  size_t i = 0;
  while (i < lines.size() && th::trim(lines[i].text).empty()) ++i;
  if (i == lines.size()) throw th::InputError(name, 0, "empty capture");
  const int headerLine = lines[i].number;
  const auto header = splitCsv(lines[i].text);
  ++i;
  // Column roles: -1 timecode, -2 count, -3..-5 head yaw/pitch/roll, -6 ignored eye, ≥0 shape.
  std::vector<int> role;
  std::map<std::string, int> shapeByLower;
  for (int s = 0; s < faps::kArkitShapeCount; ++s)
    shapeByLower[lower(faps::arkitShapes()[static_cast<size_t>(s)].name)] = s;
  const std::map<std::string, int> special = {
      {"timecode", -1},    {"blendshapecount", -2}, {"headyaw", -3},      {"headpitch", -4},
      {"headroll", -5},    {"lefteyeyaw", -6},      {"lefteyepitch", -6}, {"lefteyeroll", -6},
      {"righteyeyaw", -6}, {"righteyepitch", -6},   {"righteyeroll", -6}};
  std::vector<bool> seenShape(faps::kArkitShapeCount, false);
  std::set<int> seenSpecial;
  for (size_t c = 0; c < header.size(); ++c) {
    const std::string key = lower(header[c]);
    const std::string col = "column " + std::to_string(c + 1) + " (" + std::string(header[c]) + ")";
    if (auto it = shapeByLower.find(key); it != shapeByLower.end()) {
      if (seenShape[static_cast<size_t>(it->second)])
        throw th::InputError(name, headerLine, "column named twice", col);
      seenShape[static_cast<size_t>(it->second)] = true;
      role.push_back(it->second);
    } else if (auto sp = special.find(key); sp != special.end()) {
      if (sp->second != -6 && !seenSpecial.insert(sp->second).second)
        throw th::InputError(name, headerLine, "column named twice", col);
      role.push_back(sp->second);
    } else {
      throw th::InputError(name, headerLine,
                           "unknown column '" + std::string(header[c]) +
                               "' (expected Timecode, BlendShapeCount, the 52 ARKit shapes, head "
                               "and eye yaw/pitch/roll)",
                           col);
    }
  }
  if (!seenSpecial.count(-1)) throw th::InputError(name, headerLine, "missing column", "Timecode");
  for (int s = 0; s < faps::kArkitShapeCount; ++s)
    if (!seenShape[static_cast<size_t>(s)])
      throw th::InputError(name, headerLine, "missing column",
                           std::string(faps::arkitShapes()[static_cast<size_t>(s)].name));
  const int head =
      static_cast<int>(seenSpecial.count(-3) + seenSpecial.count(-4) + seenSpecial.count(-5));
  if (head != 0 && head != 3)
    throw th::InputError(name, headerLine, "HeadYaw, HeadPitch and HeadRoll come together",
                         !seenSpecial.count(-3)   ? "HeadYaw"
                         : !seenSpecial.count(-4) ? "HeadPitch"
                                                  : "HeadRoll");
  ArkitCapture cap;
  cap.hasHead = head == 3;
  for (; i < lines.size(); ++i) {
    if (th::trim(lines[i].text).empty()) continue;
    const int ln = lines[i].number;
    const auto cells = splitCsv(lines[i].text);
    if (cells.size() != header.size())
      throw th::InputError(name, ln,
                           std::to_string(cells.size()) + " cells for " +
                               std::to_string(header.size()) + " columns");
    std::array<double, faps::kArkitShapeCount> w{};
    std::array<double, 3> h{};
    for (size_t c = 0; c < cells.size(); ++c) {
      const std::string col = std::string(header[c]);
      if (role[c] == -1) {
        const auto t = parseTimecode(cells[c], rate);
        if (!t) throw th::InputError(name, ln, "bad timecode '" + std::string(cells[c]) + "'", col);
        checkTime(cap, *t, name, ln, col);
        continue;
      }
      const auto v = th::parseFiniteDouble(cells[c]);
      if (!v) throw th::InputError(name, ln, "not a number: '" + std::string(cells[c]) + "'", col);
      if (role[c] >= 0)
        w[static_cast<size_t>(role[c])] = clampWeight(*v, name, ln, col);
      else if (role[c] <= -3 && role[c] >= -5)
        h[static_cast<size_t>(-3 - role[c])] = *v;
    }
    cap.weights.push_back(w);
    if (cap.hasHead) cap.head.push_back(h);
  }
  return cap;
}

ArkitCapture parseJsonLines(const std::string& text, const std::string& name) {
  ArkitCapture cap;
  bool first = true;
  for (const th::TextLine& line : th::splitLines(text)) {
    if (th::trim(line.text).empty()) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line.text);
    } catch (const nlohmann::json::exception& e) {
      throw th::InputError(name, line.number, std::string("bad JSON: ") + e.what());
    }
    if (!j.is_object()) throw th::InputError(name, line.number, "expected a JSON object");
    const char* timeKey = j.contains("time")        ? "time"
                          : j.contains("timestamp") ? "timestamp"
                                                    : nullptr;
    if (!timeKey || !j[timeKey].is_number())
      throw th::InputError(name, line.number, "missing numeric time", "time");
    checkTime(cap, j[timeKey].get<double>(), name, line.number, timeKey);
    if (!j.contains("blendshapes"))
      throw th::InputError(name, line.number, "missing field", "blendshapes");
    std::array<double, faps::kArkitShapeCount> w{};
    std::vector<bool> seen(faps::kArkitShapeCount, false);
    auto set = [&](const std::string& key, const nlohmann::json& value) {
      if (key == "_neutral") return;
      const int s = faps::arkitShapeIndex(key);
      if (s < 0)
        throw th::InputError(name, line.number, "unknown blendshape '" + key + "'",
                             "blendshapes." + key);
      if (!value.is_number())
        throw th::InputError(name, line.number, "not a number", "blendshapes." + key);
      w[static_cast<size_t>(s)] =
          clampWeight(value.get<double>(), name, line.number, "blendshapes." + key);
      seen[static_cast<size_t>(s)] = true;
    };
    const nlohmann::json& b = j["blendshapes"];
    if (b.is_object()) {
      for (auto it = b.begin(); it != b.end(); ++it) set(it.key(), it.value());
    } else if (b.is_array()) {
      for (const auto& e : b) {
        if (!e.is_object() || !e.contains("categoryName") || !e["categoryName"].is_string() ||
            !e.contains("score"))
          throw th::InputError(name, line.number, "expected {categoryName, score}", "blendshapes");
        set(e["categoryName"].get<std::string>(), e["score"]);
      }
    } else {
      throw th::InputError(name, line.number, "expected an object or an array", "blendshapes");
    }
    for (int s = 0; s < faps::kArkitShapeCount; ++s)
      if (!seen[static_cast<size_t>(s)])
        throw th::InputError(
            name, line.number, "missing blendshape",
            "blendshapes." + std::string(faps::arkitShapes()[static_cast<size_t>(s)].name));
    cap.weights.push_back(w);
    const bool head = j.contains("head");
    if (first) cap.hasHead = head;
    if (head != cap.hasHead)
      throw th::InputError(name, line.number, "\"head\" must be on every line or on none", "head");
    if (head) {
      std::array<double, 3> h{};
      const char* keys[3] = {"yaw", "pitch", "roll"};
      for (int k = 0; k < 3; ++k) {
        if (!j["head"].is_object() || !j["head"].contains(keys[k]) ||
            !j["head"][keys[k]].is_number())
          throw th::InputError(name, line.number, "missing number", std::string("head.") + keys[k]);
        h[static_cast<size_t>(k)] = j["head"][keys[k]].get<double>();
      }
      cap.head.push_back(h);
    }
    first = false;
  }
  return cap;
}

}  // namespace

ArkitCapture parseArkitCapture(const std::string& text, const std::string& name, double rate) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) throw th::InputError(name, 0, "empty capture");
  ArkitCapture c;
  try {
    c = text[first] == '{' ? parseJsonLines(text, name) : parseCsv(text, name, rate);
  } catch (const nlohmann::json::exception& e) {  // a field of the wrong JSON type
    throw th::InputError(name, 0, std::string("malformed JSON field: ") + e.what());
  }
  if (c.times.empty()) throw th::InputError(name, 0, "the capture has no frames");
  return c;
}

ArkitCapture readArkitCapture(const std::filesystem::path& path, double rate) {
  return parseArkitCapture(th::readWholeFile(path), path.string(), rate);
}

faps::FapStream arkitToFap(const ArkitCapture& c, double fps, const std::string& name) {
  const size_t N = c.times.size();
  const double span = c.times.back() - c.times.front();
  if (span > 3600.0) throw th::InputError(name, 0, "the capture is longer than one hour");
  if (fps <= 0)
    fps = N > 1 ? std::round((static_cast<double>(N) - 1) / span * 1000.0) / 1000.0 : 25.0;
  if (!(fps > 0) || fps > 1000) throw th::InputError(name, 0, "frame rate out of range", "--fps");
  std::array<std::array<double, faps::kFapCount>, faps::kArkitShapeCount> rows;
  std::bitset<faps::kFapCount> used;
  for (int s = 0; s < faps::kArkitShapeCount; ++s) {
    rows[static_cast<size_t>(s)] = faps::arkitFapValues(s);
    for (int n = 0; n < faps::kFapCount; ++n)
      if (rows[static_cast<size_t>(s)][static_cast<size_t>(n)] != 0)
        used.set(static_cast<size_t>(n));
  }
  if (c.hasHead) used.set(47), used.set(48), used.set(49);
  faps::FapStream out;
  out.name = std::filesystem::path(name).stem().string();
  out.fps = fps;
  const double frameCount = std::floor(span * fps + 1e-9) + 1;
  if (frameCount > 3600.0 * 120.0)  // memory: an hour at 120 fps
    throw th::InputError(name, 0,
                         "the stream would have " + std::to_string(frameCount) +
                             " frames (at most an hour at 120 fps)",
                         "--fps");
  const int frames = static_cast<int>(frameCount);
  size_t k = 0;
  for (int f = 0; f < frames; ++f) {
    const double t = c.times.front() + f / fps;
    while (k + 1 < N && c.times[k + 1] <= t) ++k;
    const size_t k1 = std::min(k + 1, N - 1);
    const double a = k1 == k ? 0.0 : (t - c.times[k]) / (c.times[k1] - c.times[k]);
    faps::FapFrame frame;
    frame.frameNumber = f;
    frame.mask = used;
    std::array<double, faps::kFapCount> x{};
    for (int s = 0; s < faps::kArkitShapeCount; ++s) {
      const double w = (1 - a) * c.weights[k][static_cast<size_t>(s)] +
                       a * c.weights[k1][static_cast<size_t>(s)];
      if (w == 0) continue;
      for (int n = 0; n < faps::kFapCount; ++n)
        x[static_cast<size_t>(n)] += w * rows[static_cast<size_t>(s)][static_cast<size_t>(n)];
    }
    if (c.hasHead) {
      auto h = [&](int i) {
        return (1 - a) * c.head[k][static_cast<size_t>(i)] + a * c.head[k1][static_cast<size_t>(i)];
      };
      x[48] += h(0) * 1e5;  // yaw → FAP 49
      x[47] += h(1) * 1e5;  // pitch → FAP 48
      x[49] += h(2) * 1e5;  // roll → FAP 50
    }
    for (int n = 0; n < faps::kFapCount; ++n)
      frame.values[static_cast<size_t>(n)] =
          used[static_cast<size_t>(n)] ? std::round(x[static_cast<size_t>(n)]) : 0.0;
    out.frames.push_back(frame);
  }
  out.declaredFrameCount = static_cast<int>(out.frames.size());
  return out;
}

ArkitCapture fapToArkit(const std::vector<std::array<double, faps::kFapCount>>& frames, double fps,
                        const faps::FaceRig& rig) {
  std::array<double, faps::kFapCount> scale{};
  double eyeRadius = 0;
  for (int v : rig.leftEye.vertices)
    eyeRadius += (rig.neutral.row(v).transpose() - rig.leftEye.pivot).norm();
  if (!rig.leftEye.vertices.empty()) eyeRadius /= static_cast<double>(rig.leftEye.vertices.size());
  for (int n = 1; n <= faps::kFapCount; ++n) {
    const faps::FapInfo& info = faps::fapInfo(n);
    scale[static_cast<size_t>(n - 1)] =
        info.kind == faps::FapKind::EyeRotation ? 1e-5 * eyeRadius : rig.fapu.unitValue(info.unit);
  }
  ArkitCapture c;
  c.hasHead = true;
  for (size_t f = 0; f < frames.size(); ++f) {
    const auto x = rig.limited(frames[f]);
    c.times.push_back(static_cast<double>(f) / fps);
    c.weights.push_back(faps::arkitWeightsFromFaps(x, scale));
    c.head.push_back({x[48] * 1e-5, x[47] * 1e-5, x[49] * 1e-5});
  }
  return c;
}

std::string formatArkitCsv(const ArkitCapture& c) {
  std::ostringstream out;
  out.precision(9);
  out << "Timecode,BlendShapeCount";
  for (const auto& s : faps::arkitShapes()) {
    std::string n(s.name);
    n[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(n[0])));
    out << "," << n;
  }
  if (c.hasHead) out << ",HeadYaw,HeadPitch,HeadRoll";
  out << "\n";
  for (size_t f = 0; f < c.times.size(); ++f) {
    out << c.times[f] << "," << (faps::kArkitShapeCount + (c.hasHead ? 3 : 0));
    for (double w : c.weights[f]) out << "," << w;
    if (c.hasHead)
      for (double h : c.head[f]) out << "," << h;
    out << "\n";
  }
  return out.str();
}

}  // namespace app
