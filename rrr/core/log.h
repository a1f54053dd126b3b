// rrr/core/log: level-gated logging to stderr.
//
//   RRR_LOG(kInfo) << "loaded " << n << " tensors";
//
// The level test happens before any formatting, so a disabled statement costs one
// comparison. The level comes from SetLogLevel() or the RRR_LOG_LEVEL environment variable
// (debug, info, warning, error, silent); the default is info.
#pragma once

#include <sstream>
#include <string>

namespace rrr {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kSilent = 4 };

void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();
inline bool LogEnabled(LogLevel level) { return level >= GetLogLevel() && level != LogLevel::kSilent; }
// Parses "debug" / "info" / "warning" / "error" / "silent"; throws InputError otherwise.
LogLevel ParseLogLevel(const std::string& name);

namespace detail {
class LogLine {
 public:
  explicit LogLine(LogLevel level) : level_(level) {}
  LogLine(const LogLine&) = delete;
  LogLine& operator=(const LogLine&) = delete;
  ~LogLine();
  template <typename T>
  LogLine& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }

 private:
  LogLevel level_;
  std::ostringstream stream_;
};
}  // namespace detail
}  // namespace rrr

#define RRR_LOG(level)                              \
  if (!::rrr::LogEnabled(::rrr::LogLevel::level)) { \
  } else ::rrr::detail::LogLine(::rrr::LogLevel::level)
