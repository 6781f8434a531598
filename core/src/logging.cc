// Logging: spdlog sinks shared by the host and every plugin logger.
#include "demogen/core/logging.h"

#include <mutex>
#include <vector>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace demogen::core {
namespace {

struct Sinks {
  std::mutex mutex;
  std::shared_ptr<spdlog::sinks::stderr_color_sink_mt> terminal;
  std::vector<spdlog::sink_ptr> files;
  std::vector<std::shared_ptr<spdlog::logger>> loggers;
};

Sinks& State() {
  static auto* state = new Sinks;  // never destroyed: plugins may log during exit
  return *state;
}

std::shared_ptr<spdlog::logger> GetOrMake(const std::string& name) {
  Sinks& s = State();
  std::lock_guard lock(s.mutex);
  if (!s.terminal) {
    s.terminal = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    s.terminal->set_level(spdlog::level::info);
    s.terminal->set_pattern("[%H:%M:%S] [%n] %^%l%$: %v");
  }
  for (const auto& l : s.loggers) {
    if (l->name() == name) return l;
  }
  std::vector<spdlog::sink_ptr> sinks = {s.terminal};
  sinks.insert(sinks.end(), s.files.begin(), s.files.end());
  auto logger = std::make_shared<spdlog::logger>(name, sinks.begin(), sinks.end());
  logger->set_level(spdlog::level::debug);
  logger->flush_on(spdlog::level::warn);
  s.loggers.push_back(logger);
  return logger;
}

class SpdlogFacade final : public Logger {
 public:
  explicit SpdlogFacade(std::shared_ptr<spdlog::logger> logger) : logger_(std::move(logger)) {}
  void Log(LogLevel level, std::string_view message) override {
    logger_->log(static_cast<spdlog::level::level_enum>(static_cast<int>(level)), "{}", message);
  }

 private:
  std::shared_ptr<spdlog::logger> logger_;
};

}  // namespace

void InitLogging(const std::string& level) {
  GetOrMake("demogen");
  Sinks& s = State();
  std::lock_guard lock(s.mutex);
  s.terminal->set_level(spdlog::level::from_str(level));
}

Status AddLogFile(const std::string& path) {
  GetOrMake("demogen");
  Sinks& s = State();
  std::lock_guard lock(s.mutex);
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> file;
  try {
    file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, /*truncate=*/false);
  } catch (const spdlog::spdlog_ex& e) {
    return UnavailableError("cannot open log file '" + path + "': " + e.what());
  }
  file->set_level(spdlog::level::debug);
  file->set_pattern("%Y-%m-%dT%H:%M:%S.%e [%n] %l: %v");
  s.files.push_back(file);
  for (const auto& l : s.loggers) l->sinks().push_back(file);
  return OkStatus();
}

void FlushLogs() {
  Sinks& s = State();
  std::lock_guard lock(s.mutex);
  for (const auto& l : s.loggers) l->flush();
}

std::shared_ptr<Logger> MakeLogger(const std::string& name) { return std::make_shared<SpdlogFacade>(GetOrMake(name)); }

Logger& HostLog() {
  static auto* log = new SpdlogFacade(GetOrMake("demogen"));
  return *log;
}

}  // namespace demogen::core
