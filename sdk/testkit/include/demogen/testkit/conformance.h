// demogen/testkit/conformance.h: the conformance kit for plugin authors.
//
// The kit loads a plugin library through the engine's real host loader and runs GoogleTest
// suites on each plugin in it: a generic suite for every plugin (descriptor, create/destroy,
// config errors as Status, lifetime) and a suite per kind. Use it through
//   demogen-plugin-check --library build/libacme-sim.so [--plugin acme-sim] [--config test.toml]
// or, in CMake, demogen_add_plugin_conformance_test(TARGET acme-sim PLUGIN acme-sim CONFIG ...).
// The --config file holds one table per plugin name with the settings to create it with
// (the test-size configuration of a heavy plugin), e.g.  [acme-sim]  solver_iterations = 10.
#pragma once

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "demogen/config.h"
#include "demogen/status.h"

// the host's loader types, used here by pointer only: their headers are the engine's own and
// are not installed
namespace demogen::core {
class PluginRegistry;
struct PluginInfo;
}  // namespace demogen::core

namespace demogen::testkit {

/// One plugin under test.
struct PluginTarget {
  core::PluginRegistry* registry = nullptr;
  const core::PluginInfo* info = nullptr;
  Config config;            // the test configuration, validated against the plugin's schema
  std::string library;      // the library path as given

  /// "simulator_mujoco" (a GoogleTest-safe name).
  std::string TestName() const;
};

/// The targets of this run; set by the runner before GoogleTest initialises.
std::vector<PluginTarget>& Targets();
/// The targets of one kind (what a kind suite is instantiated with).
std::vector<PluginTarget> TargetsOfKind(const std::string& kind);

/// Loads `library`, selects `plugin` (or every plugin in it) and the settings for each from
/// `config_file` (may be ""). Errors name the library and the problem.
Status LoadTargets(const std::string& library, const std::string& plugin, const std::string& config_file);

/// Creates the target's plugin through the host (guarded, as in a real run). Defined for the
/// five interfaces (Simulator, PromptExpander, VideoGenerator, DynamicsLabeler, PolicyLearner).
template <typename Iface>
Expected<std::shared_ptr<Iface>> Create(const PluginTarget& target, const Config& config);
template <typename Iface>
Expected<std::shared_ptr<Iface>> Create(const PluginTarget& target) {
  return Create<Iface>(target, target.config);
}

/// Checks the descriptor: name, version, description, kind, flags, schema and defaults.
::testing::AssertionResult IsWellFormedDescriptor(const core::PluginInfo& info);

/// Validates `table_toml` against the plugin's schema as the host would; returns the errors.
std::vector<std::string> HostValidationErrors(const core::PluginInfo& info, const std::string& table_toml);

/// Calls the plugin's create directly (bypassing host validation) with `table_toml`; returns
/// the Status (OK when an object was made, which is then destroyed).
Status CreateDirectly(const PluginTarget& target, const std::string& table_toml);

/// How GoogleTest prints a target: the plugin's name and library.
void PrintTo(const PluginTarget& target, std::ostream* out);

/// For GoogleTest parameter names.
struct TargetName {
  std::string operator()(const ::testing::TestParamInfo<PluginTarget>& info) const {
    return info.param.TestName();
  }
};

}  // namespace demogen::testkit
