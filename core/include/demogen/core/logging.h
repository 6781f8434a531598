// demogen/core/logging.h: the host's logging (spdlog underneath) and the plugin-facing facade.
#pragma once

#include <memory>
#include <string>

#include "demogen/logger.h"
#include "demogen/status.h"

namespace demogen::core {

/// Sets up the process's loggers: a terminal sink at `level` ("trace" ... "error", "off").
/// Safe to call more than once; later calls change the level.
void InitLogging(const std::string& level = "info");

/// Adds a file sink (every level from debug up) to all loggers, e.g. the run's log file.
Status AddLogFile(const std::string& path);

/// Writes all buffered log lines to their sinks.
void FlushLogs();

/// A logger named `name` ("demogen", "plugin.simulator-mujoco", ...) behind the SDK facade.
std::shared_ptr<Logger> MakeLogger(const std::string& name);

/// The host's own logger.
Logger& HostLog();

}  // namespace demogen::core
