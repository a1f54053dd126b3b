#include "rrr/io/text_format.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "rrr/core/error.h"

namespace rrr {

bool DataLines::NextRaw(std::string& line) {
  if (!std::getline(lines_, line)) return false;
  ++line_number_;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

bool DataLines::Next(std::string& line) {
  while (NextRaw(line)) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first != std::string::npos && line[first] != '#') return true;
  }
  return false;
}

std::string DataLines::location() const { return LineLocation(line_number_); }

double ParseDouble(const std::string& field, const std::string& source, const std::string& location) {
  double value = 0.0;
  const char* begin = field.data();
  const char* end = field.data() + field.size();
  if (begin != end && *begin == '+') ++begin;  // from_chars rejects a leading '+'
  const auto result = std::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end) {
    throw InputError(source, location, "'" + field + "' is not a number", "a decimal number");
  }
  if (!std::isfinite(value)) {
    throw InputError(source, location, "'" + field + "' is not finite", "a finite number");
  }
  return value;
}

long long ParseInteger(const std::string& field, const std::string& source, const std::string& location) {
  long long value = 0;
  const auto result = std::from_chars(field.data(), field.data() + field.size(), value);
  if (result.ec != std::errc() || result.ptr != field.data() + field.size()) {
    throw InputError(source, location, "'" + field + "' is not an integer", "an integer");
  }
  return value;
}

std::vector<double> ParseNumberLine(const std::string& line, const std::string& source, long line_number) {
  std::vector<double> values;
  std::istringstream fields(line);
  std::string field;
  int column = 0;
  while (fields >> field) {
    ++column;
    values.push_back(ParseDouble(field, source, LineLocation(line_number) + ", field " + std::to_string(column)));
  }
  return values;
}

void ForEachNumberRow(const std::string& text, const std::string& source, std::size_t count, const std::string& what,
                      const std::function<void(const std::vector<double>& values, long line_number)>& row) {
  DataLines lines(text);
  std::string line;
  while (lines.Next(line)) {
    const std::vector<double> values = ParseNumberLine(line, source, lines.line_number());
    if (values.size() != count) {
      throw InputError(source, lines.location(), "found " + std::to_string(values.size()) + " numbers", what);
    }
    row(values, lines.line_number());
  }
}

std::string FormatDouble(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

}  // namespace rrr
