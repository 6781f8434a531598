// demogen/core/jobs/trained_plugin.h: the configuration a checkpoint was trained with, so that
// whoever loads it (the label and eval jobs, idm-table) builds the same architecture.
//
// `demogen train --labeler NAME --out DIR` (or --policy) writes DIR/checkpoint and
// DIR/config.resolved.toml; a learner's Load refuses a checkpoint of another architecture (bins,
// window, image size...), so loading it with another config fails. ReadTrainedPlugin reads the
// train run's table of the learner's kind back.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "demogen/config.h"
#include "demogen/status.h"

namespace demogen::core {

/// The learner a train run trained: its plugin name and validated config.
struct TrainedPlugin {
  std::string plugin;
  Config config;
  std::filesystem::path resolved_config;  // the file it was read from
};

/// Reads the [`kind`] table ("dynamics_labeler", "policy_learner") of config.resolved.toml in
/// `checkpoint`'s folder. NotFound when there is no such file, InvalidArgument (naming the
/// file) when it has no such table with a plugin.
Expected<TrainedPlugin> ReadTrainedPlugin(const std::filesystem::path& checkpoint, std::string_view kind);

/// The config to build `plugin` with before it loads `checkpoint`, and where it came from.
struct CheckpointConfig {
  Config config;
  std::string source;  // the train run's config.resolved.toml, or "this run's [<kind>.config]"
};

/// With `from_checkpoint`, the config of the train run that saved `checkpoint` (ReadTrainedPlugin)
/// when there is one, else `run_config`. InvalidArgument, prefixed "<job>.checkpoint", when the
/// checkpoint was trained by another plugin (the fix names `flag`, e.g. "--policy"), or when
/// its train run's config cannot be read.
Expected<CheckpointConfig> ConfigForCheckpoint(const std::string& job, const std::string& checkpoint,
                                               std::string_view kind, const std::string& plugin,
                                               const std::string& flag, Config run_config, bool from_checkpoint);

}  // namespace demogen::core
