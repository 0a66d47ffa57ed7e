#include "common/json_file.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"

namespace th {

namespace {
int lineAt(const std::string& text, size_t offset) {
  int line = 1;
  for (size_t i = 0; i < std::min(offset, text.size()); ++i) line += text[i] == '\n';
  return line;
}

// nlohmann's messages start with "[json.exception.KIND.ID] "; keep what follows.
std::string withoutPrefix(const std::string& what) {
  if (auto p = what.find("] "); what.rfind("[json.exception.", 0) == 0 && p != std::string::npos)
    return what.substr(p + 2);
  return what;
}
}  // namespace

int jsonNestingDepth(std::string_view text) {
  int depth = 0, deepest = 0;
  bool inString = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (inString) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

nlohmann::json parseJson(const std::string& text, const std::string& name) {
  if (const int depth = jsonNestingDepth(text); depth > kMaxJsonDepth)
    throw InputError(name, 0,
                     "invalid JSON: nesting " + std::to_string(depth) + " levels deep (at most " +
                         std::to_string(kMaxJsonDepth) + ")");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is the 1-based offset of the error: turn it into a line number.
    const int line = lineAt(text, e.byte > 0 ? e.byte - 1 : 0);
    std::string msg = e.what();
    if (auto p = msg.find("syntax error"); p != std::string::npos) msg = msg.substr(p);
    throw InputError(name, line, "invalid JSON: " + msg);
  } catch (const nlohmann::json::exception& e) {
    // out_of_range.406 "number overflow parsing '1e400'": find the number for the line.
    const std::string msg = withoutPrefix(e.what());
    int line = 0;
    if (auto q = msg.find('\''); q != std::string::npos) {
      const auto r = msg.find('\'', q + 1);
      if (r != std::string::npos && r > q + 1)
        if (auto at = text.find(msg.substr(q + 1, r - q - 1)); at != std::string::npos)
          line = lineAt(text, at);
    }
    throw InputError(name, line, "invalid JSON: " + msg);
  }
}

nlohmann::json readJsonFile(const std::filesystem::path& path) {
  return parseJson(readWholeFile(path), path.string());
}

std::string dumpJson(const nlohmann::json& value, int indent) {
  return value.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

void writeJsonFile(const std::filesystem::path& path, const nlohmann::json& value) {
  writeFileAtomically(path, dumpJson(value, 2) + "\n");
}

const nlohmann::json& requireField(const nlohmann::json& obj, const std::string& key,
                                   const std::string& file, const std::string& path) {
  if (!obj.is_object()) throw InputError(file, 0, "expected an object", path);
  auto it = obj.find(key);
  if (it == obj.end())
    throw InputError(file, 0, "missing required field", path.empty() ? key : path + "." + key);
  return *it;
}

double requireNumber(const nlohmann::json& value, const std::string& file,
                     const std::string& path) {
  if (!value.is_number()) throw InputError(file, 0, "expected a number", path);
  double v = value.get<double>();
  if (!std::isfinite(v)) throw InputError(file, 0, "number is not finite", path);
  return v;
}

std::string requireString(const nlohmann::json& value, const std::string& file,
                          const std::string& path) {
  if (!value.is_string()) throw InputError(file, 0, "expected a string", path);
  return value.get<std::string>();
}

long long requireInteger(const nlohmann::json& value, const std::string& file,
                         const std::string& path) {
  if (!value.is_number_integer()) throw InputError(file, 0, "expected an integer", path);
  if (value.is_number_unsigned() &&
      value.get<std::uint64_t>() > static_cast<std::uint64_t>(LLONG_MAX))
    throw InputError(file, 0, "integer " + value.dump() + " is out of range", path);
  return value.get<long long>();
}

long long requireIntegerInRange(const nlohmann::json& value, long long lo, long long hi,
                                const std::string& file, const std::string& path) {
  if (!value.is_number_integer()) throw InputError(file, 0, "expected an integer", path);
  const bool tooLarge = value.is_number_unsigned()
                            ? value.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)
                            : value.get<long long>() > hi;
  if (tooLarge || (!value.is_number_unsigned() && value.get<long long>() < lo))
    throw InputError(
        file, 0,
        "integer " + value.dump() + " is outside " + std::to_string(lo) + ".." + std::to_string(hi),
        path);
  return value.get<long long>();
}

double requireNumberInRange(const nlohmann::json& value, double lo, double hi,
                            const std::string& file, const std::string& path) {
  const double v = requireNumber(value, file, path);
  if (!(v >= lo && v <= hi)) {
    std::ostringstream range;
    range << lo << ".." << hi;
    throw InputError(file, 0, value.dump() + " is outside " + range.str(), path);
  }
  return v;
}

}  // namespace th
