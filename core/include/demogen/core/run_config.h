// demogen/core/run_config.h: resolving a run configuration into validated plugin choices.
//
// A run config has these top-level parts (all optional unless a job needs them):
//
//   name = "quickstart"               # names the run directory
//   extends = "base.toml"             # handled when the file is read
//   [engine]                          # plugin_paths, seed, log_level, runs_dir
//   [simulator]                       # one table per plugin kind:
//   plugin = "simulator-mujoco"       #   the plugin's name (required)
//   library = "..."                   #   an explicit .so (optional)
//   version = ">=0.1, <1"             #   a version requirement (optional)
//   [simulator.config]                #   the plugin's own keys, validated against its schema
//   [run]  job = "experts"            # what `demogen run` does
//   [experts] ...                     # each job's own table
//
// Every table is validated against a schema before anything is created; all problems are
// reported together, each with file:line:column, the dotted key and a fix.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "demogen/config.h"
#include "demogen/core/config_file.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/schema.h"
#include "demogen/status.h"

namespace demogen::core {

/// A job section ("experts", "collect", ...) and its schema, registered by the code that
/// runs the job.
struct SectionSchema {
  std::string name;
  std::string schema_text;  // the schema format of demogen/core/schema.h
  std::string doc;          // one line for `config check` and the docs
};

/// Adds a section to the known top-level sections (replacing one of the same name).
void RegisterSection(SectionSchema section);
/// The registered sections, sorted by name.
std::vector<SectionSchema> RegisteredSections();

/// The plugin chosen for one kind section.
struct ResolvedPlugin {
  std::string section;  // "simulator"
  const PluginInfo* info = nullptr;
  Config config;        // the plugin's table, validated, defaults filled
};

/// A validated, fully resolved run configuration.
struct RunConfig {
  ConfigDocument doc;                  // merged document with every default filled
  std::string name;
  std::vector<std::string> plugin_paths;  // absolute
  int64_t seed = 0;
  std::string log_level;
  std::string runs_dir;
  std::map<std::string, ResolvedPlugin> plugins;  // by kind section

  /// The resolved config as TOML: the validated document plus a [provenance] table with
  /// each plugin's version, library path, SDK version and toolchain, and the config hash.
  std::string ResolvedToml() const;
  /// SHA-256 of the canonical text of the validated document (without provenance).
  std::string Hash() const;
  /// A job's table (validated, defaults filled).
  Expected<Config> Section(const std::string& name) const;
};

/// Validates `doc` and resolves every kind section to a plugin found through `registry`
/// (whose search directories are set from engine.plugin_paths and the defaults).
/// `required_kinds` must be present. InvalidArgument lists every problem found.
Expected<RunConfig> ResolveRunConfig(ConfigDocument doc, PluginRegistry* registry,
                                     const std::vector<std::string>& required_kinds = {});

/// True when `version` ("1.2.3") satisfies `requirement` (">=1.2, <2", "1.2.3", "" = any).
Expected<bool> VersionSatisfies(const std::string& version, const std::string& requirement);

}  // namespace demogen::core
