// demogen/core/host.h: creating plugin objects the host can trust.
//
// CreatePlugin<Iface> validates nothing itself (the run config resolver validates tables
// against the plugin's schema first); it calls the plugin's create, and wraps the object so
// that every error names the plugin and the call, and an exception escaping the plugin
// becomes an INTERNAL Status instead of crossing into the host.
#pragma once

#include <memory>
#include <string>

#include "demogen/config.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/dynamics_labeler.h"
#include "demogen/host_context.h"
#include "demogen/policy_learner.h"
#include "demogen/prompt_expander.h"
#include "demogen/simulator.h"
#include "demogen/video_generator.h"

namespace demogen::core {

/// The HostContext handed to one plugin: its own named logger and the run's directories.
class PluginHost final : public HostContext {
 public:
  PluginHost(const std::string& plugin_name, std::string run_dir, std::string cache_dir);
  Logger& logger() override { return *logger_; }
  std::string run_dir() const override { return run_dir_; }
  std::string cache_dir() const override;

 private:
  std::shared_ptr<Logger> logger_;
  std::string run_dir_;
  std::string cache_dir_;
};

/// Wraps a raw plugin object of kind `Iface` in the host's guard (defined per kind).
template <typename Iface>
std::shared_ptr<Iface> Guard(std::shared_ptr<Iface> inner, const std::string& plugin_name);

template <>
std::shared_ptr<Simulator> Guard(std::shared_ptr<Simulator> inner, const std::string& plugin_name);
template <>
std::shared_ptr<PromptExpander> Guard(std::shared_ptr<PromptExpander> inner, const std::string& plugin_name);
template <>
std::shared_ptr<VideoGenerator> Guard(std::shared_ptr<VideoGenerator> inner, const std::string& plugin_name);
template <>
std::shared_ptr<DynamicsLabeler> Guard(std::shared_ptr<DynamicsLabeler> inner, const std::string& plugin_name);
template <>
std::shared_ptr<PolicyLearner> Guard(std::shared_ptr<PolicyLearner> inner, const std::string& plugin_name);

/// A created plugin object together with the host context it was given (which must outlive
/// it; the shared_ptr's deleter keeps both).
template <typename Iface>
Expected<std::shared_ptr<Iface>> CreatePlugin(const PluginRegistry& registry, const PluginInfo& plugin,
                                              const Config& config, std::shared_ptr<HostContext> host) {
  if (plugin.kind != Iface::kKind) {
    return InvalidArgumentError("plugin '" + plugin.name + "' is a " + plugin.kind + ", not a " +
                                std::string(Iface::kKind));
  }
  auto raw = registry.CreateRaw(plugin, config, *host);
  if (!raw.ok()) return raw.status();
  // the plugin returned static_cast<void*>(Iface*); keep the raw owner (library + destroy)
  std::shared_ptr<void> owner = std::move(*raw);
  auto* object = static_cast<Iface*>(owner.get());
  std::shared_ptr<Iface> typed(object, [owner, host](Iface*) mutable {
    owner.reset();  // destroy the object first, then release the host context
    host.reset();
  });
  return Guard<Iface>(std::move(typed), plugin.name);
}

}  // namespace demogen::core
