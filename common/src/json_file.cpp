#include "common/json_file.h"

#include <cmath>

#include "common/atomic_file.h"
#include "common/error.h"

namespace th {

nlohmann::json parseJson(const std::string& text, const std::string& name) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is the 1-based offset of the error: turn it into a line number.
    size_t upto = std::min<size_t>(e.byte, text.size());
    int line = 1;
    for (size_t i = 0; i + 1 < upto; ++i) line += text[i] == '\n';
    std::string msg = e.what();
    if (auto p = msg.find("syntax error"); p != std::string::npos) msg = msg.substr(p);
    throw InputError(name, line, "invalid JSON: " + msg);
  }
}

nlohmann::json readJsonFile(const std::filesystem::path& path) {
  return parseJson(readWholeFile(path), path.string());
}

void writeJsonFile(const std::filesystem::path& path, const nlohmann::json& value) {
  writeFileAtomically(path, value.dump(2) + "\n");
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
  return value.get<long long>();
}

}  // namespace th
