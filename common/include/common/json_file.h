#pragma once
// JSON reading with errors that name the file and, for syntax errors, the line; plus typed
// field access whose errors name the JSON path ("landmarks[3].position").
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace th {

nlohmann::json readJsonFile(const std::filesystem::path& path);
nlohmann::json parseJson(const std::string& text, const std::string& name);

// Atomic, pretty-printed (2-space indent) JSON output.
void writeJsonFile(const std::filesystem::path& path, const nlohmann::json& value);

// Field access helpers: throw InputError(file, 0, message, fieldPath) on absence or wrong type.
const nlohmann::json& requireField(const nlohmann::json& obj, const std::string& key,
                                   const std::string& file, const std::string& path);
double requireNumber(const nlohmann::json& value, const std::string& file, const std::string& path);
std::string requireString(const nlohmann::json& value, const std::string& file,
                          const std::string& path);
long long requireInteger(const nlohmann::json& value, const std::string& file,
                         const std::string& path);

}  // namespace th
