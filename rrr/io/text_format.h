// rrr/io/text_format: number parsing and printing shared by the text-file readers.
#pragma once

#include <string>
#include <vector>

namespace rrr {

// Splits a line on whitespace and parses every field as a double. Throws InputError
// naming `source` and the line number when a field is not a number or not finite.
std::vector<double> ParseNumberLine(const std::string& line, const std::string& source, long line_number);

// Parses one field; InputError(source, location, ...) when it is not a finite number.
double ParseDouble(const std::string& field, const std::string& source, const std::string& location);
long long ParseInteger(const std::string& field, const std::string& source, const std::string& location);

// Shortest decimal representation that reads back to the same double.
std::string FormatDouble(double value);

}  // namespace rrr
