// The storage behind demogen::Config, shared by the SDK and the host (not installed).
#pragma once

#include <toml++/toml.h>

#include "demogen/config.h"

namespace demogen {
inline namespace v1 {

struct Config::Impl {
  toml::table table;
};

/// Wraps a table (copied) as a Config.
inline Config ConfigFromTable(toml::table table) {
  auto impl = std::make_shared<Config::Impl>();
  impl->table = std::move(table);
  return Config(std::shared_ptr<const Config::Impl>(std::move(impl)));
}

}  // namespace v1
}  // namespace demogen
