// rrr/io/text_format: number parsing and printing shared by the text-file readers.
#pragma once

#include <cstddef>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace rrr {

// The data lines of a text file, as the text readers walk them: blank lines and '#' comments are
// skipped, a trailing '\r' is removed, and the 1-based number of the line last read names it in errors.
class DataLines {
 public:
  explicit DataLines(const std::string& text) : lines_(text) {}
  // The next data line; false at the end of the text.
  bool Next(std::string& line);
  // The very next line, blank or not (a record's second line); false at the end of the text.
  bool NextRaw(std::string& line);
  long line_number() const { return line_number_; }
  std::string location() const;  // "line N"

 private:
  std::istringstream lines_;
  long line_number_ = 0;
};

// Splits a line on whitespace and parses every field as a double. Throws InputError
// naming `source` and the line number when a field is not a number or not finite.
std::vector<double> ParseNumberLine(const std::string& line, const std::string& source, long line_number);

// Calls row(values, line number) for each data line of `text` (DataLines), parsed by ParseNumberLine;
// InputError naming `source` and the line when a line does not hold `count` numbers (`what` says
// which, e.g. "8: timestamp tx ty tz qx qy qz qw").
void ForEachNumberRow(const std::string& text, const std::string& source, std::size_t count, const std::string& what,
                      const std::function<void(const std::vector<double>& values, long line_number)>& row);

// Parses one field; InputError(source, location, ...) when it is not a finite number.
double ParseDouble(const std::string& field, const std::string& source, const std::string& location);
long long ParseInteger(const std::string& field, const std::string& source, const std::string& location);

// Shortest decimal representation that reads back to the same double.
std::string FormatDouble(double value);

}  // namespace rrr
