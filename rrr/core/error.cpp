#include "rrr/core/error.h"

namespace rrr {
namespace {
std::string FormatInputError(const std::string& source, const std::string& location, const std::string& problem,
                             const std::string& expected) {
  std::string message;
  if (!source.empty()) message += source + ":";
  if (!location.empty()) message += location + ":";
  if (!message.empty()) message += " ";
  message += problem;
  if (!expected.empty()) message += " (expected " + expected + ")";
  return message;
}
}  // namespace

InputError::InputError(std::string source, std::string location, std::string problem, std::string expected)
    : Error(FormatInputError(source, location, problem, expected)),
      source_(std::move(source)),
      location_(std::move(location)),
      problem_(std::move(problem)),
      expected_(std::move(expected)) {}

std::string LineLocation(long line) { return "line " + std::to_string(line); }

namespace detail {
void ThrowCheckFailure(const char* condition, const char* file, int line, const std::string& message) {
  std::string text = std::string("internal check failed: ") + condition + " at " + file + ":" + std::to_string(line);
  if (!message.empty()) text += ": " + message;
  throw Error(text);
}
}  // namespace detail
}  // namespace rrr
