// rrr/core/error: the one error type of the library.
//
// Two kinds of failure, as in COLMAP: bad *input* (a file, a config, a command-line value)
// is an InputError whose message names the source, the location (line, field or key) and
// what was expected; a broken *invariant* inside the library is a plain Error thrown by
// RRR_CHECK with the source location. Both derive from std::runtime_error so programs can
// catch one type, print what() and exit non-zero.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace rrr {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Bad user input. The message reads
//   "<source>:<location>: <problem> (expected <expected>)"
// where source is a file path (or "option", "argument" ...), location a line number,
// field or key name; empty parts are left out.
class InputError : public Error {
 public:
  InputError(std::string source, std::string location, std::string problem, std::string expected = "");

  const std::string& source() const { return source_; }
  const std::string& location() const { return location_; }
  const std::string& problem() const { return problem_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string source_, location_, problem_, expected_;
};

// "line 12" -- the location string used by line-oriented parsers.
std::string LineLocation(long line);

namespace detail {
[[noreturn]] void ThrowCheckFailure(const char* condition, const char* file, int line, const std::string& message);
}  // namespace detail

}  // namespace rrr

// Programmer-error check, always on: RRR_CHECK(n > 0) << "n = " << n;
#define RRR_CHECK(condition) \
  if (condition) {           \
  } else ::rrr::detail::CheckMessage(#condition, __FILE__, __LINE__)

namespace rrr::detail {
// Collects the streamed message and throws from its destructor (noexcept(false)).
class CheckMessage {
 public:
  CheckMessage(const char* condition, const char* file, int line) : condition_(condition), file_(file), line_(line) {}
  CheckMessage(const CheckMessage&) = delete;
  CheckMessage& operator=(const CheckMessage&) = delete;
  ~CheckMessage() noexcept(false) { ThrowCheckFailure(condition_, file_, line_, stream_.str()); }
  template <typename T>
  CheckMessage& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }

 private:
  const char* condition_;
  const char* file_;
  int line_;
  std::ostringstream stream_;
};
}  // namespace rrr::detail
