// demogen/logger.h: the logging facade plugins write through.
//
// The host forwards formatted lines to its own sinks (terminal, the run's log file); a
// plugin never sees the host's logging library.
#pragma once

#include <string>
#include <string_view>

#include "demogen/export.h"

namespace demogen {
inline namespace v1 {

enum class LogLevel : int { kTrace = 0, kDebug = 1, kInfo = 2, kWarn = 3, kError = 4 };

/// Receives log lines. Implemented by the host; thread-safe.
class DEMOGEN_API Logger {
 public:
  Logger() = default;
  Logger(const Logger&) = delete;
  Logger& operator=(const Logger&) = delete;
  virtual ~Logger();

  /// Writes one line at `level`.
  virtual void Log(LogLevel level, std::string_view message) = 0;

  void Trace(std::string_view m) { Log(LogLevel::kTrace, m); }
  void Debug(std::string_view m) { Log(LogLevel::kDebug, m); }
  void Info(std::string_view m) { Log(LogLevel::kInfo, m); }
  void Warn(std::string_view m) { Log(LogLevel::kWarn, m); }
  void Error(std::string_view m) { Log(LogLevel::kError, m); }
};

/// A logger that drops everything (for plugins used outside a host).
DEMOGEN_API Logger& NullLogger();

}  // namespace v1
}  // namespace demogen
