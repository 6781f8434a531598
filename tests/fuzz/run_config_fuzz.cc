// Fuzz target: a run configuration as `demogen run|config check FILE [--set K=V]` reads it.
// The first line of the input is a --set assignment, the rest the TOML file; the document is
// then validated against the engine's and every job's schema, and its plugins resolved through
// the registry's usual search (the plugins built beside the target, the refusals of a missing
// one, and the plugin's own schema).
#include <string>

#include "demogen/core/config_file.h"
#include "demogen/core/jobs/builtin.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/run_config.h"
#include "fuzz_target.h"

DEMOGEN_FUZZ_TARGET(data, size) {
  static const bool registered = [] {
    demogen::core::RegisterBuiltinJobs();
    return true;
  }();
  (void)registered;
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t newline = input.find('\n');
  const std::string assignment = newline == std::string::npos ? std::string() : input.substr(0, newline);
  const std::string text = newline == std::string::npos ? input : input.substr(newline + 1);
  auto doc = demogen::core::LoadConfigText(text, DEMOGEN_SOURCE_DIR "/configs/fuzzed.toml");
  if (!doc.ok()) return 0;
  if (!assignment.empty() && !demogen::core::ApplyOverride(&*doc, assignment, "--set").ok()) return 0;
  demogen::core::PluginRegistry registry;
  auto config = demogen::core::ResolveRunConfig(std::move(*doc), &registry);
  if (config.ok()) {
    (void)config->ResolvedToml();
    (void)config->Hash();
  }
  return 0;
}
