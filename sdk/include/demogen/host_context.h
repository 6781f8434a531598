// demogen/host_context.h: what the host offers a plugin while it is created and used.
#pragma once

#include <string>

#include "demogen/export.h"
#include "demogen/logger.h"

namespace demogen {
inline namespace v1 {

/// Services of the host. Outlives every object it is handed to. Not copyable.
class DEMOGEN_API HostContext {
 public:
  HostContext() = default;
  HostContext(const HostContext&) = delete;
  HostContext& operator=(const HostContext&) = delete;
  virtual ~HostContext();

  /// A logger whose lines carry the plugin's name.
  virtual Logger& logger() = 0;

  /// The run directory (absolute), or "" when the plugin runs outside a run (a check, a test).
  virtual std::string run_dir() const = 0;

  /// Directory where a plugin may keep caches that survive runs (absolute, created on demand).
  virtual std::string cache_dir() const = 0;
};

}  // namespace v1
}  // namespace demogen
