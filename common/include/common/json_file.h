#pragma once
// JSON reading with errors that name the file and, for syntax errors, the line; plus typed
// field access whose errors name the JSON path ("landmarks[3].position").
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace th {

// Every failure is an InputError naming the file (and the line where the parser knows it):
// syntax errors, numbers out of double's range (1e400), nesting deeper than kMaxJsonDepth
// (checked before parsing) — no nlohmann exception leaves these functions.
nlohmann::json readJsonFile(const std::filesystem::path& path);
nlohmann::json parseJson(const std::string& text, const std::string& name);

// The deepest array/object nesting any talkinghead JSON input may have (manifests, landmarks,
// edit scripts, cage topologies, glTF): a few levels are used; thousands would only exhaust a
// recursive consumer's stack.
constexpr int kMaxJsonDepth = 100;
// The deepest nesting of [ and { in JSON text, strings skipped (a lexical scan, no parse).
int jsonNestingDepth(std::string_view text);

// Serialises with invalid UTF-8 in strings (a file name or a FAP header in Latin-1) replaced
// by U+FFFD, deliberately, instead of nlohmann's type_error.316. indent < 0: compact.
std::string dumpJson(const nlohmann::json& value, int indent = 2);

// Atomic, pretty-printed (2-space indent) JSON output (dumpJson).
void writeJsonFile(const std::filesystem::path& path, const nlohmann::json& value);

// Field access helpers: throw InputError(file, 0, message, fieldPath) on absence or wrong type.
const nlohmann::json& requireField(const nlohmann::json& obj, const std::string& key,
                                   const std::string& file, const std::string& path);
double requireNumber(const nlohmann::json& value, const std::string& file, const std::string& path);
std::string requireString(const nlohmann::json& value, const std::string& file,
                          const std::string& path);
// An integer that fits long long (a larger unsigned one is refused, not wrapped).
long long requireInteger(const nlohmann::json& value, const std::string& file,
                         const std::string& path);
// An integer in [lo, hi]; the error names the range.
long long requireIntegerInRange(const nlohmann::json& value, long long lo, long long hi,
                                const std::string& file, const std::string& path);
// A finite number in [lo, hi]; the error names the range.
double requireNumberInRange(const nlohmann::json& value, double lo, double hi,
                            const std::string& file, const std::string& path);

}  // namespace th
