#include "common/error.h"

namespace th {
namespace {
std::string compose(const std::string& file, int line, const std::string& message,
                    const std::string& field) {
  std::string s = file.empty() ? std::string("<input>") : file;
  if (line > 0) s += ":" + std::to_string(line);
  if (!field.empty()) s += ": " + field;
  s += ": " + message;
  return s;
}
}  // namespace

InputError::InputError(std::string file, int line, std::string message, std::string field)
    : std::runtime_error(compose(file, line, message, field)),
      m_file(std::move(file)),
      m_line(line),
      m_field(std::move(field)),
      m_message(std::move(message)) {}

}  // namespace th
